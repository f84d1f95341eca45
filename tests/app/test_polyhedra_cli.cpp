// Polyhedra and serendipity cells (issue 37), through `shellmarch render` and `info` as a user
// runs them: polyhedra cut around their centres render as the cells they are made of, shared
// polygons make no crack, OpenFOAM's polyhedral flange renders as the VTK oracle sees VTK's own
// decomposition of it, and hex20, wedge15 and pyramid13 cells render as the linear cells their
// nodes describe, within a stated bound of VTK's quadratic interpolation.

#include "tests/app/run_binary.h"
#include "tests/app/render_images.h"
#include "tests/gpu/render_check.h"
#include "tests/oracle/vtk_oracle.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkLogger.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkPointData.h>
#include <vtkQuadraticHexahedron.h>
#include <vtkQuadraticPyramid.h>
#include <vtkQuadraticWedge.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

using json = nlohmann::json;

namespace {

using namespace app_test;

const bool quiet_vtk = [] {
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_ERROR);
    return true;
}();

json info_json(const std::string& file, const std::vector<std::string>& more = {}) {
    std::vector<std::string> args{"info", file, "--json", "-q"};
    args.insert(args.end(), more.begin(), more.end());
    RunResult r = run(args);
    EXPECT_TRUE(exits_with(r, 0));
    return r.exited && r.code == 0 ? json::parse(r.out) : json::object();
}

// ---------------------------------------------------------------------------------------------
// Polyhedra written here

using Face = std::vector<vtkIdType>;

// Points and polyhedra, each its faces with their normals out, written as a .vtu of
// VTK_POLYHEDRON cells with the point field f; `inward` writes every face the other way round,
// `parts` adds the cell array "part" (each cell's index mod 2).
struct PolyMesh {
    std::vector<glm::dvec3> points;
    std::vector<std::vector<Face>> cells;

    std::string write(const TempDir& dir, const std::string& name, double (*f)(glm::dvec3), bool inward = false, bool parts = false) const {
        auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
        auto p = vtkSmartPointer<vtkPoints>::New();
        p->SetDataTypeToDouble();
        auto values = vtkSmartPointer<vtkDoubleArray>::New();
        values->SetName("f");
        for (const glm::dvec3& x : points) {
            p->InsertNextPoint(x.x, x.y, x.z);
            values->InsertNextValue(f(x));
        }
        grid->SetPoints(p);
        grid->GetPointData()->AddArray(values);
        auto part = vtkSmartPointer<vtkDoubleArray>::New();
        part->SetName("part");
        for (const auto& faces : cells) {
            std::vector<vtkIdType> stream;
            std::set<vtkIdType> ids;
            for (Face face : faces) {
                if (inward) std::reverse(face.begin(), face.end());
                stream.push_back(vtkIdType(face.size()));
                stream.insert(stream.end(), face.begin(), face.end());
                ids.insert(face.begin(), face.end());
            }
            std::vector<vtkIdType> list(ids.begin(), ids.end());
            grid->InsertNextCell(VTK_POLYHEDRON, vtkIdType(list.size()), list.data(), vtkIdType(faces.size()), stream.data());
            part->InsertNextValue(double(part->GetNumberOfTuples() % 2));
        }
        if (parts) grid->GetCellData()->AddArray(part);
        return write_vtu(grid, dir / name);
    }

    // The triangles of the faces that only one cell has, as the renderer's shell has them: a
    // triangle as itself, a quad as two, a polygon of n vertices as n around its centre.
    uint64_t outer_triangles() const {
        std::map<std::vector<vtkIdType>, int> seen;
        for (const auto& faces : cells)
            for (Face f : faces) {
                std::sort(f.begin(), f.end());
                ++seen[f];
            }
        uint64_t n = 0;
        for (const auto& [f, count] : seen)
            if (count == 1) n += f.size() == 3 ? 1 : f.size() == 4 ? 2 : f.size();
        return n;
    }
};

// The cubes of a GridMesh as polyhedra, each with VTK's hexahedron faces.
PolyMesh cubes_as_polyhedra(const GridMesh& m, const GridMesh::Cells& hexes) {
    PolyMesh p;
    for (int k = 0; k <= 2 * m.n; ++k)
        for (int j = 0; j <= 2 * m.n; ++j)
            for (int i = 0; i <= 2 * m.n; ++i) p.points.push_back(m.at(i, j, k));
    const int faces[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
    for (const auto& h : hexes) {
        std::vector<Face> cell;
        for (const auto& f : faces) cell.push_back({h[size_t(f[0])], h[size_t(f[1])], h[size_t(f[2])], h[size_t(f[3])]});
        p.cells.push_back(cell);
    }
    return p;
}

// A 3 x 3 patch of hexagonal prisms in three layers, about the unit cube: neighbours share
// quads, the layers share hexagons. Also the same prisms as wedges, six about each prism's axis,
// over the same points and the hexagons' centres after them.
struct Honeycomb {
    PolyMesh prisms;
    std::vector<glm::dvec3> wedge_points;
    std::vector<std::vector<vtkIdType>> wedges;
};

Honeycomb honeycomb() {
    const double r = 0.16, s3 = std::sqrt(3.0);
    const int layers = 3;
    Honeycomb h;
    std::map<std::array<long, 3>, vtkIdType> ids;
    auto id = [&](glm::dvec3 p) {
        std::array<long, 3> key = {std::lround(p.x * 1e6), std::lround(p.y * 1e6), std::lround(p.z * 1e6)};
        auto [it, made] = ids.try_emplace(key, vtkIdType(h.prisms.points.size()));
        if (made) h.prisms.points.push_back(p);
        return it->second;
    };
    std::vector<glm::dvec3> centres;
    std::vector<std::array<vtkIdType, 12>> rings;  // per prism: its bottom ring, then its top ring
    for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j) {
            glm::dvec3 c(0.5 + 1.5 * r * i, 0.5 + s3 * r * (j + 0.5 * i), 0.0);
            for (int layer = 0; layer < layers; ++layer) {
                std::array<vtkIdType, 12> ring;
                for (int level = 0; level < 2; ++level)
                    for (int v = 0; v < 6; ++v)
                        ring[size_t(6 * level + v)] =
                            id(c + glm::dvec3(r * std::cos(v * M_PI / 3), r * std::sin(v * M_PI / 3), double(layer + level) / layers));
                rings.push_back(ring);
                centres.push_back(c + glm::dvec3(0, 0, double(layer) / layers));
            }
        }
    h.wedge_points = h.prisms.points;
    std::map<std::array<long, 3>, vtkIdType> centre_ids;
    auto centre = [&](glm::dvec3 p) {
        std::array<long, 3> key = {std::lround(p.x * 1e6), std::lround(p.y * 1e6), std::lround(p.z * 1e6)};
        auto [it, made] = centre_ids.try_emplace(key, vtkIdType(h.wedge_points.size()));
        if (made) h.wedge_points.push_back(p);
        return it->second;
    };
    for (size_t c = 0; c < rings.size(); ++c) {
        const auto& b = rings[c];
        std::vector<Face> faces = {{b[0], b[5], b[4], b[3], b[2], b[1]}, {b[6], b[7], b[8], b[9], b[10], b[11]}};
        vtkIdType cb = centre(centres[c]), ct = centre(centres[c] + glm::dvec3(0, 0, 1.0 / layers));
        for (int v = 0; v < 6; ++v) {
            int n = (v + 1) % 6;
            faces.push_back({b[size_t(v)], b[size_t(n)], b[size_t(6 + n)], b[size_t(6 + v)]});
            h.wedges.push_back({cb, b[size_t(n)], b[size_t(v)], ct, b[size_t(6 + n)], b[size_t(6 + v)]});
        }
        h.prisms.cells.push_back(faces);
    }
    return h;
}

std::string write_wedges(const TempDir& dir, const std::string& name, const Honeycomb& h, double (*f)(glm::dvec3)) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto p = vtkSmartPointer<vtkPoints>::New();
    p->SetDataTypeToDouble();
    auto values = vtkSmartPointer<vtkDoubleArray>::New();
    values->SetName("f");
    for (const glm::dvec3& x : h.wedge_points) {
        p->InsertNextPoint(x.x, x.y, x.z);
        values->InsertNextValue(f(x));
    }
    grid->SetPoints(p);
    grid->GetPointData()->AddArray(values);
    for (const auto& w : h.wedges) grid->InsertNextCell(VTK_WEDGE, 6, w.data());
    return write_vtu(grid, dir / name);
}

double other_linear_field(glm::dvec3 p) { return 3.0 - 2.0 * p.x + p.y - 0.5 * p.z; }

TEST(polyhedra_cli_Polyhedra, CubesWrittenAsPolyhedraRenderAsHexahedraWhicheverWayTheirFacesTurn) {
    TempDir dir;
    GridMesh m;
    const GridMesh::Cells hexes = m.hexes(nullptr).first;
    const PolyMesh poly = cubes_as_polyhedra(m, hexes);
    const std::string hex_file = m.write(dir, "hexes.vtu", VTK_HEXAHEDRON, hexes, linear_field);
    const std::string out_file = poly.write(dir, "outward.vtu", linear_field, false, true);
    const std::string in_file = poly.write(dir, "inward.vtu", linear_field, true);
    Image a, b;
    ASSERT_TRUE(render_both(hex_file, out_file, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "cubes as polyhedra, faces out, a linear field: as the hexahedra";
    ASSERT_TRUE(render_both(hex_file, in_file, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "cubes as polyhedra, faces in: as the hexahedra";
    for (const std::string& file : {out_file, in_file}) {
        SCOPED_TRACE(file);
        json j = info_json(file);
        EXPECT_EQ(j["polyhedra"], hexes.size());
        EXPECT_EQ(j["polyhedron_cells"]["pyramid"], 6 * hexes.size());
        EXPECT_EQ(j["derived_points"], hexes.size()) << "one centre each";
        EXPECT_EQ(j["shell_triangles"], poly.outer_triangles());
        EXPECT_EQ(j["shell_triangles"], info_number(hex_file, "shell_triangles"));
        EXPECT_EQ(j["inverted_cells"], 0u);
        EXPECT_EQ(j["rewound_cells"]["pyramid"], 0u) << "every pyramid written with its faces out";
    }
    // A cluster array labels every pyramid a polyhedron is cut into.
    json parts = info_json(out_file, {"--cluster-array", "part"});
    ASSERT_EQ(parts["clusters"].size(), 2u) << parts.dump(1);
    for (const json& c : parts["clusters"]) EXPECT_EQ(c["cells"]["pyramid"], 3 * hexes.size()) << parts.dump(1);
}

TEST(polyhedra_cli_Polyhedra, HexagonalPrismsRenderAsTheirWedgesAndTheirSharedHexagonsMakeNoCrack) {
    TempDir dir;
    const Honeycomb h = honeycomb();
    const std::string prisms = h.prisms.write(dir, "prisms.vtu", linear_field);
    const std::string wedges = write_wedges(dir, "wedges.vtu", h, linear_field);
    Image a, b;
    ASSERT_TRUE(render_both(wedges, prisms, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "hexagonal prisms, a linear field: as the same prisms cut into wedges";
    json j = info_json(prisms);
    const uint64_t cells = h.prisms.cells.size();
    EXPECT_EQ(j["polyhedra"], cells);
    EXPECT_EQ(j["polyhedron_cells"]["tetra"], 12 * cells) << "two hexagons of six triangles each";
    EXPECT_EQ(j["polyhedron_cells"]["pyramid"], 6 * cells);
    EXPECT_EQ(j["derived_points"], cells + 9 * 4) << "a centre for each prism and for each hexagon, 4 levels of 9";
    // A hexagon between two layers cut otherwise on its two sides would leave its triangles on
    // the shell: the shell is the outer faces alone.
    EXPECT_EQ(j["shell_triangles"], h.prisms.outer_triangles());
    EXPECT_EQ(j["shell_triangles"], info_number(wedges, "shell_triangles"));
    EXPECT_EQ(j["nonmanifold_faces"], 0u);
    EXPECT_EQ(j["inverted_cells"], 0u);
    EXPECT_EQ(j["degenerate_cells"], 0u);
}

// The derived points' values at every timestep, and in the clusters rank 0 ships to the others.
TEST(polyhedra_cli_Polyhedra, TimestepsAndRanksTakeTheDerivedPointsValues) {
    TempDir dir;
    const Honeycomb h = honeycomb();
    const std::string first = h.prisms.write(dir, "s_0.vtu", linear_field);
    h.prisms.write(dir, "s_1.vtu", other_linear_field);
    write_text(dir / "s.pvd", R"(<VTKFile type="Collection" version="0.1"><Collection>
<DataSet timestep="0" file="s_0.vtu"/><DataSet timestep="1" file="s_1.vtu"/></Collection></VTKFile>
)");
    std::vector<std::string> movie{"render", dir / "s.pvd", "--size", "48x40", "--timesteps", "0:1", "--out", dir / "m_%d.png", "-q"},
        one{"render", dir / "s.pvd", "--size", "48x40", "--timestep", "1", "--out", dir / "one.png", "-q"};
    movie.insert(movie.end(), unit_cube_view.begin(), unit_cube_view.end());
    one.insert(one.end(), unit_cube_view.begin(), unit_cube_view.end());
    ASSERT_TRUE(exits_with(run(movie), 0));
    ASSERT_TRUE(exits_with(run(one), 0));
    EXPECT_NE(slurp(dir / "m_0.png"), slurp(dir / "m_1.png")) << "the two steps' fields differ";
    EXPECT_EQ(slurp(dir / "m_1.png"), slurp(dir / "one.png")) << "timestep 1 read for the movie, as loaded for one frame";
    EXPECT_TRUE(three_ranks_equal_one(first, dir));
}

// ---------------------------------------------------------------------------------------------
// OpenFOAM's polyhedral flange (data/openfoam/flange_poly: polyDualMesh's 2,605 polyhedra among
// 16,785 cells), read here with VTK's own reader.

const std::string flange_poly = std::string(SHELLMARCH_DATA) + "/openfoam/flange_poly/flange_poly.foam";

// The case's internal mesh at its last time, T as point data; polyhedra as VTK_POLYHEDRON, or
// decomposed by the reader into tetrahedra and pyramids about each one's centre.
vtkSmartPointer<vtkUnstructuredGrid> read_flange_poly(bool decompose) {
    vtkNew<vtkOpenFOAMReader> reader;
    reader->SetFileName(flange_poly.c_str());
    reader->SetDecomposePolyhedra(decompose);
    reader->CreateCellToPointOn();
    reader->UpdateInformation();
    vtkDoubleArray* times = reader->GetTimeValues();
    if (!times || times->GetNumberOfTuples() == 0) throw std::runtime_error(flange_poly + ": no times");
    reader->UpdateTimeStep(times->GetValue(times->GetNumberOfTuples() - 1));
    reader->Update();
    auto* mesh = vtkUnstructuredGrid::SafeDownCast(reader->GetOutput()->GetBlock(0));
    if (!mesh) throw std::runtime_error(flange_poly + ": no internal mesh");
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->DeepCopy(mesh);
    return grid;
}

// VTK's reader gives the centre it adds to each polyhedron the cell's own value; shellmarch's
// centre (the mean of the polyhedron's points, as VTK's is) takes the mean of their values, since
// a point field is all it has. The decomposition with its centres given that mean: point
// `points + k` is the centre of the k-th polyhedron of `poly`.
void centres_take_the_mean(vtkUnstructuredGrid* poly, vtkUnstructuredGrid* decomposed) {
    vtkDataArray* t = poly->GetPointData()->GetArray("T");
    vtkDataArray* td = decomposed->GetPointData()->GetArray("T");
    vtkIdType next = poly->GetNumberOfPoints();
    for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
        if (poly->GetCellType(c) != VTK_POLYHEDRON) continue;
        vtkIdType n;
        const vtkIdType* ids;
        poly->GetCellPoints(c, n, ids);
        std::set<vtkIdType> distinct(ids, ids + n);
        double sum = 0.0;
        glm::dvec3 mean(0.0);
        for (vtkIdType id : distinct) {
            sum += t->GetComponent(id, 0);
            double p[3];
            poly->GetPoint(id, p);
            mean += glm::dvec3(p[0], p[1], p[2]) / double(distinct.size());
        }
        double q[3];
        decomposed->GetPoint(next, q);
        ASSERT_LT(glm::length(mean - glm::dvec3(q[0], q[1], q[2])), 1e-8) << "VTK's centre of polyhedron " << c;
        td->SetComponent(next++, 0, sum / double(distinct.size()));
    }
    ASSERT_EQ(next, decomposed->GetNumberOfPoints());
}

// A view of the grid's bounds as render_check's settings_for takes it, and a transfer function
// over [lo, hi]: blue to red, opacity 0 to top.
struct View {
    oracle::Params params;
    oracle::Camera camera;
    oracle::TransferFunction tf;
    std::vector<std::string> args(const std::string& tf_file) const {
        char camera_text[512], dt[32], unit[32];
        std::snprintf(camera_text, sizeof camera_text, "%.17g,%.17g,%.17g:%.17g,%.17g,%.17g:%.17g,%.17g,%.17g:%.17g", camera.eye[0],
                      camera.eye[1], camera.eye[2], camera.look[0], camera.look[1], camera.look[2], camera.up[0], camera.up[1],
                      camera.up[2], camera.fovy_deg);
        std::snprintf(dt, sizeof dt, "%.17g", params.dt);
        std::snprintf(unit, sizeof unit, "%.17g", params.unit_distance);
        return {"--field", params.field, "--camera", camera_text, "--dt", dt, "--unit-distance", unit, "--tf", tf_file,
                "--fragments", "two-pass"};
    }
    std::string tf_json() const {
        char s[512];
        std::snprintf(s, sizeof s,
                      R"([{"Name":"test","ColorSpace":"RGB","RGBPoints":[%.17g,0,0,1, %.17g,1,0,0],"Points":[%.17g,0,0.5,0, %.17g,%.17g,0.5,0]}])",
                      tf.rgb[0][0], tf.rgb[1][0], tf.opacity[0][0], tf.opacity[1][0], tf.opacity[1][1]);
        return s;
    }
};

View view_of(const double bounds[6], int width, int height, const std::string& field, double lo, double hi, double top_opacity) {
    View v;
    glm::dvec3 a(bounds[0], bounds[2], bounds[4]), b(bounds[1], bounds[3], bounds[5]), centre = 0.5 * (a + b);
    double diagonal = glm::length(b - a);
    glm::dvec3 eye = centre + 1.6 * diagonal * glm::normalize(glm::dvec3(1.0, -0.8, 0.6));
    v.camera = {{eye.x, eye.y, eye.z}, {centre.x, centre.y, centre.z}, {0, 0, 1}, 30.0};
    v.params.width = width;
    v.params.height = height;
    v.params.dt = diagonal / 400.0;
    v.params.unit_distance = diagonal / 40.0;
    v.params.field = field;
    v.tf.rgb = {{lo, 0, 0, 1}, {hi, 1, 0, 0}};
    v.tf.opacity = {{lo, 0}, {hi, top_opacity}};
    return v;
}

std::vector<glm::vec4> as_pixels(const std::vector<float>& raw) {
    std::vector<glm::vec4> p(raw.size() / 4);
    for (size_t i = 0; i < p.size(); ++i) p[i] = {raw[4 * i], raw[4 * i + 1], raw[4 * i + 2], raw[4 * i + 3]};
    return p;
}

// shellmarch's image of file under view v, as pixels.
::testing::AssertionResult render_view(const std::string& file, const View& v, const TempDir& dir, const std::string& name,
                                       std::vector<glm::vec4>& pixels) {
    write_text(dir / (name + ".json"), v.tf_json());
    Image img;
    ::testing::AssertionResult ok = render_raw(file, v.params.width, v.params.height, v.args(dir / (name + ".json")), dir, name, img);
    if (ok) pixels = as_pixels(img.rgba);
    return ok;
}

TEST(polyhedra_cli_OpenFOAM, FlangePolyRendersAsTheOracleSeesVtksOwnDecomposition) {
    TempDir dir;
    auto poly = read_flange_poly(false), decomposed = read_flange_poly(true);
    std::map<int, vtkIdType> types;
    for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) ++types[poly->GetCellType(c)];
    ASSERT_EQ(poly->GetNumberOfCells(), 16785);
    ASSERT_EQ(types[VTK_POLYHEDRON], 2605) << "DecomposePolyhedra off gives the polyhedra as VTK_POLYHEDRON";
    const std::string file = write_vtu(poly, dir / "flange_poly.vtu");

    json j = info_json(file);
    EXPECT_EQ(j["polyhedra"], 2605u);
    EXPECT_EQ(j["cell_count"], 16785u - 2605u + j["polyhedron_cells"]["tetra"].get<uint64_t>() +
                                   j["polyhedron_cells"]["pyramid"].get<uint64_t>());
    EXPECT_EQ(j["nonmanifold_faces"], 0u);
    EXPECT_EQ(j["inverted_cells"], 0u);
    // VTK's decomposition fans each polygon from one of its vertices, ours from its centre: the
    // outer faces make the same number of triangles either way, and a crack between two
    // polyhedra would add some.
    const std::string vtk_file = write_vtu(decomposed, dir / "flange_vtk.vtu");
    EXPECT_EQ(j["shell_triangles"], info_number(vtk_file, "shell_triangles"));

    double bounds[6], range[2];
    poly->GetBounds(bounds);
    poly->GetPointData()->GetArray("T")->GetRange(range);
    const View v = view_of(bounds, 64, 64, "T", range[0], range[1], 0.8);
    std::vector<glm::vec4> ours;
    ASSERT_TRUE(render_view(file, v, dir, "ours", ours));
    // The case itself, read by shellmarch's OpenFOAM reader at its last time, is the same mesh.
    write_text(dir / "case.json", v.tf_json());
    std::vector<std::string> args = v.args(dir / "case.json");
    args.insert(args.end(), {"--timestep", "1"});
    Image from_case;
    ASSERT_TRUE(render_raw(flange_poly, v.params.width, v.params.height, args, dir, "case", from_case));
    const std::vector<glm::vec4> case_pixels = as_pixels(from_case.rgba);
    EXPECT_LE(render_check::compare(ours, case_pixels).max, 1.0 / 255) << "the .foam against its .vtu";
    std::vector<glm::vec4> vtk_values = as_pixels(oracle::render(decomposed, v.params, v.camera, v.tf));
    centres_take_the_mean(poly, decomposed);
    std::vector<glm::vec4> truth = as_pixels(oracle::render(decomposed, v.params, v.camera, v.tf));
    render_check::Difference d = render_check::compare(truth, ours), cell_values = render_check::compare(vtk_values, ours);
    std::printf("flange_poly against the oracle on VTK's decomposition: %s\n  with VTK's cell values at the centres: %s\n",
                render_check::describe(d, truth, ours, 64).c_str(), render_check::describe(cell_values, vtk_values, ours, 64).c_str());
    EXPECT_GT(d.covered, 0.2);
    EXPECT_LE(d.mean, 1.0 / 255) << render_check::describe(d, truth, ours, 64);
    EXPECT_LE(d.p99, 4.0 / 255) << render_check::describe(d, truth, ours, 64);
}

// ---------------------------------------------------------------------------------------------
// Serendipity cells: hex20, wedge15 and pyramid13 completed with nodes where their shape
// functions put them, then cut as hex27, wedge18 and a pyramid with its base centre.

// A quadratic field: serendipity cells interpolate it exactly, so their made nodes carry its
// values, and on the unbent grid sit on its points.
double quadratic_field(glm::dvec3 p) { return p.x * p.x - 1.5 * p.y * p.z + 0.5 * p.z * p.z + p.y; }

// The cube over the whole grid (corners at 0 and 2n) as six pyramids about its centre, each its
// base (seen from the apex) and the apex: as 13-node pyramids when quadratic, their mid-edge
// nodes on the grid where VTK's edges put them.
GridMesh::Cells pyramids(const GridMesh& m, bool quadratic) {
    const int s = 2 * m.n;
    const glm::ivec3 corner[8] = {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}, {0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}};
    const int faces[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
    GridMesh::Cells cells;
    for (const auto& f : faces) {
        std::vector<glm::ivec3> nodes = {corner[f[0]], corner[f[3]], corner[f[2]], corner[f[1]], glm::ivec3(m.n)};
        if (quadratic) {
            nodes.resize(13);
            for (int e = 0; e < 8; ++e) {
                const vtkIdType* edge = vtkQuadraticPyramid::GetEdgeArray(e);
                nodes[size_t(edge[2])] = (nodes[size_t(edge[0])] + nodes[size_t(edge[1])]) / 2;
            }
        }
        std::vector<int> ids;
        for (glm::ivec3 g : nodes) ids.push_back(m.id(g));
        cells.push_back(ids);
    }
    return cells;
}

// The unit cube's grid cells as hexahedra and wedges, and as hex20 and wedge15 over 2x2x2 of them.
struct SerendipityGrid {
    GridMesh m;
    vtkNew<vtkQuadraticHexahedron> hex20;
    vtkNew<vtkQuadraticWedge> wedge15;
    std::pair<GridMesh::Cells, GridMesh::Cells> hexes = m.hexes(hex20), wedges = m.wedges(wedge15);
};

TEST(polyhedra_cli_Serendipity, MidEdgeNodesOnALinearFieldRenderAsTheLinearMesh) {
    TempDir dir;
    const SerendipityGrid g;
    const GridMesh& m = g.m;
    struct Case {
        std::string name;
        int linear_type, quadratic_type;
        GridMesh::Cells linear, quadratic;
        uint64_t made;      // derived points
        uint64_t children;  // per quadratic cell
        uint64_t shell;     // the quadratic mesh's shell triangles per one of the linear mesh's
    };
    // hex20: a body centre each and the faces of 2x2x2 cubes (3 directions, 3 planes, 4 each);
    // wedge15: the quads over the 16 edges of each layer's triangles, 2 layers; pyramid13: their
    // bases' centres, each base cut into four quads.
    const std::vector<Case> cases = {{"hex20", VTK_HEXAHEDRON, VTK_QUADRATIC_HEXAHEDRON, g.hexes.first, g.hexes.second, 8 + 36, 8, 1},
                                     {"wedge15", VTK_WEDGE, VTK_QUADRATIC_WEDGE, g.wedges.first, g.wedges.second, 16 * 2, 8, 1},
                                     {"pyramid13", VTK_PYRAMID, VTK_QUADRATIC_PYRAMID, pyramids(m, false), pyramids(m, true), 6, 10, 4}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string l = m.write(dir, c.name + "_linear.vtu", c.linear_type, c.linear, linear_field);
        const std::string q = m.write(dir, c.name + ".vtu", c.quadratic_type, c.quadratic, linear_field, true);
        Image a, b;
        ASSERT_TRUE(render_both(l, q, dir, a, b));
        EXPECT_TRUE(same_image(a, b)) << c.name << " whose mid-edge nodes carry the linear field";
        json j = info_json(q);
        EXPECT_EQ(j["quadratic_cells"], c.quadratic.size());
        EXPECT_EQ(j["cell_count"], c.children * c.quadratic.size());
        EXPECT_EQ(j["derived_points"], c.made);
        EXPECT_EQ(j["shell_triangles"], c.shell * info_number(l, "shell_triangles")) << "no crack between the cells";
        EXPECT_EQ(j["inverted_cells"], 0u);
        // A cluster array (every other cell) labels every cell a quadratic cell is cut into.
        json parts = info_json(q, {"--cluster-array", "part"});
        ASSERT_EQ(parts["clusters"].size(), 2u) << parts.dump(1);
        for (const json& cl : parts["clusters"]) {
            uint64_t cells = 0;
            for (const auto& [type, count] : cl["cells"].items()) cells += count.get<uint64_t>();
            EXPECT_EQ(cells, c.children * c.quadratic.size() / 2) << parts.dump(1);
        }
    }
}

TEST(polyhedra_cli_Serendipity, AQuadraticFieldRendersAsTheFineMeshOfItsValues) {
    // The completed hex20 and wedge15 are the grid's cells with the field's own values at every
    // node, made ones included: a wrong weight (the mean of a face's corners, say, which a linear
    // field cannot tell from the shape functions) shows here.
    TempDir dir;
    const SerendipityGrid g;
    Image a, b;
    ASSERT_TRUE(render_both(g.m.write(dir, "hexes.vtu", VTK_HEXAHEDRON, g.hexes.first, quadratic_field),
                            g.m.write(dir, "hex20.vtu", VTK_QUADRATIC_HEXAHEDRON, g.hexes.second, quadratic_field), dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "hex20 with a quadratic field";
    ASSERT_TRUE(render_both(g.m.write(dir, "wedges.vtu", VTK_WEDGE, g.wedges.first, quadratic_field),
                            g.m.write(dir, "wedge15.vtu", VTK_QUADRATIC_WEDGE, g.wedges.second, quadratic_field), dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "wedge15 with a quadratic field";
    EXPECT_TRUE(three_ranks_equal_one(dir / "hex20.vtu", dir));
}

// What cutting a quadratic cell into linear ones costs, bounded. On the unit cube, hex20 cells
// of side 2h (here 4 x 4 x 4 of them, h = 1/8) carry f = x^2 + y^2 + z^2, which they interpolate
// exactly; shellmarch interpolates trilinearly on the 8 cells of side h each is cut into, which is
// wrong by x(h - x) for each squared coordinate: by at most e = 3 h^2 / 4 in value. A pixel is
// C = alpha_0 c_0 + (1 - alpha_0) C_1 (C_1 the samples behind the first), so
// C' - C = (alpha'_0 - alpha_0)(c'_0 - C'_1) + alpha_0 (c'_0 - c_0) + (1 - alpha_0)(C'_1 - C_1) and,
// sample after sample, |dC| <= sum_k (|d alpha_k| + alpha_k |d c_k|) (the same for the opacity
// channel). With alpha = 1 - (1 - a)^s (s = dt / unit distance), |d alpha| <= s (1 - a_max)^(s - 1)
// |d a|; for the transfer function below (blue to red, opacity 0 to a_max over the range),
// |d a| <= (a_max / range) e and |d c| <= e / range; and a ray takes at most N = sqrt(3) / dt + 1
// samples in the cube. The truth is the oracle on hexahedra of side 1/32, itself wrong by up to
// 3 / (4 * 32^2), which e takes in; and a sample on the cube's surface that one mesh takes and
// the other misses (the oracle's inside test is relative to the cell's size) may add alpha(a_max)
// at each end of a ray. The bound holds for every pixel, and is loose: the errors of neighbouring
// samples partly cancel in the blend (the note of 2026-12-22 has the figures).
TEST(polyhedra_cli_Serendipity, PiecewiseLinearStaysWithinItsBoundOfTheQuadraticField) {
    TempDir dir;
    GridMesh coarse, sub, fine;
    coarse.n = sub.n = 4;  // hex20 over 2x2x2 grid cells of side 1/8; sub: those grid cells
    fine.n = 16;           // hexahedra of side 1/32
    auto squares = [](glm::dvec3 p) { return glm::dot(p, p); };
    vtkNew<vtkQuadraticHexahedron> hex20;
    const std::string quadratic = coarse.write(dir, "hex20.vtu", VTK_QUADRATIC_HEXAHEDRON, coarse.hexes(hex20).second, squares);
    const std::string cut = sub.write(dir, "cut.vtu", VTK_HEXAHEDRON, sub.hexes(hex20).first, squares);
    const std::string truth_file = fine.write(dir, "fine.vtu", VTK_HEXAHEDRON, fine.hexes(nullptr).first, squares);

    const double a_max = 0.25, range = 3.0, bounds[6] = {0, 1, 0, 1, 0, 1};
    View v = view_of(bounds, 48, 40, "f", 0.0, range, a_max);
    v.params.dt = 0.004;  // as unit_cube_view: 11.5 unit distances across the cube
    v.params.unit_distance = 0.15;
    std::vector<glm::vec4> ours;
    ASSERT_TRUE(render_view(quadratic, v, dir, "ours", ours));
    std::vector<glm::vec4> linear = as_pixels(oracle::render(cut, v.params, v.camera, v.tf));
    std::vector<glm::vec4> truth = as_pixels(oracle::render(truth_file, v.params, v.camera, v.tf));

    const double h = 1.0 / 8.0, h_fine = 1.0 / 32.0, s = v.params.dt / v.params.unit_distance;
    const double value_error = 3.0 * h * h / 4.0 + 3.0 * h_fine * h_fine / 4.0;
    const double samples = std::floor(std::sqrt(3.0) / v.params.dt) + 1.0;
    const double per_sample = s * std::pow(1.0 - a_max, s - 1.0) * a_max / range + (1.0 - std::pow(1.0 - a_max, s)) / range;
    // And a sample on the cube's surface that one mesh takes and the other misses, at each end.
    const double bound = samples * per_sample * value_error + 2.0 * (1.0 - std::pow(1.0 - a_max, s));
    ASSERT_LT(1.0 - std::pow(1.0 - a_max, samples * s), 0.99) << "no ray reaches the termination opacity, which the bound ignores";

    // shellmarch renders the cut: the oracle on the cut's own cells, within the contract.
    render_check::Difference as_cut = render_check::compare(linear, ours);
    EXPECT_GT(as_cut.covered, 0.3);
    EXPECT_LE(as_cut.mean, 1.0 / 255) << render_check::describe(as_cut, linear, ours, 48);
    EXPECT_LE(as_cut.p99, 4.0 / 255) << render_check::describe(as_cut, linear, ours, 48);
    // The cut is within the bound of the quadratic field at every pixel, and so shellmarch within
    // the bound and the contract.
    render_check::Difference cost = render_check::compare(truth, linear), against_truth = render_check::compare(truth, ours);
    std::printf("piecewise trilinear against the quadratic field: bound %.2f/255; the cut (oracle) max %.2f/255, mean %.2f/255; "
                "shellmarch max %.2f/255, p99 %.2f/255, mean %.2f/255\n",
                bound * 255, cost.max * 255, cost.mean * 255, against_truth.max * 255, against_truth.p99 * 255, against_truth.mean * 255);
    EXPECT_LE(cost.max, bound) << render_check::describe(cost, truth, linear, 48);
    EXPECT_GT(cost.max, 0.25 / 255) << "the cut should cost something visible: is the truth the quadratic field?";
    EXPECT_LE(against_truth.p99, bound + 4.0 / 255) << render_check::describe(against_truth, truth, ours, 48);
}

}  // namespace
