// Images that `shellmarch render` writes, read and compared, and small meshes written at test
// time to render: shared by the app tests that render (test_render_cli, test_polyhedra_cli).
// Include after tests/app/run_binary.h.
#pragma once

#include "tests/app/run_binary.h"

#include <glm/common.hpp>
#include <glm/ext/vector_double3.hpp>
#include <glm/ext/vector_int3.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace app_test {

constexpr float one_level = 1.0f / 255.0f;

struct Image {
    int w = 0, h = 0;
    std::vector<float> rgba;  // premultiplied, top row first
    const float* px(int x, int y) const { return &rgba[(size_t(y) * size_t(w) + size_t(x)) * 4]; }
    int covered() const {
        int n = 0;
        for (size_t i = 3; i < rgba.size(); i += 4) n += rgba[i] > 0.0f;
        return n;
    }
};

// Reads a --out-raw file of w*h pixels and checks its contract: the size, finite values,
// alpha in [0, 1], colour <= alpha (premultiplied), colour >= 0.
inline ::testing::AssertionResult load_raw(const std::string& path, int w, int h, Image& img) {
    std::string bytes = slurp(path);
    if (bytes.size() != size_t(w) * size_t(h) * 16)
        return ::testing::AssertionFailure() << path << ": " << bytes.size() << " bytes, expected " << w << "*" << h
                                             << "*16 = " << size_t(w) * size_t(h) * 16;
    img.w = w;
    img.h = h;
    img.rgba.resize(bytes.size() / 4);
    std::memcpy(img.rgba.data(), bytes.data(), bytes.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = img.px(x, y);
            auto where = [&] {
                std::ostringstream s;
                s << path << ": pixel (" << x << ", " << y << ") = (" << p[0] << ", " << p[1] << ", " << p[2] << ", "
                  << p[3] << ")";
                return s.str();
            };
            for (int c = 0; c < 4; ++c)
                if (!std::isfinite(p[c])) return ::testing::AssertionFailure() << where() << " is not finite";
            if (p[3] < 0.0f || p[3] > 1.0f) return ::testing::AssertionFailure() << where() << ": alpha outside [0, 1]";
            for (int c = 0; c < 3; ++c)
                if (p[c] > p[3] + 1e-6f || p[c] < -1e-6f)
                    return ::testing::AssertionFailure() << where() << ": not premultiplied colour in [0, alpha]";
        }
    return ::testing::AssertionSuccess();
}

inline float max_diff(const Image& a, const Image& b) {
    if (a.rgba.size() != b.rgba.size()) return INFINITY;
    float d = 0.0f;
    for (size_t i = 0; i < a.rgba.size(); ++i) d = std::max(d, std::fabs(a.rgba[i] - b.rgba[i]));
    return d;
}

inline std::string diff_text(const Image& a, const Image& b) {
    float d = max_diff(a, b);
    return "largest channel difference " + std::to_string(d) + " (" + std::to_string(d * 255.0f) + "/255)";
}

// `render FILE --size WxH --out-raw DIR/NAME.raw -q EXTRA...`: expects exit 0 and a valid raw image.
inline ::testing::AssertionResult render_raw(const std::string& file, int w, int h, const std::vector<std::string>& extra,
                                      const TempDir& dir, const std::string& name, Image& img, RunResult* r_out = nullptr) {
    std::vector<std::string> args{"render", file, "--size", std::to_string(w) + "x" + std::to_string(h),
                                  "--out-raw", dir / (name + ".raw"), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    RunResult r = run(args);
    if (r_out) *r_out = r;
    if (!(r.exited && r.code == 0)) return exits_with(r, 0);
    ::testing::AssertionResult ok = load_raw(dir / (name + ".raw"), w, h, img);
    if (!ok) return ok << r.describe();
    return ok;
}

inline std::string write_vtu(vtkUnstructuredGrid* grid, const std::string& path) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetFileName(path.c_str());
    writer->SetInputData(grid);
    if (writer->Write() != 1) throw std::runtime_error("could not write " + path);
    return path;
}

// a and b the same image but for float rounding, and a shows the mesh: within 2/255 but for at
// most one in a hundred of a's pixels (points that round about another origin can tip a ray that
// grazes an edge, as a partition can), and within 0.25/255 on average.
inline ::testing::AssertionResult same_image(const Image& a, const Image& b) {
    const int covered = a.covered();
    if (covered < 50) return ::testing::AssertionFailure() << "the reference image is nearly blank: " << covered << " pixels";
    if (a.rgba.size() != b.rgba.size()) return ::testing::AssertionFailure() << "the images differ in size";
    int off = 0;
    double sum = 0.0;
    for (size_t p = 0; p < a.rgba.size() / 4; ++p) {
        float d = 0.0f;
        for (size_t c = 0; c < 4; ++c) d = std::max(d, std::fabs(a.rgba[4 * p + c] - b.rgba[4 * p + c]));
        off += d > 2.0f * one_level;
        sum += d;
    }
    double mean = sum / double(a.rgba.size() / 4);
    if (off * 100 > covered || mean > 0.25 * one_level)
        return ::testing::AssertionFailure() << off << " of " << covered << " covered pixels over 2/255, mean " << mean * 255.0
                                             << "/255, " << diff_text(a, b);
    return ::testing::AssertionSuccess();
}

// A grid of (2n+1)^3 points over the unit cube, optionally bent so that the cells' edges curve,
// and cells over it, written as a .vtu with the point field f(x, y, z).
struct GridMesh {
    int n = 2;          // coarse cells along each axis; the grid has 2n + 1 points along each
    bool bent = false;
    glm::dvec3 at(int i, int j, int k) const {
        glm::dvec3 p = glm::dvec3(i, j, k) / double(2 * n);
        if (bent) p += 0.06 * glm::dvec3(std::sin(3.0 * p.y), std::sin(2.5 * p.z), std::sin(2.0 * p.x));
        return p;
    }
    int id(glm::ivec3 g) const { return (g.z * (2 * n + 1) + g.y) * (2 * n + 1) + g.x; }
    // With a cell array "part": each cell's index mod 2.
    std::string write(const TempDir& dir, const std::string& name, int type, const std::vector<std::vector<int>>& cells,
                      double (*f)(glm::dvec3), bool parts = false) const {
        auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
        auto points = vtkSmartPointer<vtkPoints>::New();
        points->SetDataTypeToDouble();
        auto values = vtkSmartPointer<vtkDoubleArray>::New();
        values->SetName("f");
        for (int k = 0; k <= 2 * n; ++k)
            for (int j = 0; j <= 2 * n; ++j)
                for (int i = 0; i <= 2 * n; ++i) {
                    glm::dvec3 p = at(i, j, k);
                    points->InsertNextPoint(p.x, p.y, p.z);
                    values->InsertNextValue(f(p));
                }
        grid->SetPoints(points);
        grid->GetPointData()->AddArray(values);
        auto part = vtkSmartPointer<vtkDoubleArray>::New();
        part->SetName("part");
        for (const auto& c : cells) {
            std::vector<vtkIdType> ids(c.begin(), c.end());
            grid->InsertNextCell(type, vtkIdType(ids.size()), ids.data());
            part->InsertNextValue(double(part->GetNumberOfTuples() % 2));
        }
        if (parts) grid->GetCellData()->AddArray(part);
        return write_vtu(grid, dir / name);
    }
};

// A cell's nodes where VTK's parametric coordinates put them, on the grid: corner + r * (a - corner)
// + s * (b - corner) + t * (c - corner), in grid steps.
inline std::vector<int> nodes_at(const GridMesh& m, vtkCell* cell, glm::ivec3 corner, glm::ivec3 a, glm::ivec3 b, glm::ivec3 c) {
    std::vector<int> ids;
    const double* pc = cell->GetParametricCoords();
    for (vtkIdType k = 0; k < cell->GetNumberOfPoints(); ++k) {
        glm::dvec3 g = glm::dvec3(corner) + pc[3 * k] * glm::dvec3(a - corner) + pc[3 * k + 1] * glm::dvec3(b - corner) +
                       pc[3 * k + 2] * glm::dvec3(c - corner);
        ids.push_back(m.id(glm::ivec3(glm::round(g))));
    }
    return ids;
}

inline double linear_field(glm::dvec3 p) { return p.x + 2.0 * p.y + 3.0 * p.z; }
inline double curved_field(glm::dvec3 p) { return std::sin(4.0 * p.x) + p.y * p.z + 0.5 * p.z; }

inline ::testing::AssertionResult render_both(const std::string& a_file, const std::string& b_file, const TempDir& dir, Image& a, Image& b) {
    const std::vector<std::string> view{"--field", "f", "--camera", "2.2,1.5,2.7:0.5,0.5,0.5:0,1,0:25", "--dt", "0.004",
                                        "--unit-distance", "0.15"};
    ::testing::AssertionResult ok = render_raw(a_file, 48, 40, view, dir, "a", a);
    if (!ok) return ok;
    return render_raw(b_file, 48, 40, view, dir, "b", b);
}

inline uint64_t info_number(const std::string& file, const std::string& key) {
    RunResult r = run({"info", file, "--json", "-q"});
    if (!(r.exited && r.code == 0)) return uint64_t(-1);
    return nlohmann::json::parse(r.out).value(key, uint64_t(-1));
}

}  // namespace app_test
