// Rendering checks shared by the marcher tests: loading a scene, a standard view, the VTK
// oracle's image for the same frame, the raw images shellmarch writes, image differences that
// print their worst pixel, and meshes written at test time.
#pragma once

#include "renderer/mesh/cells.h"
#include "renderer/mesh/progress.h"
#include "renderer/reference/cpu_marcher.h"
#include "renderer/vk/gpu_marcher.h"
#include "tests/oracle/vtk_oracle.h"

#include <vtkCellType.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace render_check {

using namespace sm;

inline const std::string shared = SHELLMARCH_SHARED_DATA;

struct Loaded {
    Scene scene;
    Field field;
};

inline Loaded load(const std::string& path, const std::string& field, LoadOptions options = {}, size_t timestep = 0) {
    Progress quiet(false);
    options.values_field = field;
    options.values_timestep = long(timestep);
    Dataset ds = load_dataset(path, options, quiet);
    Field chosen = *std::find_if(ds.fields.begin(), ds.fields.end(), [&](const Field& x) { return x.name == field; });
    return {dataset_scene(std::move(ds)), chosen};
}

// A view of the bounds from a fixed direction, dt and unit distance in proportion to their size.
inline FrameSettings settings_for(const Scene& scene, const Field& field, uint size, glm::dvec3 direction = {1.0, -0.8, 0.6}) {
    FrameSettings s;
    glm::dvec3 centre = 0.5 * (scene.lo + scene.hi);
    float diagonal = float(glm::length(scene.hi - scene.lo));
    s.view.look = centre;
    s.view.eye = centre + 1.6 * diagonal * glm::normalize(direction);
    s.view.up = std::abs(glm::normalize(direction).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    s.view.fovy_deg = 30.0f;
    s.width = s.height = size;
    s.dt = diagonal / 400.0f;
    s.unit_distance = diagonal / 40.0f;
    s.list_mode = SM_LISTS_STORE;
    s.tf = tabulate(default_transfer_function(field.range[0], field.range[1]));
    return s;
}

inline oracle::Camera oracle_camera(const CameraPose& v) {
    return {{v.eye.x, v.eye.y, v.eye.z}, {v.look.x, v.look.y, v.look.z}, {v.up.x, v.up.y, v.up.z}, v.fovy_deg};
}

inline oracle::TransferFunction oracle_tf(const TransferFunction& tf) {
    oracle::TransferFunction o;
    for (const auto& p : tf.rgb) o.rgb.push_back({p.x, p.y, p.z, p.w});
    for (const auto& p : tf.opacity) o.opacity.push_back({p.x, p.y});
    return o;
}

inline oracle::Params oracle_params(const FrameSettings& s, const std::string& array) {
    oracle::Params p;
    p.width = int(s.width);
    p.height = int(s.height);
    p.dt = s.dt;
    p.unit_distance = s.unit_distance;
    p.termination = s.termination;
    p.field = array;
    return p;
}

inline std::vector<glm::vec4> rgba_image(const std::vector<float>& raw) {
    std::vector<glm::vec4> image(raw.size() / 4);
    for (size_t i = 0; i < image.size(); ++i) image[i] = {raw[4 * i], raw[4 * i + 1], raw[4 * i + 2], raw[4 * i + 3]};
    return image;
}

// VTK's image of frame s of the file's point array under tf.
inline std::vector<glm::vec4> oracle_image(const std::string& path, const std::string& array, const FrameSettings& s,
                                           const TransferFunction& tf) {
    return rgba_image(oracle::render(path, oracle_params(s, array), oracle_camera(s.view), oracle_tf(tf)));
}

// The same of a grid in memory.
inline std::vector<glm::vec4> oracle_image(vtkUnstructuredGrid* grid, const std::string& array, const FrameSettings& s,
                                           const TransferFunction& tf) {
    return rgba_image(oracle::render(grid, oracle_params(s, array), oracle_camera(s.view), oracle_tf(tf)));
}

// The same under the field's default transfer function.
inline std::vector<glm::vec4> oracle_image(const std::string& path, const Field& field, const FrameSettings& s) {
    return oracle_image(path, field.array, s, default_transfer_function(field.range[0], field.range[1]));
}

// One Vulkan device for the whole test program, with validation on.
inline VulkanContext& vulkan() {
    static VulkanContext ctx = create_context(true, pick_device(0, "").index);
    return ctx;
}

// Frames of one scene from one GPU marcher, composited: a lit variant, which takes lavapipe tens
// of seconds to compile, compiles once for them all. A validation error fails the test.
inline std::vector<std::vector<glm::vec4>> gpu_images(const Scene& scene, const std::vector<FrameSettings>& frames,
                                                      Traversal traversal = Traversal::Auto) {
    VulkanContext& ctx = vulkan();
    uint32_t before = *ctx.validation_errors;
    GpuMarcher m = create_gpu_marcher(ctx, scene, traversal);
    std::vector<std::vector<glm::vec4>> images;
    for (const FrameSettings& s : frames) images.push_back(composite(render_gpu(m, scene, s)));
    destroy_gpu_marcher(m);
    if (uint32_t(*ctx.validation_errors) != before) ADD_FAILURE() << "Vulkan validation errors (printed above)";
    return images;
}

// One frame's lists from the GPU marcher; a validation error fails the test.
inline FragmentLists gpu_lists(const Scene& scene, const FrameSettings& s, Traversal traversal = Traversal::Auto,
                               Sampler sampler = Sampler::March) {
    VulkanContext& ctx = vulkan();
    uint32_t before = *ctx.validation_errors;
    GpuMarcher m = create_gpu_marcher(ctx, scene, traversal, sampler);
    FragmentLists lists = render_gpu(m, scene, s);
    destroy_gpu_marcher(m);
    if (uint32_t(*ctx.validation_errors) != before) ADD_FAILURE() << "Vulkan validation errors (printed above)";
    return lists;
}

struct Difference {
    double mean = 0, p99 = 0, max = 0;
    size_t worst = 0;
    double covered = 0;  // fraction of pixels with any opacity in a
};

inline Difference compare(const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
    Difference d;
    std::vector<double> all;
    for (size_t i = 0; i < a.size(); ++i) {
        for (int k = 0; k < 4; ++k) {
            double x = std::abs(double(a[i][k]) - double(b[i][k]));
            all.push_back(x);
            d.mean += x;
            if (!(x <= d.max)) {
                d.max = x;
                d.worst = i;
            }
        }
        d.covered += a[i].w > 0.0f;
    }
    d.mean /= double(all.size());
    d.covered /= double(a.size());
    std::sort(all.begin(), all.end());
    d.p99 = all[size_t(0.99 * double(all.size() - 1))];
    return d;
}

inline std::string describe(const Difference& d, const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b, uint width) {
    char s[512];
    const glm::vec4 &x = a[d.worst], &y = b[d.worst];
    std::snprintf(s, sizeof s,
                  "mean %.2e (%.2f/255), p99 %.2e (%.2f/255), max %.2e at pixel (%zu, %zu): (%.4f %.4f %.4f %.4f) vs "
                  "(%.4f %.4f %.4f %.4f); %.0f%% of pixels covered",
                  d.mean, d.mean * 255, d.p99, d.p99 * 255, d.max, d.worst % width, d.worst / width, x.x, x.y, x.z, x.w, y.x, y.y,
                  y.z, y.w, 100 * d.covered);
    return s;
}

// A --out-raw file of frame s's size, or nothing.
inline std::vector<glm::vec4> read_raw(const std::string& path, const FrameSettings& s) {
    std::ifstream in(path, std::ios::binary);
    std::vector<glm::vec4> image(size_t(s.width) * s.height);
    const std::streamsize bytes = std::streamsize(image.size() * sizeof(glm::vec4));
    if (!in.read(reinterpret_cast<char*>(image.data()), bytes) || in.peek() != std::ifstream::traits_type::eof()) return {};
    return image;
}

inline std::string write_vtu(vtkUnstructuredGrid* grid, const std::string& path) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetFileName(path.c_str());
    writer->SetInputData(grid);
    if (writer->Write() != 1) throw std::runtime_error("cannot write " + path);
    return path;
}

// The cube with corners v (VTK hexahedron order) as its six Kuhn tets, all written positive.
inline void insert_kuhn_tets(vtkUnstructuredGrid* grid, vtkPoints* points, const vtkIdType (&v)[8]) {
    const int paths[6][2] = {{1, 2}, {3, 2}, {1, 5}, {4, 5}, {3, 7}, {4, 7}};
    for (const auto& p : paths) {
        vtkIdType t[4] = {v[0], v[p[0]], v[p[1]], v[6]};
        // Half of the Kuhn tets come out mirrored; write them all positive.
        double a[3], b[3], c[3], o[3];
        points->GetPoint(t[0], o);
        points->GetPoint(t[1], a);
        points->GetPoint(t[2], b);
        points->GetPoint(t[3], c);
        glm::dvec3 e1(a[0] - o[0], a[1] - o[1], a[2] - o[2]), e2(b[0] - o[0], b[1] - o[1], b[2] - o[2]),
            e3(c[0] - o[0], c[1] - o[1], c[2] - o[2]);
        if (glm::dot(glm::cross(e1, e2), e3) < 0) std::swap(t[1], t[2]);
        grid->InsertNextCell(VTK_TETRA, 4, t);
    }
}

// The slope of write_mixed_mesh's linear field.
constexpr glm::vec3 MIXED_SLOPE{0.4f, -0.25f, 0.6f};

// Hexahedra, cubes split into six pyramids around their centre, cubes split into two wedges,
// conforming, and one column of cubes split into Kuhn tets (their faces toward the hexahedra do
// not conform), with a smooth field, or with linear, 0.3 + MIXED_SLOPE . x: a mesh of all four
// cell types.
inline std::string write_mixed_mesh(const std::string& dir, bool linear = false) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    const int n = 4;
    auto id = [&](int i, int j, int k) { return vtkIdType(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) points->InsertNextPoint(i, j, 0.7 * k);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                vtkIdType v[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                                  id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
                if (j == 1) {
                    // Pyramids over the six faces (outward order) with the cube's centre as apex.
                    vtkIdType c = points->InsertNextPoint(i + 0.5, j + 0.5, 0.7 * (k + 0.5));
                    const int faces[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
                    for (const auto& f : faces) {
                        vtkIdType p[5] = {v[f[0]], v[f[3]], v[f[2]], v[f[1]], c};  // base seen from the apex, then the apex
                        grid->InsertNextCell(VTK_PYRAMID, 5, p);
                    }
                } else if (i == 2) {
                    // Two wedges, their triangles on the cube's bottom and top, split along 0-2.
                    vtkIdType a[6] = {v[0], v[2], v[1], v[4], v[6], v[5]};
                    vtkIdType b[6] = {v[0], v[3], v[2], v[4], v[7], v[6]};
                    grid->InsertNextCell(VTK_WEDGE, 6, a);
                    grid->InsertNextCell(VTK_WEDGE, 6, b);
                } else if (i == 0 && j == 3) {
                    insert_kuhn_tets(grid, points, v);
                } else {
                    grid->InsertNextCell(VTK_HEXAHEDRON, 8, v);
                }
            }
    grid->SetPoints(points);
    auto f = vtkSmartPointer<vtkFloatArray>::New();
    f->SetName("f");
    for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) {
        double x[3];
        points->GetPoint(p, x);
        f->InsertNextValue(linear ? float(0.3 + MIXED_SLOPE.x * x[0] + MIXED_SLOPE.y * x[1] + MIXED_SLOPE.z * x[2])
                                  : float(std::sin(1.3 * x[0]) + 0.5 * x[1] * x[2] + 0.2 * x[0] * x[1]));
    }
    grid->GetPointData()->AddArray(f);
    return write_vtu(grid, dir + "/mixed.vtu");
}

inline std::string temp_dir() {
    char pattern[] = "/tmp/shellmarch-marcher-XXXXXX";
    return mkdtemp(pattern);
}

// A 2 x 2 x 1 box of Kuhn tets (cell size 0.5), all positive, with f = 1 everywhere, or with
// f = 1 + z (ramp).
inline std::string write_tet_box(const std::string& dir, bool ramp = false) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    const int nx = 4, nz = 2;
    auto id = [&](int i, int j, int k) { return vtkIdType(i + (nx + 1) * (j + (nx + 1) * k)); };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= nx; ++j)
            for (int i = 0; i <= nx; ++i) points->InsertNextPoint(0.5 * i, 0.5 * j, 0.5 * k);
    grid->SetPoints(points);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < nx; ++j)
            for (int i = 0; i < nx; ++i) {
                vtkIdType v[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                                  id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
                insert_kuhn_tets(grid, points, v);
            }
    auto f = vtkSmartPointer<vtkFloatArray>::New();
    f->SetName("f");
    for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) f->InsertNextValue(ramp ? 1.0f + float(points->GetPoint(p)[2]) : 1.0f);
    grid->GetPointData()->AddArray(f);
    return write_vtu(grid, dir + "/box.vtu");

}

// A constant colour and opacity over [lo, hi].
inline TransferFunction constant_tf(glm::vec3 colour, float opacity, float lo = 0.0f, float hi = 2.0f) {
    TransferFunction tf;
    tf.rgb = {{lo, colour.x, colour.y, colour.z}, {hi, colour.x, colour.y, colour.z}};
    tf.opacity = {{lo, opacity}, {hi, opacity}};
    return tf;
}

// Straight down through write_tet_box's 1-unit thickness with a constant transfer function
// (colour (1, 0.5, 0.25), opacity 0.2 per 0.1 units) and no early termination. An odd size puts
// the central ray exactly along the grid's vertical edges and through its vertices, and the
// diagonal pixels' rays in the planes of shared faces.
inline FrameSettings tet_box_view(uint size) {
    FrameSettings s;
    s.width = s.height = size;
    s.view.eye = {1.0f, 1.0f, 5.0f};
    s.view.look = {1.0f, 1.0f, 0.0f};
    s.view.up = {0.0f, 1.0f, 0.0f};
    s.view.fovy_deg = 10.0f;  // every ray crosses the top and the bottom of the box
    s.dt = 0.001f;
    s.unit_distance = 0.1f;
    s.termination = 1.0f;
    s.tf = tabulate(constant_tf({1.0f, 0.5f, 0.25f}, 0.2f));
    return s;
}

// 1 - exp(-sigma d) for pixel (x, y) of tet_box_view, and how far one sample can move it.
inline double tet_box_alpha(const FrameSettings& s, uint x, uint y, double& one_sample) {
    double sigma = -std::log(1.0 - 0.2) / 0.1;
    double h = std::tan(glm::radians(double(s.view.fovy_deg)) / 2);  // the contract's primary ray
    double sx = (2 * (x + 0.5) / s.width - 1) * h, sy = (1 - 2 * (y + 0.5) / s.height) * h;
    double thickness = std::sqrt(1 + sx * sx + sy * sy);
    one_sample = std::exp(-sigma * thickness) * (std::exp(sigma * s.dt) - 1.0);
    return 1.0 - std::exp(-sigma * thickness);
}

}  // namespace render_check
