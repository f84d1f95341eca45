// The shared element tables against VTK, and the XOR records on single elements.
#include "renderer/mesh/cells.h"
#include "shaders/shared/elements.h"
#include "shaders/shared/interpolate.h"
#include "tests/unit/xor_check.h"

#include <vtkHexahedron.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkPyramid.h>
#include <vtkTetra.h>
#include <vtkWedge.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>

using namespace sm;

namespace {

const vtkIdType* vtk_face(uint type, uint face) {
    switch (type) {
        case SM_TET: return vtkTetra::GetFaceArray(face);
        case SM_PYR: return vtkPyramid::GetFaceArray(face);
        case SM_WED: return vtkWedge::GetFaceArray(face);
        default: return vtkHexahedron::GetFaceArray(face);
    }
}

vtkSmartPointer<vtkCell3D> vtk_cell(uint type) {
    switch (type) {
        case SM_TET: return vtkSmartPointer<vtkTetra>::New();
        case SM_PYR: return vtkSmartPointer<vtkPyramid>::New();
        case SM_WED: return vtkSmartPointer<vtkWedge>::New();
        default: return vtkSmartPointer<vtkHexahedron>::New();
    }
}

// A well-formed cell of each type, ids 0..n-1. VTK documents the wedge's base (0,1,2) as facing
// away from (3,4,5), which is the mirror of its parametric coordinates; take its word.
std::vector<glm::vec3> reference_points(uint type) {
    auto cell = vtk_cell(type);
    const double* pc = cell->GetParametricCoords();
    std::vector<glm::vec3> p;
    for (uint k = 0; k < SM_VERTEX_COUNT[type]; ++k) {
        glm::vec3 x(float(pc[3 * k]), float(pc[3 * k + 1]), float(pc[3 * k + 2]));
        if (type == SM_WED) x.z = -x.z;
        p.push_back(x);
    }
    return p;
}

const char* const names[] = {"tet", "pyramid", "wedge", "hex"};

}  // namespace

TEST(FaceTables, MatchVtkFaceArrays) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        auto cell = vtk_cell(t);
        ASSERT_EQ(SM_FACE_COUNT[t], uint(cell->GetNumberOfFaces())) << names[t];
        ASSERT_EQ(SM_VERTEX_COUNT[t], uint(cell->GetNumberOfPoints())) << names[t];
        for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
            const vtkIdType* vtk = vtk_face(t, f);
            uint n = sm_face_size(t, f);
            EXPECT_EQ(n, vtk[3] < 0 ? 3u : 4u) << names[t] << " face " << f;
            for (uint k = 0; k < n; ++k)
                EXPECT_EQ(sm_face_vertex(t, f, k), uint(vtk[k])) << names[t] << " face " << f << " vertex " << k;
        }
    }
}

TEST(FaceTables, FacesPointOutOfWellFormedCells) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        std::vector<glm::vec3> p = reference_points(t);
        glm::vec3 centre = std::accumulate(p.begin(), p.end(), glm::vec3(0.0f)) / float(p.size());
        for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
            uint n = sm_face_size(t, f);
            glm::vec3 a = p[sm_face_vertex(t, f, 0)], b = p[sm_face_vertex(t, f, 1)], c = p[sm_face_vertex(t, f, 2)];
            glm::vec3 face_centre(0.0f);
            for (uint k = 0; k < n; ++k) face_centre += p[sm_face_vertex(t, f, k)] / float(n);
            EXPECT_GT(glm::dot(glm::cross(b - a, c - a), face_centre - centre), 0.0f) << names[t] << " face " << f;
        }
        std::vector<uint> ids(SM_VERTEX_COUNT[t]);
        std::iota(ids.begin(), ids.end(), 0u);
        EXPECT_GT(signed_volume(t, ids.data(), p), 0.0) << names[t];
        mirror(t, ids.data());
        EXPECT_LT(signed_volume(t, ids.data(), p), 0.0) << names[t] << " mirrored";
    }
}

TEST(FaceTables, MirrorMapsFacesToFaces) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        std::vector<uint> ids(SM_VERTEX_COUNT[t]);
        std::iota(ids.begin(), ids.end(), 0u);
        std::vector<uint> m = ids;
        mirror(t, m.data());
        std::set<std::set<uint>> faces, mirrored;
        for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
            std::set<uint> a, b;
            for (uint k = 0; k < sm_face_size(t, f); ++k) {
                a.insert(ids[sm_face_vertex(t, f, k)]);
                b.insert(m[sm_face_vertex(t, f, k)]);
            }
            faces.insert(a);
            mirrored.insert(b);
        }
        EXPECT_EQ(faces, mirrored) << names[t];
    }
}

TEST(ElementIds, EncodeDecode) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (uint i : {0u, 1u, 12345u, SM_MAX_ELEMENT_INDEX}) {
            uint code = sm_encode_element(t, i);
            EXPECT_NE(code, SM_NO_ELEMENT);
            EXPECT_EQ(sm_element_type(code), t);
            EXPECT_EQ(sm_element_index(code), i);
        }
    }
}

TEST(QuadSplit, BothSidesOfAFaceSeeTheSameTriangles) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 100; ++trial) {
        uint q[4];
        for (uint& x : q) x = rng() % 1000;
        uint back[4] = {q[0], q[3], q[2], q[1]};  // the same face seen from the other side
        auto triangles = [](const uint (&f)[4]) {
            uint r = sm_quad_split(f);
            std::set<std::set<uint>> s;
            s.insert({f[r], f[(r + 1) % 4], f[(r + 2) % 4]});
            s.insert({f[r], f[(r + 2) % 4], f[(r + 3) % 4]});
            return s;
        };
        EXPECT_EQ(triangles(q), triangles(back)) << q[0] << " " << q[1] << " " << q[2] << " " << q[3];
    }
}

TEST(XorRecords, EveryFaceOfSingleElementsRebuildsTheIds) {
    std::mt19937 rng(11);
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (int trial = 0; trial < 200; ++trial) {
            std::vector<uint> ids;
            while (ids.size() < SM_VERTEX_COUNT[t]) {
                uint x = rng() % 100000;
                if (std::find(ids.begin(), ids.end(), x) == ids.end()) ids.push_back(x);
            }
            canonicalize(t, ids.data());
            uint v[8];
            std::copy(ids.begin(), ids.end(), v);
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                // The face as this element lists it, starting anywhere: how a neighbour hands it over.
                uint n = sm_face_size(t, f), K[4] = {SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT};
                uint start = rng() % n;
                for (uint k = 0; k < n; ++k) K[k] = v[sm_face_vertex(t, f, (start + k) % n)];
                std::string why = check_rebuild(t, v, K, n);
                EXPECT_TRUE(why.empty()) << names[t] << " face " << f << ": " << why;
            }
        }
    }
}

TEST(XorRecords, ForeignFaceIsRejected) {
    uint v[8] = {10, 11, 12, 13, 14, 0, 0, 0};
    PyrRecord p = pyr_record(v);
    uint K[4] = {10, 11, 99, SM_NO_ELEMENT};  // no apex: not a side of this pyramid
    uint out[8];
    EXPECT_FALSE(sm_pyr_vertices(p, K, 3u, out));
    uint w[8] = {20, 21, 22, 23, 24, 25, 0, 0};
    uint L[4] = {21, 22, 25, 99};  // neither v0 nor v4: no face of this wedge
    EXPECT_FALSE(sm_wed_vertices(wed_record(w), L, 4u, out));
}

// The marcher's Newton iteration and shape functions against VTK's EvaluatePosition in distorted
// cells: the same value at random points, from the parametric centre (the first sample in an
// element) and from a nearby start (the samples after it).
TEST(Interpolation, NewtonFindsVtksValueInDistortedCells) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst = 0.0;
    for (uint t : {SM_PYR, SM_WED, SM_HEX}) {
        for (int trial = 0; trial < 50; ++trial) {
            auto cell = vtk_cell(t);
            const double* ref = cell->GetParametricCoords();
            const uint n = SM_VERTEX_COUNT[t];
            vec3 p[8] = {};
            float f[8] = {};
            for (uint k = 0; k < n; ++k) {
                double x[3];
                for (int a = 0; a < 3; ++a) x[a] = 3.0 * ref[3 * k + a] + 0.4 * (unit(rng) - 0.5) + 10.0;
                cell->GetPoints()->SetPoint(k, x);
                cell->GetPointIds()->SetId(k, k);
                p[k] = vec3(float(x[0]), float(x[1]), float(x[2]));
                f[k] = float(unit(rng));
            }
            for (int sample = 0; sample < 20; ++sample) {
                double pc[3] = {0.05 + 0.9 * unit(rng), 0.05 + 0.9 * unit(rng), 0.05 + 0.85 * unit(rng)};
                if (t == SM_WED && pc[0] + pc[1] > 0.95) {
                    pc[0] *= 0.5;
                    pc[1] *= 0.5;
                }
                double x[3], weights[8];
                int sub = 0;
                cell->EvaluateLocation(sub, pc, x, weights);
                double closest[3], found[3], dist2;
                ASSERT_EQ(cell->EvaluatePosition(x, closest, sub, found, dist2, weights), 1) << names[t];
                double expected = 0.0;
                for (uint k = 0; k < n; ++k) expected += weights[k] * f[k];
                const vec3 xf{float(x[0]), float(x[1]), float(x[2])};
                const vec3 near = vec3(float(pc[0]), float(pc[1]), float(pc[2])) + 0.05f * vec3(1.0f, -1.0f, 0.5f);
                const IsoPoly poly = sm_iso_poly(t, p, f);
                for (vec3 start : {sm_parametric_centre(t), near}) {
                    vec3 q = start;
                    sm_poly_newton(poly, xf, q);
                    const double got = sm_poly_at(poly, q).w;
                    worst = std::max(worst, std::abs(got - expected));
                    EXPECT_NEAR(got, expected, 2e-5) << names[t] << " trial " << trial << " at pc (" << pc[0] << ", " << pc[1] << ", "
                                                     << pc[2] << "), start (" << start.x << ", " << start.y << ", " << start.z << ")";
                }
            }
        }
    }
    std::printf("largest |shellmarch - VTK| over the samples: %.3g (values in [0, 1])\n", worst);
}
