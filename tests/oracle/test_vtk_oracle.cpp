// Proves the VTK image oracle against analytic answers: slabs of tetrahedra, hexahedra, voxels,
// wedges and pyramids built here with VTK, with constant and linear fields whose volume rendering
// can be written down in closed form. Then a smoke test on real data and the file readers.
#include "tests/oracle/vtk_oracle.h"

#include <gtest/gtest.h>

#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Vec3 = std::array<double, 3>;
using Field = std::function<double(double, double, double)>;

// ---------------------------------------------------------------------------------------------
// Test meshes: the slab [0,1] x [0,1] x [0,0.5] as nx x ny x nz cubes, each cube one hexahedron
// or voxel, or split into 6 tetrahedra (Kuhn split along its 0-6 diagonal, conforming), 2 wedges,
// or 6 pyramids around an added centre point. `perturb` moves interior lattice points by up to
// perturb * (cube size) per axis (the slab's boundary stays where it is).

enum class Kind { Tet, Hex, Voxel, Wedge, Pyramid };

const char* kind_name(Kind k) {
    switch (k) {
        case Kind::Tet: return "tet";
        case Kind::Hex: return "hex";
        case Kind::Voxel: return "voxel";
        case Kind::Wedge: return "wedge";
        case Kind::Pyramid: return "pyramid";
    }
    return "?";
}

Vec3 point_of(vtkPoints* p, vtkIdType id) {
    Vec3 x;
    p->GetPoint(id, x.data());
    return x;
}
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

void insert(vtkUnstructuredGrid* g, int type, std::vector<vtkIdType> ids) {
    g->InsertNextCell(type, static_cast<vtkIdType>(ids.size()), ids.data());
}

vtkSmartPointer<vtkUnstructuredGrid> slab(Kind kind, int nx = 4, int ny = 4, int nz = 2, double perturb = 0.0,
                                          double z_top = 0.5) {
    const double hx = 1.0 / nx, hy = 1.0 / ny, hz = z_top / nz;
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> jitter(-perturb, perturb);
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    auto lattice = [&](int i, int j, int k) { return static_cast<vtkIdType>(i + (nx + 1) * (j + (ny + 1) * k)); };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) {
                double x = i * hx, y = j * hy, z = k * hz;
                if (perturb > 0.0) {
                    if (i > 0 && i < nx) x += jitter(rng) * hx;
                    if (j > 0 && j < ny) y += jitter(rng) * hy;
                    if (k > 0 && k < nz) z += jitter(rng) * hz;
                }
                pts->InsertNextPoint(x, y, z);
            }
    auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
    g->SetPoints(pts);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::array<vtkIdType, 8> c = {lattice(i, j, k),         lattice(i + 1, j, k),
                                                    lattice(i + 1, j + 1, k), lattice(i, j + 1, k),
                                                    lattice(i, j, k + 1),     lattice(i + 1, j, k + 1),
                                                    lattice(i + 1, j + 1, k + 1), lattice(i, j + 1, k + 1)};
                switch (kind) {
                    case Kind::Hex: insert(g, VTK_HEXAHEDRON, {c.begin(), c.end()}); break;
                    case Kind::Voxel: insert(g, VTK_VOXEL, {c[0], c[1], c[3], c[2], c[4], c[5], c[7], c[6]}); break;
                    case Kind::Tet: {
                        const int tets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                                {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
                        for (const auto& t : tets) {
                            std::vector<vtkIdType> ids = {c[t[0]], c[t[1]], c[t[2]], c[t[3]]};
                            const Vec3 p0 = point_of(pts, ids[0]);
                            if (dot(cross(sub(point_of(pts, ids[1]), p0), sub(point_of(pts, ids[2]), p0)),
                                    sub(point_of(pts, ids[3]), p0)) < 0)
                                std::swap(ids[1], ids[2]);
                            insert(g, VTK_TETRA, ids);
                        }
                        break;
                    }
                    case Kind::Wedge: {
                        // VTK: the normal of (0,1,2) points away from (3,4,5)
                        const int wedges[2][6] = {{0, 1, 2, 4, 5, 6}, {0, 2, 3, 4, 6, 7}};
                        for (const auto& w : wedges) {
                            std::vector<vtkIdType> ids;
                            for (int q : w) ids.push_back(c[q]);
                            const Vec3 p0 = point_of(pts, ids[0]);
                            if (dot(cross(sub(point_of(pts, ids[1]), p0), sub(point_of(pts, ids[2]), p0)),
                                    sub(point_of(pts, ids[3]), p0)) > 0) {
                                std::swap(ids[1], ids[2]);
                                std::swap(ids[4], ids[5]);
                            }
                            insert(g, VTK_WEDGE, ids);
                        }
                        break;
                    }
                    case Kind::Pyramid: {
                        Vec3 centre = {0, 0, 0};
                        for (vtkIdType id : c) {
                            const Vec3 p = point_of(pts, id);
                            for (int a = 0; a < 3; ++a) centre[a] += p[a] / 8.0;
                        }
                        const vtkIdType apex = pts->InsertNextPoint(centre.data());
                        const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                 {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
                        for (const auto& f : faces) {
                            std::vector<vtkIdType> ids = {c[f[0]], c[f[1]], c[f[2]], c[f[3]], apex};
                            // VTK: the base's normal points towards the apex
                            const Vec3 p0 = point_of(pts, ids[0]);
                            if (dot(cross(sub(point_of(pts, ids[1]), p0), sub(point_of(pts, ids[3]), p0)),
                                    sub(centre, p0)) < 0)
                                std::swap(ids[1], ids[3]);
                            insert(g, VTK_PYRAMID, ids);
                        }
                        break;
                    }
                }
            }
    return g;
}

void add_field(vtkUnstructuredGrid* g, const char* name, const Field& f) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfTuples(g->GetNumberOfPoints());
    for (vtkIdType p = 0; p < g->GetNumberOfPoints(); ++p) {
        const Vec3 x = point_of(g->GetPoints(), p);
        a->SetValue(p, f(x[0], x[1], x[2]));
    }
    g->GetPointData()->AddArray(a);
}

void add_vector_field(vtkUnstructuredGrid* g, const char* name, const std::function<Vec3(const Vec3&)>& f) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(g->GetNumberOfPoints());
    for (vtkIdType p = 0; p < g->GetNumberOfPoints(); ++p) {
        const Vec3 v = f(point_of(g->GetPoints(), p));
        a->SetTuple(p, v.data());
    }
    g->GetPointData()->AddArray(a);
}

oracle::TransferFunction constant_tf(double a, Vec3 rgb) {
    return {{{-10, rgb[0], rgb[1], rgb[2]}, {10, rgb[0], rgb[1], rgb[2]}}, {{-10, a}, {10, a}}};
}

// Colour red = scalar over [lo, hi], constant opacity a.
oracle::TransferFunction red_ramp(double a, double lo = 0.0, double hi = 1.0) {
    return {{{lo, 0, 0, 0}, {hi, 1, 0, 0}}, {{lo, a}, {hi, a}}};
}

std::array<float, 4> pixel(const std::vector<float>& img, const oracle::Params& p, int i, int j) {
    const std::size_t o = (static_cast<std::size_t>(j) * p.width + i) * 4;
    return {img[o], img[o + 1], img[o + 2], img[o + 3]};
}

oracle::Camera down_at(double x, double y, double fovy = 10.0, double eye_z = 3.0) {
    return {{x, y, eye_z}, {x, y, 0.0}, {0, 1, 0}, fovy};
}

// The contract's ray direction of pixel (i, j), for checks of off-centre pixels.
Vec3 ray_dir(const oracle::Camera& cam, const oracle::Params& p, int i, int j) {
    Vec3 f = sub(cam.look, cam.eye);
    const double fn = std::sqrt(dot(f, f));
    for (double& v : f) v /= fn;
    Vec3 r = cross(f, cam.up);
    const double rn = std::sqrt(dot(r, r));
    for (double& v : r) v /= rn;
    const Vec3 u = cross(r, f);
    const double h = std::tan(cam.fovy_deg * M_PI / 360.0), aspect = double(p.width) / p.height;
    const double sx = (2.0 * (i + 0.5) / p.width - 1.0) * h * aspect, sy = (1.0 - 2.0 * (j + 0.5) / p.height) * h;
    Vec3 d;
    for (int a = 0; a < 3; ++a) d[a] = f[a] + sx * r[a] + sy * u[a];
    const double dn = std::sqrt(dot(d, d));
    for (double& v : d) v /= dn;
    return d;
}

// Samples k*dt (k >= 0) whose point lies strictly inside z in (0, z_top); `ambiguous` is set when
// a sample comes within 1e-9 of a face, where either count would be right.
struct Count {
    int n = 0;
    int first = -1;
    bool ambiguous = false;
};
Count samples_in_slab(const Vec3& eye, const Vec3& dir, double dt, double z_top = 0.5) {
    Count c;
    for (int k = 0; k < 100000; ++k) {
        const double z = eye[2] + (k * dt) * dir[2];
        if (std::abs(z) < 1e-9 || std::abs(z - z_top) < 1e-9) c.ambiguous = true;
        if (z > 0.0 && z < z_top) {
            if (c.first < 0) c.first = k;
            ++c.n;
        }
        if (z < -1.0) break;
    }
    return c;
}

// ---------------------------------------------------------------------------------------------
// 1. Constant field in a slab: Beer-Lambert, exactly in its discrete form, and within one sample
//    of the continuous one.

TEST(VtkOracle, ConstantSlabMatchesBeerLambert) {
    auto g = slab(Kind::Tet);
    add_field(g, "f", [](double, double, double) { return 1.0; });
    const double a = 0.3;
    const Vec3 colour = {1.0, 0.5, 0.25};
    const oracle::TransferFunction tf = {{{0, 1, 0.5, 0.25}, {2, 1, 0.5, 0.25}}, {{0, a}, {2, a}}};
    for (double unit : {1.0, 0.25}) {
        oracle::Params p;
        p.width = p.height = 5;
        p.dt = 0.007;  // keeps samples away from the faces at t = 2.5 and 3.0
        p.unit_distance = unit;
        p.field = "f";
        const oracle::Camera cam = down_at(0.5, 0.5);  // the central ray runs along cube edges
        // The tilted rays of pixels (2,0), (0,2), (4,2), (2,4) put sample 358 at z = 0.50011, just
        // above the slab: VTK's FindCell alone would take it (it accepts points up to ~1e-3 of a
        // cell outside); the contract does not.
        const std::vector<float> img = oracle::render(g, p, cam, tf);
        for (int j = 0; j < p.height; ++j)
            for (int i = 0; i < p.width; ++i) {
                SCOPED_TRACE("unit " + std::to_string(unit) + " pixel " + std::to_string(i) + "," + std::to_string(j));
                const Vec3 dir = ray_dir(cam, p, i, j);
                const Count n = samples_in_slab(cam.eye, dir, p.dt);
                ASSERT_FALSE(n.ambiguous);
                const auto px = pixel(img, p, i, j);
                const double discrete = 1.0 - std::pow(1.0 - a, n.n * p.dt / unit);
                EXPECT_NEAR(px[3], discrete, 1e-5);
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], px[3] * colour[c], 1e-6);
                const double d = 0.5 / std::abs(dir[2]);  // thickness along the ray
                const double sigma = -std::log(1.0 - a) / unit;
                const double one_sample = 1.0 - std::pow(1.0 - a, p.dt / unit);
                EXPECT_NEAR(px[3], 1.0 - std::exp(-sigma * d), one_sample);
            }
        // the central ray crosses exactly d = 0.5: 71 samples of 0.007
        EXPECT_EQ(samples_in_slab(cam.eye, ray_dir(cam, p, 2, 2), p.dt).n, 71);
        EXPECT_NEAR(pixel(img, p, 2, 2)[3], 1.0 - std::pow(1.0 - a, 71 * 0.007 / unit), 1e-6);
    }
}

TEST(VtkOracle, RaysThatMissAreEmptyAndTheImageIsTopRowFirst) {
    auto g = slab(Kind::Tet);
    add_field(g, "f", [](double, double, double) { return 1.0; });
    oracle::Params p;
    p.width = 5;
    p.height = 5;
    p.dt = 0.007;
    p.field = "f";
    // Wide view: the corner rays pass beside the slab (offset 0.73 > 0.5 at its top face).
    const std::vector<float> img = oracle::render(g, p, down_at(0.5, 0.5, 40.0), constant_tf(0.3, {1, 1, 1}));
    for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(pixel(img, p, 0, 0)[c], 0.0f);
        EXPECT_EQ(pixel(img, p, 4, 4)[c], 0.0f);
    }
    EXPECT_GT(pixel(img, p, 2, 2)[3], 0.1f);

    // Row 0 is the top: look down at the slab's corner (1, 1) with up = +y; only the bottom-left
    // part of the image (x < 1, y < 1) sees the slab.
    const std::vector<float> corner = oracle::render(g, p, down_at(1.0, 1.0, 20.0), constant_tf(0.3, {1, 1, 1}));
    EXPECT_GT(pixel(corner, p, 0, 4)[3], 0.1f);  // bottom-left
    EXPECT_EQ(pixel(corner, p, 4, 0)[3], 0.0f);  // top-right
    EXPECT_EQ(pixel(corner, p, 0, 0)[3], 0.0f);  // top-left: y > 1
    EXPECT_EQ(pixel(corner, p, 4, 4)[3], 0.0f);  // bottom-right: x > 1
}

TEST(VtkOracle, EyeInsideTheVolumeSamplesFromTZero) {
    auto g = slab(Kind::Hex);
    add_field(g, "f", [](double, double, double) { return 1.0; });
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "f";
    const double a = 0.5;
    // eye at z = 0.2451 looking down: k = 0 .. 35 (t = 0 .. 0.245) are inside
    const std::vector<float> img = oracle::render(g, p, down_at(0.3, 0.6, 10.0, 0.2451), constant_tf(a, {1, 1, 1}));
    EXPECT_NEAR(img[3], 1.0 - std::pow(1.0 - a, 36 * 0.007), 1e-6);
}

// ---------------------------------------------------------------------------------------------
// 2. Linear field f = x: reproduced exactly by every linear and iso-parametric cell (also when
//    the cells are distorted), so with faint constant opacity and red = f the ratio C.r / A is
//    the mean of x over the ray's samples.

struct LinearCase {
    Kind kind;
    double perturb;
};

class LinearField : public ::testing::TestWithParam<LinearCase> {};

TEST_P(LinearField, RedOverAlphaIsX) {
    const LinearCase lc = GetParam();
    auto g = slab(lc.kind, 4, 4, 2, lc.perturb);
    add_field(g, "f", [](double x, double, double) { return x; });
    const double a = 1e-3;
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "f";
    for (double x0 : {0.13, 0.5, 0.77, 0.999}) {
        SCOPED_TRACE(std::string(kind_name(lc.kind)) + " x0 = " + std::to_string(x0));
        // one pixel: its ray is exactly the axis, straight down at (x0, 0.41)
        const std::vector<float> img = oracle::render(g, p, down_at(x0, 0.41), red_ramp(a));
        ASSERT_GT(img[3], 0.0f);
        EXPECT_NEAR(img[0] / img[3], x0, 1e-5);
        EXPECT_EQ(img[1], 0.0f);
        EXPECT_EQ(img[2], 0.0f);
        EXPECT_NEAR(img[3], 1.0 - std::pow(1.0 - a, 71 * p.dt), 1e-7);  // no sample missed
    }
    // Tilted rays of a 7x7 image: C.r / A is x where the ray is half way through the slab.
    oracle::Params q = p;
    q.width = q.height = 7;
    const oracle::Camera cam = down_at(0.45, 0.55, 12.0);
    const std::vector<float> img = oracle::render(g, q, cam, red_ramp(a));
    for (int j = 0; j < q.height; ++j)
        for (int i = 0; i < q.width; ++i) {
            const Vec3 d = ray_dir(cam, q, i, j);
            const double t_mid = (0.25 - cam.eye[2]) / d[2];
            const auto px = pixel(img, q, i, j);
            ASSERT_GT(px[3], 0.0f);
            EXPECT_NEAR(px[0] / px[3], cam.eye[0] + t_mid * d[0], 1e-3) << "pixel " << i << "," << j;
        }
}

INSTANTIATE_TEST_SUITE_P(Cells, LinearField,
                         ::testing::Values(LinearCase{Kind::Tet, 0.0}, LinearCase{Kind::Tet, 0.25},
                                           LinearCase{Kind::Hex, 0.0}, LinearCase{Kind::Hex, 0.25},
                                           LinearCase{Kind::Voxel, 0.0}, LinearCase{Kind::Wedge, 0.0},
                                           LinearCase{Kind::Wedge, 0.2}, LinearCase{Kind::Pyramid, 0.0},
                                           LinearCase{Kind::Pyramid, 0.2}),
                         [](const ::testing::TestParamInfo<LinearCase>& info) {
                             return std::string(kind_name(info.param.kind)) +
                                    (info.param.perturb > 0 ? "_distorted" : "");
                         });

TEST(VtkOracle, HexInterpolationIsTrilinear) {
    // f = x*y*z is trilinear, so a single axis-aligned hexahedron reproduces it exactly (tets
    // would not). Along the vertical ray at (x0, y0) the samples average z: C.r/A = x0 y0 mean(z).
    auto g = slab(Kind::Hex, 1, 1, 1);
    add_field(g, "f", [](double x, double y, double z) { return x * y * z; });
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "f";
    const double x0 = 0.3, y0 = 0.7;
    const std::vector<float> img = oracle::render(g, p, down_at(x0, y0), red_ramp(1e-4, 0.0, 1.0));
    const Count n = samples_in_slab({x0, y0, 3.0}, {0, 0, -1}, p.dt);
    double mean_z = 0.0, w_sum = 0.0, A = 0.0;
    const double alpha = 1.0 - std::pow(1.0 - 1e-4, p.dt);
    for (int k = n.first; k < n.first + n.n; ++k) {  // the compositing weights, nearly uniform
        const double w = (1.0 - A) * alpha;
        mean_z += w * (3.0 - k * p.dt);
        w_sum += w;
        A += w;
    }
    mean_z /= w_sum;
    EXPECT_NEAR(img[0] / img[3], x0 * y0 * mean_z, 1e-5);
    EXPECT_NEAR(mean_z, 0.25, 0.004);
}

TEST(VtkOracle, VectorFieldUsesThePointMagnitude) {
    auto g = slab(Kind::Tet);
    add_vector_field(g, "v", [](const Vec3& x) { return Vec3{3 * x[0], -4 * x[0], 0.0}; });  // |v| = 5x
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "v";
    const std::vector<float> img = oracle::render(g, p, down_at(0.62, 0.3), red_ramp(1e-3, 0.0, 5.0));
    EXPECT_NEAR(img[0] / img[3], 0.62, 1e-5);
}

TEST(VtkOracle, TwoDimensionalCellsAreIgnored) {
    auto g = slab(Kind::Tet);
    add_field(g, "f", [](double x, double, double) { return x; });
    oracle::Params p;
    p.width = p.height = 9;
    p.dt = 0.007;
    p.field = "f";
    const oracle::Camera cam = down_at(0.5, 0.5, 25.0);
    const oracle::TransferFunction tf = red_ramp(0.2);
    const std::vector<float> plain = oracle::render(g, p, cam, tf);
    // A slanted triangle and a quad inside the slab's bounds: VTK would "find" them for points
    // in their bounding boxes, and the contract says they count for nothing.
    auto with2d = slab(Kind::Tet);
    const vtkIdType b = with2d->GetPoints()->GetNumberOfPoints();
    with2d->GetPoints()->InsertNextPoint(0.0, 0.0, 0.05);
    with2d->GetPoints()->InsertNextPoint(1.0, 0.0, 0.45);
    with2d->GetPoints()->InsertNextPoint(0.0, 1.0, 0.45);
    with2d->GetPoints()->InsertNextPoint(1.0, 1.0, 0.05);
    insert(with2d, VTK_TRIANGLE, {b, b + 1, b + 2});
    insert(with2d, VTK_QUAD, {b, b + 1, b + 3, b + 2});
    insert(with2d, VTK_LINE, {b, b + 3});
    add_field(with2d, "f", [](double x, double, double) { return x + 100.0; });  // red saturates at 1
    // overwrite the slab's own points with f = x (the extra points keep 100 + x)
    vtkDataArray* f = with2d->GetPointData()->GetArray("f");
    for (vtkIdType q = 0; q < b; ++q) f->SetComponent(q, 0, with2d->GetPoint(q)[0]);
    const std::vector<float> mixed = oracle::render(with2d, p, cam, tf);
    ASSERT_EQ(plain.size(), mixed.size());
    for (std::size_t q = 0; q < plain.size(); ++q) EXPECT_EQ(plain[q], mixed[q]) << q;
}

// ---------------------------------------------------------------------------------------------
// 3. Early ray termination.

TEST(VtkOracle, OpaqueSampleEndsTheRay) {
    auto g = slab(Kind::Tet);
    add_field(g, "f", [](double, double, double z) { return z; });
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "f";
    const std::vector<float> img = oracle::render(g, p, down_at(0.37, 0.52), red_ramp(1.0));
    const Count n = samples_in_slab({0.37, 0.52, 3.0}, {0, 0, -1}, p.dt);
    ASSERT_EQ(n.first, 358);
    EXPECT_GE(img[3], 0.99f);
    EXPECT_FLOAT_EQ(img[3], 1.0f);
    EXPECT_NEAR(img[0], 3.0 - n.first * p.dt, 1e-6);  // the colour of the first sample inside: z
}

TEST(VtkOracle, RayStopsAfterTheSampleThatCrossesTermination) {
    auto g = slab(Kind::Hex);
    add_field(g, "f", [](double, double, double z) { return z; });
    const double a = 0.9;
    for (double termination : {0.99, 0.995, 0.5}) {
        SCOPED_TRACE("termination " + std::to_string(termination));
        oracle::Params p;
        p.width = p.height = 1;
        p.dt = 0.007;
        p.unit_distance = 0.1;  // per sample: 1 - A falls by 0.1^0.07
        p.termination = termination;
        p.field = "f";
        const double e = p.dt / p.unit_distance;
        // smallest m with 1 - 0.1^(m e) >= termination
        const int m = static_cast<int>(std::ceil(std::log(1.0 - termination) / (e * std::log(1.0 - a))));
        ASSERT_LT(m, 71);  // the ray would go on without termination
        const std::vector<float> img = oracle::render(g, p, down_at(0.37, 0.52), red_ramp(a));
        EXPECT_NEAR(img[3], 1.0 - std::pow(1.0 - a, m * e), 1e-6) << "m = " << m;
        EXPECT_GE(img[3], termination);
        // the colour is the blend of the first m samples' z
        const double alpha = 1.0 - std::pow(1.0 - a, e);
        double A = 0.0, R = 0.0;
        for (int k = 358; k < 358 + m; ++k) {
            R += (1.0 - A) * alpha * (3.0 - k * p.dt);
            A += (1.0 - A) * alpha;
        }
        EXPECT_NEAR(img[0], R, 1e-6);
    }
    // m for 0.99: 0.1^(0.07 m) <= 0.01  <=>  m >= 28.6
    EXPECT_EQ(static_cast<int>(std::ceil(std::log(0.01) / (0.07 * std::log(0.1)))), 29);
}

// ---------------------------------------------------------------------------------------------
// Transfer function: linear between points, clamped outside.

TEST(VtkOracle, TransferFunctionIsPiecewiseLinearAndClamped) {
    auto g = slab(Kind::Hex, 2, 2, 1);
    // f is the constant `value`; one tiny-opacity sample set, so C/A is the colour at value.
    const oracle::TransferFunction tf = {{{0.0, 0.0, 1.0, 0.2}, {1.0, 1.0, 0.0, 0.2}, {3.0, 0.0, 0.0, 1.0}},
                                         {{0.0, 0.01}, {3.0, 0.04}}};
    oracle::Params p;
    p.width = p.height = 1;
    p.dt = 0.007;
    p.field = "f";
    struct Case { double value; Vec3 rgb; double a; };
    for (const Case& c : {Case{-5.0, {0.0, 1.0, 0.2}, 0.01}, Case{0.25, {0.25, 0.75, 0.2}, 0.0125},
                          Case{2.0, {0.5, 0.0, 0.6}, 0.03}, Case{7.0, {0.0, 0.0, 1.0}, 0.04}}) {
        SCOPED_TRACE("value " + std::to_string(c.value));
        vtkNew<vtkUnstructuredGrid> h;
        h->DeepCopy(g);
        add_field(h, "f", [&](double, double, double) { return c.value; });
        const std::vector<float> img = oracle::render(h, p, down_at(0.3, 0.3), tf);
        EXPECT_NEAR(img[3], 1.0 - std::pow(1.0 - c.a, 71 * p.dt), 1e-6);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(img[k] / img[3], c.rgb[k], 1e-5);
    }
}

// ---------------------------------------------------------------------------------------------
// Files: .vtu, legacy .vtk, .pvtu (pieces merged) and .pvd give the in-memory grid's image.

std::filesystem::path scratch_dir() {
    auto d = std::filesystem::temp_directory_path() /
             ("vtk_oracle_test_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    std::filesystem::create_directories(d);
    return d;
}

vtkSmartPointer<vtkUnstructuredGrid> cells_where(vtkUnstructuredGrid* g, bool left) {
    // the cells whose centre has x < 0.5 (left) or >= 0.5, with their own copy of the points
    auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    vtkNew<vtkDoubleArray> f;
    f->SetName("f");
    vtkDataArray* gf = g->GetPointData()->GetArray("f");
    std::vector<vtkIdType> map(g->GetNumberOfPoints(), -1);
    out->SetPoints(pts);
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
        g->GetCellPoints(c, ids);
        double cx = 0.0;
        for (vtkIdType q = 0; q < ids->GetNumberOfIds(); ++q) cx += g->GetPoint(ids->GetId(q))[0];
        cx /= ids->GetNumberOfIds();
        if ((cx < 0.5) != left) continue;
        std::vector<vtkIdType> local;
        for (vtkIdType q = 0; q < ids->GetNumberOfIds(); ++q) {
            vtkIdType& m = map[ids->GetId(q)];
            if (m < 0) {
                m = pts->InsertNextPoint(g->GetPoint(ids->GetId(q)));
                f->InsertNextValue(gf->GetComponent(ids->GetId(q), 0));
            }
            local.push_back(m);
        }
        insert(out, g->GetCellType(c), local);
    }
    out->GetPointData()->AddArray(f);
    return out;
}

TEST(VtkOracle, FileFormatsGiveTheInMemoryImage) {
    auto g = slab(Kind::Wedge, 4, 4, 2, 0.15);
    add_field(g, "f", [](double x, double y, double z) { return x + 0.5 * y - z; });
    oracle::Params p;
    p.width = 12;
    p.height = 10;
    p.dt = 0.01;
    p.field = "f";
    const oracle::Camera cam = {{1.7, -1.1, 1.9}, {0.5, 0.5, 0.25}, {0, 0, 1}, 35.0};
    const oracle::TransferFunction tf = {{{-0.5, 0, 0, 1}, {0.6, 0, 1, 0}, {1.5, 1, 0, 0}}, {{-0.5, 0.1}, {1.5, 0.9}}};
    const std::vector<float> ref = oracle::render(g, p, cam, tf);
    ASSERT_GT(*std::max_element(ref.begin(), ref.end()), 0.1f);

    const auto dir = scratch_dir();
    {
        vtkNew<vtkXMLUnstructuredGridWriter> w;
        w->SetInputData(g);
        w->SetFileName((dir / "slab.vtu").c_str());
        ASSERT_EQ(w->Write(), 1);
    }
    {
        vtkNew<vtkUnstructuredGridWriter> w;
        w->SetInputData(g);
        w->SetFileName((dir / "slab.vtk").c_str());
        w->SetFileTypeToBinary();
        ASSERT_EQ(w->Write(), 1);
    }
    for (int piece = 0; piece < 2; ++piece) {
        vtkNew<vtkXMLUnstructuredGridWriter> w;
        w->SetInputData(cells_where(g, piece == 0));
        w->SetFileName((dir / ("slab_" + std::to_string(piece) + ".vtu")).c_str());
        ASSERT_EQ(w->Write(), 1);
    }
    {
        std::ofstream pv(dir / "slab.pvtu");
        pv << "<?xml version=\"1.0\"?>\n"
              "<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n"
              "  <PUnstructuredGrid GhostLevel=\"0\">\n"
              "    <PPointData><PDataArray type=\"Float64\" Name=\"f\" NumberOfComponents=\"1\"/></PPointData>\n"
              "    <PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
              "    <Piece Source=\"slab_0.vtu\"/>\n    <Piece Source=\"slab_1.vtu\"/>\n"
              "  </PUnstructuredGrid>\n</VTKFile>\n";
        std::ofstream pvd(dir / "slab.pvd");
        pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n"
               "    <DataSet timestep=\"0\" part=\"0\" file=\"slab.pvtu\"/>\n"
               "    <DataSet timestep=\"1\" part=\"0\" file=\"missing.vtu\"/>\n  </Collection>\n</VTKFile>\n";
    }
    for (const char* name : {"slab.vtu", "slab.vtk", "slab.pvtu", "slab.pvd"}) {
        SCOPED_TRACE(name);
        const std::vector<float> img = oracle::render((dir / name).string(), p, cam, tf);
        ASSERT_EQ(img.size(), ref.size());
        double worst = 0.0;
        for (std::size_t q = 0; q < ref.size(); ++q) worst = std::max(worst, double(std::abs(img[q] - ref[q])));
        EXPECT_LT(worst, 1e-5);  // pieces: a sample on the interface may fall in either piece
    }
    std::filesystem::remove_all(dir);
}

TEST(VtkOracle, FailuresThrow) {
    oracle::Params p;
    p.field = "f";
    const oracle::Camera cam = down_at(0.5, 0.5);
    const oracle::TransferFunction tf = constant_tf(0.5, {1, 1, 1});
    EXPECT_THROW(oracle::render("/nonexistent/file.vtu", p, cam, tf), std::runtime_error);
    EXPECT_THROW(oracle::render(std::string(SHELLMARCH_SHARED_DATA) + "/mug.e", p, cam, tf), std::runtime_error);
    const auto dir = scratch_dir();
    { std::ofstream(dir / "bad.vtu") << "this is not xml"; }
    EXPECT_THROW(oracle::render((dir / "bad.vtu").string(), p, cam, tf), std::runtime_error);
    std::filesystem::remove_all(dir);
    auto g = slab(Kind::Tet, 1, 1, 1);
    add_field(g, "f", [](double, double, double) { return 1.0; });
    p.field = "no_such_field";
    EXPECT_THROW(oracle::render(g, p, cam, tf), std::runtime_error);
    p.field = "f";
    EXPECT_THROW(oracle::render(g, p, {{0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 30.0}, tf), std::runtime_error);  // up || view
}

// ---------------------------------------------------------------------------------------------
// 4. Real data.

oracle::Camera framing(const double b[6], const Vec3& towards, double fovy = 30.0) {
    const Vec3 c = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
    const double diag = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
                                  (b[5] - b[4]) * (b[5] - b[4]));
    const double n = std::sqrt(dot(towards, towards));
    oracle::Camera cam;
    for (int a = 0; a < 3; ++a) cam.eye[a] = c[a] + 2.0 * diag * towards[a] / n;
    cam.look = c;
    cam.up = {0, 0, 1};
    cam.fovy_deg = fovy;
    return cam;
}

double diagonal(const double b[6]) {
    return std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const std::string& file) {
    vtkNew<vtkXMLUnstructuredGridReader> r;
    r->SetFileName(file.c_str());
    r->Update();
    return r->GetOutput();
}

void expect_sane(const std::vector<float>& img, int min_lit) {
    int lit = 0;
    for (std::size_t q = 0; q < img.size(); q += 4) {
        for (int c = 0; c < 4; ++c) {
            ASSERT_TRUE(std::isfinite(img[q + c])) << q;
            EXPECT_GE(img[q + c], 0.0f);
            EXPECT_LE(img[q + c], 1.0f);
        }
        for (int c = 0; c < 3; ++c) EXPECT_LE(img[q + c], img[q + 3] + 1e-6f);
        if (img[q + 3] > 0.0f) ++lit;
    }
    EXPECT_GE(lit, min_lit);
}

TEST(VtkOracle, BluntfinTetSmoke) {
    const std::string file = std::string(SHELLMARCH_SHARED_DATA) + "/bluntfin_tet.vtu";
    auto g = read_vtu(file);
    ASSERT_TRUE(g);
    ASSERT_EQ(g->GetNumberOfCells(), 187395);
    double b[6];
    g->GetBounds(b);
    oracle::Params p;
    p.width = p.height = 32;
    p.dt = diagonal(b) / 500.0;
    p.field = "Density";
    const oracle::TransferFunction tf = {{{0.19, 0.1, 0.2, 1.0}, {1.0, 0.2, 0.9, 0.3}, {4.98, 1.0, 0.1, 0.0}},
                                         {{0.19, 0.0}, {1.0, 0.05}, {4.98, 0.6}}};
    const oracle::Camera cam = framing(b, {1.0, -0.8, 0.6});
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<float> img = oracle::render(file, p, cam, tf);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("bluntfin_tet.vtu 32x32 (file read included): %.3f s\n", s);
    ASSERT_EQ(img.size(), 32u * 32u * 4u);
    expect_sane(img, 100);
    double max_a = 0.0;
    for (std::size_t q = 3; q < img.size(); q += 4) max_a = std::max(max_a, double(img[q]));
    EXPECT_GT(max_a, 0.1);
    EXPECT_LT(s, 60.0);
}

TEST(VtkOracle, BluntfinHexAgreesWithTet) {
    // The same curvilinear grid as hexahedra and as tetrahedra: the images agree to the
    // interpolation difference (trilinear vs. linear), far closer than to an empty image.
    const std::string dir = std::string(SHELLMARCH_SHARED_DATA);
    auto tet = read_vtu(dir + "/bluntfin_tet.vtu");
    auto hex = read_vtu(dir + "/bluntfin_hex.vtu");
    double b[6];
    tet->GetBounds(b);
    oracle::Params p;
    p.width = p.height = 16;
    p.dt = diagonal(b) / 300.0;
    p.field = "Density";
    const oracle::TransferFunction tf = {{{0.19, 0, 0, 1}, {4.98, 1, 0, 0}}, {{0.19, 0.02}, {4.98, 0.4}}};
    const oracle::Camera cam = framing(b, {0.3, -1.0, 0.4});
    const std::vector<float> a = oracle::render(tet, p, cam, tf), c = oracle::render(hex, p, cam, tf);
    expect_sane(a, 50);
    expect_sane(c, 50);
    double diff = 0.0, mass = 0.0;
    for (std::size_t q = 3; q < a.size(); q += 4) {
        diff += std::abs(a[q] - c[q]);
        mass += a[q];
    }
    EXPECT_LT(diff, 0.05 * mass);
}

TEST(VtkOracle, FlangeFilesAgree) {
    // flange.pvd's first entry is flange_000.vtu; the partitioned .pvtu holds the same mesh in 4
    // non-convex pieces sharing interface points.
    const std::string dir = std::string(SHELLMARCH_SHARED_DATA) + "/flange";
    auto g = read_vtu(dir + "/flange_010.vtu");
    double b[6];
    g->GetBounds(b);
    oracle::Params p;
    p.width = p.height = 24;
    p.dt = diagonal(b) / 400.0;
    p.field = "T";
    const oracle::TransferFunction tf = {{{273, 0, 0, 1}, {423, 0, 1, 0}, {573, 1, 0, 0}}, {{273, 0.1}, {573, 0.8}}};
    const oracle::Camera cam = framing(b, {0.7, 0.5, 1.0});
    const std::vector<float> whole = oracle::render(g, p, cam, tf);
    expect_sane(whole, 50);
    const std::vector<float> pieces = oracle::render(dir + "/partitioned/flange_010.pvtu", p, cam, tf);
    ASSERT_EQ(pieces.size(), whole.size());
    double worst = 0.0;
    for (std::size_t q = 0; q < whole.size(); ++q) worst = std::max(worst, double(std::abs(whole[q] - pieces[q])));
    EXPECT_LT(worst, 1e-4);

    const std::vector<float> first = oracle::render(dir + "/flange.pvd", p, cam, tf);
    const std::vector<float> step0 = oracle::render(dir + "/flange_000.vtu", p, cam, tf);
    EXPECT_EQ(first, step0);
}

TEST(VtkOracle, LegacySpxSmoke) {
    const std::string file = std::string(SHELLMARCH_SHARED_DATA) + "/spx.vtk";
    oracle::Params p;
    p.width = p.height = 16;
    p.field = "scalars";
    // spx's bounds are roughly [-5, 5]^3; frame a box of that size
    const double b[6] = {-5, 5, -5, 5, -5, 5};
    p.dt = diagonal(b) / 400.0;
    const oracle::TransferFunction tf = {{{-1e9, 1, 1, 1}, {1e9, 1, 1, 1}}, {{-1e9, 0.3}, {1e9, 0.3}}};
    const std::vector<float> img = oracle::render(file, p, framing(b, {1, 0.3, 0.2}), tf);
    expect_sane(img, 20);
}

}  // namespace
