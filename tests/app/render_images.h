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
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace app_test {

constexpr float one_level = 1.0f / 255.0f;

inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("could not write " + path);
}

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
    using Cells = std::vector<std::vector<int>>;
    // The grid's cubes as hexahedra (first), and the same region as the quadratic hexahedra
    // `coarse` (a vtkQuadraticHexahedron, say; none if null) over 2x2x2 of them (second).
    std::pair<Cells, Cells> hexes(vtkCell* coarse) const;
    // Each grid square's two triangles across its (1,0)-(0,1) diagonal as wedges one grid step
    // high (first), and the same region as the quadratic wedges `coarse` over 2x2x2 squares (second).
    std::pair<Cells, Cells> wedges(vtkCell* coarse) const;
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

inline std::pair<GridMesh::Cells, GridMesh::Cells> GridMesh::hexes(vtkCell* coarse) const {
    const glm::ivec3 corner[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    std::pair<Cells, Cells> c;
    for (int k = 0; k < 2 * n; ++k)
        for (int j = 0; j < 2 * n; ++j)
            for (int i = 0; i < 2 * n; ++i) {
                std::vector<int> h;
                for (glm::ivec3 v : corner) h.push_back(id(glm::ivec3(i, j, k) + v));
                c.first.push_back(h);
                glm::ivec3 o(i, j, k);
                if (coarse && i % 2 == 0 && j % 2 == 0 && k % 2 == 0)
                    c.second.push_back(nodes_at(*this, coarse, o, o + glm::ivec3(2, 0, 0), o + glm::ivec3(0, 2, 0), o + glm::ivec3(0, 0, 2)));
            }
    return c;
}

inline std::pair<GridMesh::Cells, GridMesh::Cells> GridMesh::wedges(vtkCell* coarse) const {
    // A square's two triangles, wedge corners in VTK order.
    auto triangles = [](glm::ivec3 o, int size) {
        return std::array<std::array<glm::ivec3, 3>, 2>{{{o, o + glm::ivec3(size, 0, 0), o + glm::ivec3(0, size, 0)},
                                                          {o + glm::ivec3(size, 0, 0), o + glm::ivec3(size, size, 0), o + glm::ivec3(0, size, 0)}}};
    };
    std::pair<Cells, Cells> c;
    for (int k = 0; k < 2 * n; ++k)
        for (int j = 0; j < 2 * n; ++j)
            for (int i = 0; i < 2 * n; ++i) {
                glm::ivec3 o(i, j, k);
                for (const auto& t : triangles(o, 1)) {
                    std::vector<int> w;
                    for (int layer = 0; layer < 2; ++layer)
                        for (glm::ivec3 v : t) w.push_back(id(v + glm::ivec3(0, 0, layer)));
                    c.first.push_back(w);
                }
                if (coarse && i % 2 == 0 && j % 2 == 0 && k % 2 == 0)
                    for (const auto& t : triangles(o, 2)) c.second.push_back(nodes_at(*this, coarse, t[0], t[1], t[2], t[0] + glm::ivec3(0, 0, 2)));
            }
    return c;
}

inline double linear_field(glm::dvec3 p) { return p.x + 2.0 * p.y + 3.0 * p.z; }
inline double curved_field(glm::dvec3 p) { return std::sin(4.0 * p.x) + p.y * p.z + 0.5 * p.z; }

// The view of the unit cube that render_both and three_ranks_equal_one take, at 48x40.
inline const std::vector<std::string> unit_cube_view{"--field", "f", "--camera", "2.2,1.5,2.7:0.5,0.5,0.5:0,1,0:25", "--dt",
                                                    "0.004", "--unit-distance", "0.15"};

inline ::testing::AssertionResult render_both(const std::string& a_file, const std::string& b_file, const TempDir& dir, Image& a, Image& b) {
    ::testing::AssertionResult ok = render_raw(a_file, 48, 40, unit_cube_view, dir, "a", a);
    if (!ok) return ok;
    return render_raw(b_file, 48, 40, unit_cube_view, dir, "b", b);
}

// The file cut into clusters by METIS (after its cells are cut), on one rank and spread over two
// workers, with every fragment kept (two-pass), as the MPI tests compare: within 1/255.
inline ::testing::AssertionResult three_ranks_equal_one(const std::string& file, const TempDir& dir) {
    std::vector<std::string> one{"render", file, "--out-raw", dir / "one.raw", "--partition", "3", "--size", "48x40",
                                 "--fragments", "two-pass", "-q"};
    one.insert(one.end(), unit_cube_view.begin(), unit_cube_view.end());
    std::vector<std::string> three = one;
    three[3] = dir / "three.raw";
    ::testing::AssertionResult ok = exits_with(run(one), 0);
    if (ok) ok = exits_with(run_mpi(3, three), 0);
    Image c, d;
    if (ok) ok = load_raw(dir / "one.raw", 48, 40, c);
    if (ok) ok = load_raw(dir / "three.raw", 48, 40, d);
    if (!ok) return ok;
    if (c.covered() < 50) return ::testing::AssertionFailure() << "the one-rank image is nearly blank";
    if (max_diff(c, d) > one_level) return ::testing::AssertionFailure() << "3 ranks, 3 clusters against 1 rank: " << diff_text(c, d);
    return ::testing::AssertionSuccess();
}

inline uint64_t info_number(const std::string& file, const std::string& key) {
    RunResult r = run({"info", file, "--json", "-q"});
    if (!(r.exited && r.code == 0)) return uint64_t(-1);
    return nlohmann::json::parse(r.out).value(key, uint64_t(-1));
}

}  // namespace app_test
