// Derived points (renderer/mesh/derived_points.h) on grids built here: a polyhedron's children
// fill it with positive volumes whichever way its faces turn, a polygon shared by two polyhedra
// is one centre, a serendipity cell's made nodes sit where VTK's own shape functions put them and
// carry the values they interpolate, and a grid without such cells makes nothing.
#include "renderer/mesh/derived_points.h"

#include "core/errors.h"
#include "shaders/shared/elements.h"

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <vtkCellType.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkQuadraticHexahedron.h>
#include <vtkQuadraticPyramid.h>
#include <vtkQuadraticTetra.h>
#include <vtkQuadraticWedge.h>
#include <vtkSmartPointer.h>
#include <vtkTriQuadraticHexahedron.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <vector>

using namespace sm;

namespace {

using Grid = vtkSmartPointer<vtkUnstructuredGrid>;

Grid grid_of(const std::vector<glm::dvec3>& points) {
    Grid g = Grid::New();
    auto p = vtkSmartPointer<vtkPoints>::New();
    p->SetDataTypeToDouble();
    for (const glm::dvec3& x : points) p->InsertNextPoint(x.x, x.y, x.z);
    g->SetPoints(p);
    return g;
}

// A polyhedron from its faces; its point list is their distinct ids.
void insert_polyhedron(vtkUnstructuredGrid* g, const std::vector<std::vector<vtkIdType>>& faces) {
    std::set<vtkIdType> ids;
    std::vector<vtkIdType> stream;
    for (const auto& f : faces) {
        stream.push_back(vtkIdType(f.size()));
        stream.insert(stream.end(), f.begin(), f.end());
        ids.insert(f.begin(), f.end());
    }
    std::vector<vtkIdType> points(ids.begin(), ids.end());
    g->InsertNextCell(VTK_POLYHEDRON, vtkIdType(points.size()), points.data(), vtkIdType(faces.size()), stream.data());
}

// Every point, the piece's and then the derived ones, from the weights.
std::vector<glm::dvec3> all_points(vtkUnstructuredGrid* g, const DerivedPoints& d) {
    std::vector<glm::dvec3> p;
    for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
        double x[3];
        g->GetPoint(i, x);
        p.emplace_back(x[0], x[1], x[2]);
    }
    for (size_t k = 0; k < d.size(); ++k) {
        glm::dvec3 sum(0.0);
        for (uint64_t j = d.start[k]; j < d.start[k + 1]; ++j) sum += d.term_weight[j] * p[d.term_point[j]];
        p.push_back(sum);
    }
    return p;
}

// A linear cell's signed volume from its faces in VTK's order (shaders/shared/elements.h, whose
// faces a test checks against VTK), positive when their normals point out; quads fanned from
// their first vertex, which is exact for the flat faces of the cells here.
double cell_volume(uint type, const uint32_t* v, const std::vector<glm::dvec3>& p) {
    const glm::dvec3 o = p[v[0]];
    double six = 0.0;
    for (uint f = 0; f < SM_FACE_COUNT[type]; ++f) {
        uint n = sm_face_size(type, f);
        for (uint k = 1; k + 1 < n; ++k) {
            glm::dvec3 a = p[v[sm_face_vertex(type, f, 0)]] - o, b = p[v[sm_face_vertex(type, f, k)]] - o,
                       c = p[v[sm_face_vertex(type, f, k + 1)]] - o;
            six += glm::dot(a, glm::cross(b, c));
        }
    }
    return six / 6.0;
}

struct Children {
    std::vector<double> volumes;
    std::map<uint, int> per_type;
};

Children children_of(vtkUnstructuredGrid* g, const DerivedPoints& d, size_t cell) {
    std::vector<glm::dvec3> p = all_points(g, d);
    Children c;
    uint64_t at = 0;
    for (size_t s = 0; s <= cell; ++s)
        for (uint64_t j = d.child_start[s]; j < d.child_start[s + 1]; ++j) {
            uint t = d.child_type[j];
            if (s == cell) {
                c.volumes.push_back(cell_volume(t, &d.child_ids[at], p));
                ++c.per_type[t];
            }
            at += SM_VERTEX_COUNT[t];
        }
    return c;
}

const std::vector<glm::dvec3> cube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
// The unit cube's faces as VTK's hexahedron lists them, normals out.
const std::vector<std::vector<vtkIdType>> cube_faces = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};

TEST(DerivedPoints, AGridWithoutPolyhedraOrSerendipityCellsMakesNone) {
    Grid g = grid_of(cube);
    vtkIdType hex[8] = {0, 1, 2, 3, 4, 5, 6, 7}, tet[4] = {0, 1, 3, 4};
    g->InsertNextCell(VTK_HEXAHEDRON, 8, hex);
    g->InsertNextCell(VTK_TETRA, 4, tet);
    DerivedPoints d = derive_points(g, "g");
    EXPECT_EQ(d.size(), 0u);
    EXPECT_EQ(d.first, 8u);
    EXPECT_TRUE(d.cells.empty());
    std::vector<double> values(8, 1.0);
    append_derived_values(d, values);
    EXPECT_EQ(values.size(), 8u);
}

TEST(DerivedPoints, ACubeIsSixPositivePyramidsOnItsCentreWhicheverWayItsFacesTurn) {
    for (bool inward : {false, true}) {
        SCOPED_TRACE(inward ? "faces inward" : "faces outward");
        Grid g = grid_of(cube);
        std::vector<std::vector<vtkIdType>> faces = cube_faces;
        if (inward)
            for (auto& f : faces) std::reverse(f.begin(), f.end());
        insert_polyhedron(g, faces);
        DerivedPoints d = derive_points(g, "g");
        ASSERT_EQ(d.size(), 1u);
        EXPECT_EQ(all_points(g, d)[8], glm::dvec3(0.5)) << "the centre is the mean of the eight corners";
        ASSERT_EQ(d.cells, std::vector<int64_t>{0});
        Children c = children_of(g, d, 0);
        EXPECT_EQ(c.per_type[SM_PYR], 6);
        double sum = 0.0;
        for (double v : c.volumes) {
            EXPECT_NEAR(v, 1.0 / 6.0, 1e-12);
            sum += v;
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
        std::vector<double> values = {0, 1, 2, 3, 4, 5, 6, 7};
        append_derived_values(d, values);
        ASSERT_EQ(values.size(), 9u);
        EXPECT_DOUBLE_EQ(values[8], 3.5);
    }
}

// Two hexagonal prisms, one on the other: the hexagon between them is one face centre, and both
// cut it into the same six triangles; tetrahedra fill each prism.
TEST(DerivedPoints, APolygonSharedByTwoPolyhedraIsOneCentreCutAlike) {
    std::vector<glm::dvec3> points;
    for (int layer = 0; layer < 3; ++layer)
        for (int k = 0; k < 6; ++k) points.emplace_back(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0.8 * layer);
    Grid g = grid_of(points);
    auto ring = [](int layer, bool up) {
        std::vector<vtkIdType> f;
        for (int k = 0; k < 6; ++k) f.push_back(6 * layer + (up ? k : (6 - k) % 6));
        return f;
    };
    for (int layer = 0; layer < 2; ++layer) {
        std::vector<std::vector<vtkIdType>> faces = {ring(layer, false), ring(layer + 1, true)};
        for (int k = 0; k < 6; ++k) {
            int n = (k + 1) % 6;
            faces.push_back({6 * layer + k, 6 * layer + n, 6 * (layer + 1) + n, 6 * (layer + 1) + k});
        }
        insert_polyhedron(g, faces);
    }
    DerivedPoints d = derive_points(g, "g");
    EXPECT_EQ(d.size(), 2u + 3u) << "two cell centres and three hexagon centres (the middle one shared)";
    const double prism = 0.8 * 6 * std::sqrt(3.0) / 4;  // six unit triangles, 0.8 high
    std::vector<std::set<std::array<uint32_t, 3>>> hexagon_triangles(2);
    uint64_t at = 0;
    for (size_t s = 0; s < 2; ++s) {
        Children c = children_of(g, d, s);
        EXPECT_EQ(c.per_type[SM_TET], 12);
        EXPECT_EQ(c.per_type[SM_PYR], 6);
        double sum = 0.0;
        for (double v : c.volumes) {
            EXPECT_GT(v, 0.0);
            sum += v;
        }
        EXPECT_NEAR(sum, prism, 1e-12);
        for (uint64_t j = d.child_start[s]; j < d.child_start[s + 1]; ++j) {
            uint t = d.child_type[j];
            const uint32_t* v = &d.child_ids[at];
            at += SM_VERTEX_COUNT[t];
            // A fan tetrahedron: face centre, edge, cell centre. Keep the middle hexagon's.
            bool middle = t == SM_TET && v[1] >= 6 && v[1] < 12 && v[2] >= 6 && v[2] < 12;
            if (!middle) continue;
            std::array<uint32_t, 3> tri = {v[0], v[1], v[2]};
            std::sort(tri.begin(), tri.end());
            hexagon_triangles[s].insert(tri);
        }
    }
    EXPECT_EQ(hexagon_triangles[0].size(), 6u);
    EXPECT_EQ(hexagon_triangles[0], hexagon_triangles[1]) << "both prisms cut the shared hexagon into the same triangles";
}

TEST(DerivedPoints, AFaceThatNamesAPointThePieceLacksIsRefusedNamingTheCell) {
    Grid g = grid_of(cube);
    vtkIdType tet[4] = {0, 1, 3, 4};
    g->InsertNextCell(VTK_TETRA, 4, tet);
    std::vector<std::vector<vtkIdType>> faces = cube_faces;
    faces[5][2] = 99;
    insert_polyhedron(g, faces);
    try {
        derive_points(g, "piece.vtu");
        ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
        std::string m = e.what();
        EXPECT_NE(m.find("piece.vtu: cell 1 refers to point 99"), std::string::npos) << m;
    }
}

// A hex20 on a curved grid: each made node where vtkQuadraticHexahedron maps the hex27 node's
// parametric place, and the value it interpolates there; two hex20 sharing a face make its centre once.
TEST(DerivedPoints, Hex20NodesSitWhereItsShapeFunctionsPutThemAndSharedFacesMakeOne) {
    vtkNew<vtkQuadraticHexahedron> hex20;
    vtkNew<vtkTriQuadraticHexahedron> hex27;
    const double* pc = hex20->GetParametricCoords();
    std::vector<glm::dvec3> points;
    std::vector<double> values;
    auto bend = [](glm::dvec3 p) { return p + 0.1 * glm::dvec3(std::sin(3 * p.y), std::cos(2 * p.z), std::sin(2.5 * p.x)); };
    auto field = [](glm::dvec3 p) { return p.x * p.x - 2 * p.y * p.z + 0.3 * p.x * p.y * p.z + p.z; };
    Grid g = Grid::New();
    auto vtk_points = vtkSmartPointer<vtkPoints>::New();
    vtk_points->SetDataTypeToDouble();
    std::map<std::array<int, 3>, vtkIdType> at;  // points by their place, in half edges
    std::vector<std::array<vtkIdType, 20>> cells(2);
    for (int c = 0; c < 2; ++c)
        for (int k = 0; k < 20; ++k) {
            std::array<int, 3> key = {int(std::lround(2 * (pc[3 * k] + c))), int(std::lround(2 * pc[3 * k + 1])), int(std::lround(2 * pc[3 * k + 2]))};
            auto [it, made] = at.try_emplace(key, vtkIdType(points.size()));
            if (made) {
                glm::dvec3 p = bend(glm::dvec3(key[0], key[1], key[2]) / 2.0);
                points.push_back(p);
                values.push_back(field(glm::dvec3(key[0], key[1], key[2]) / 2.0));
                vtk_points->InsertNextPoint(p.x, p.y, p.z);
            }
            cells[size_t(c)][size_t(k)] = it->second;
        }
    g->SetPoints(vtk_points);
    for (auto& c : cells) g->InsertNextCell(VTK_QUADRATIC_HEXAHEDRON, 20, c.data());
    ASSERT_EQ(points.size(), 32u) << "the second cell shares the first one's x = 1 face";
    DerivedPoints d = derive_points(g, "g");
    EXPECT_EQ(d.size(), 2u * 7u - 1u) << "six face centres and a body centre each, the face at x = 1 once";
    std::vector<glm::dvec3> all = all_points(g, d);
    std::vector<double> v = values;
    append_derived_values(d, v);
    ASSERT_EQ(v.size(), all.size());
    uint64_t id_at = 0;
    const double* pc27 = hex27->GetParametricCoords();
    for (size_t s = 0; s < 2; ++s) {
        // The made nodes among the children's corners.
        std::set<uint32_t> made;
        for (uint64_t j = d.child_start[s]; j < d.child_start[s + 1]; ++j) {
            EXPECT_EQ(d.child_type[j], SM_HEX);
            for (uint k = 0; k < 8; ++k)
                if (d.child_ids[id_at + k] >= d.first) made.insert(d.child_ids[id_at + k]);
            id_at += 8;
        }
        EXPECT_EQ(made.size(), 7u);
        vtkNew<vtkQuadraticHexahedron> cell;
        for (int n = 0; n < 20; ++n) {
            double q[3];
            g->GetPoint(cells[s][size_t(n)], q);
            cell->GetPoints()->SetPoint(n, q);
            cell->GetPointIds()->SetId(n, cells[s][size_t(n)]);
        }
        for (uint32_t id : made) {
            // The parametric place where the cell maps to this point, among hex27's nodes 20-26.
            bool found = false;
            for (int k = 20; k < 27; ++k) {
                double p[3] = {pc27[3 * k], pc27[3 * k + 1], pc27[3 * k + 2]}, x[3], w[20];
                int sub = 0;
                cell->EvaluateLocation(sub, p, x, w);
                if (glm::length(glm::dvec3(x[0], x[1], x[2]) - all[id]) > 1e-12) continue;
                found = true;
                double interpolated = 0.0;
                for (int n = 0; n < 20; ++n) interpolated += w[n] * values[size_t(cells[s][size_t(n)])];
                EXPECT_NEAR(v[id], interpolated, 1e-12) << "made node at hex27 node " << k;
            }
            EXPECT_TRUE(found) << "derived point " << id << " is at none of the hex27 places";
        }
    }
}

// The reference pyramid13, wedge15 and hex20 (corners at VTK's parametric places, apex above the
// base's centre for the pyramid): every child turned as the cell is (VTK's parametric wedge is
// inside out by its own face order), together the cell's volume; the
// pyramid's base centre carries what -1/4 of the corners and 1/2 of the mid-edge nodes make,
// which is a quadratic field's value there.
TEST(DerivedPoints, SerendipityCutsFillTheirCell) {
    struct Case {
        int type;
        vtkSmartPointer<vtkCell> cell;
        double volume;
    };
    std::vector<Case> cases = {{VTK_QUADRATIC_PYRAMID, vtkSmartPointer<vtkQuadraticPyramid>::New(), 1.0 / 3.0},
                               {VTK_QUADRATIC_WEDGE, vtkSmartPointer<vtkQuadraticWedge>::New(), 0.5},
                               {VTK_QUADRATIC_HEXAHEDRON, vtkSmartPointer<vtkQuadraticHexahedron>::New(), 1.0}};
    auto field = [](glm::dvec3 p) { return 1 + p.x - 2 * p.y * p.y + p.x * p.y + 0.5 * p.z * p.z; };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.cell->GetClassName());
        const double* pc = c.cell->GetParametricCoords();
        const int n = int(c.cell->GetNumberOfPoints());
        std::vector<glm::dvec3> points;
        for (int k = 0; k < n; ++k) points.emplace_back(pc[3 * k], pc[3 * k + 1], pc[3 * k + 2]);
        if (c.type == VTK_QUADRATIC_PYRAMID) {
            // VTK's parametric apex is over corner 0; put it over the centre, and its edges' middles with it.
            points[4] = {0.5, 0.5, 1.0};
            for (int e = 4; e < 8; ++e) {
                const vtkIdType* edge = vtkQuadraticPyramid::GetEdgeArray(e);
                points[size_t(edge[2])] = 0.5 * (points[size_t(edge[0])] + points[size_t(edge[1])]);
            }
        }
        Grid g = grid_of(points);
        std::vector<vtkIdType> ids(static_cast<size_t>(n));
        for (int k = 0; k < n; ++k) ids[size_t(k)] = k;
        g->InsertNextCell(c.type, n, ids.data());
        DerivedPoints d = derive_points(g, "g");
        Children children = children_of(g, d, 0);
        const uint linear = c.type == VTK_QUADRATIC_PYRAMID ? SM_PYR : c.type == VTK_QUADRATIC_WEDGE ? SM_WED : SM_HEX;
        const uint32_t corners[8] = {0, 1, 2, 3, 4, 5, 6, 7};
        const double whole = cell_volume(linear, corners, points);
        EXPECT_NEAR(std::abs(whole), c.volume, 1e-12);
        double sum = 0.0;
        for (double v : children.volumes) {
            EXPECT_GT(v * whole, 1e-9) << "a child " << v << " in a cell " << whole;
            sum += v;
        }
        EXPECT_NEAR(sum, whole, 1e-12);
        if (c.type == VTK_QUADRATIC_PYRAMID) {
            EXPECT_EQ(children.per_type[SM_PYR], 6);
            EXPECT_EQ(children.per_type[SM_TET], 4);
            ASSERT_EQ(d.size(), 1u);
            std::vector<glm::dvec3> all = all_points(g, d);
            EXPECT_LT(glm::length(all[size_t(n)] - glm::dvec3(0.5, 0.5, 0.0)), 1e-15);
            std::vector<double> values;
            for (const glm::dvec3& p : points) values.push_back(field(p));
            append_derived_values(d, values);
            EXPECT_NEAR(values[size_t(n)], field({0.5, 0.5, 0.0}), 1e-12);
        }
    }
}

}  // namespace
