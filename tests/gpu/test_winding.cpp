// Meshes as real writers leave them (issue 8): cells wound either way render as the original
// mesh does, a march that loses its way in a broken mesh ends, and quads shared by two pieces
// split alike on both sides.
#include "tests/gpu/render_check.h"
#include "tests/unit/shell_check.h"

#include <gtest/gtest.h>

#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

using namespace render_check;
namespace fs = std::filesystem;

namespace {

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const std::string& path) {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkSmartPointer<vtkUnstructuredGrid> grid = reader->GetOutput();
    if (!grid || grid->GetNumberOfCells() == 0) throw std::runtime_error("cannot read " + path);
    return grid;
}

// The other winding of each VTK cell type, as converters write it, written independently of
// the renderer's own mirror(): each is a reflection of the reference cell, so VTK interpolates
// the field at every point exactly as before.
bool reverse_winding(int vtk_type, vtkIdType* v) {
    switch (vtk_type) {
        case VTK_TETRA: std::swap(v[0], v[1]); return true;  // two ids swapped
        case VTK_PYRAMID: std::swap(v[1], v[3]); return true;  // the base the other way round
        case VTK_WEDGE:  // base normal toward the top, as CGNS PENTA_6 and gmsh prisms via meshio
            for (int k = 0; k < 3; ++k) std::swap(v[k], v[k + 3]);
            return true;
        case VTK_HEXAHEDRON:  // mirrored: top and bottom swapped
            for (int k = 0; k < 4; ++k) std::swap(v[k], v[k + 4]);
            return true;
        default: return false;
    }
}

// The grid with the chosen cells re-wound; counts them per renderer type.
vtkSmartPointer<vtkUnstructuredGrid> rewound(vtkUnstructuredGrid* grid, const std::function<bool(vtkIdType, int)>& pick,
                                             std::array<uint64_t, SM_ELEMENT_TYPES>& count) {
    auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
    out->SetPoints(grid->GetPoints());
    out->GetPointData()->ShallowCopy(grid->GetPointData());
    out->Allocate(grid->GetNumberOfCells());
    const std::map<int, uint> types = {{VTK_TETRA, SM_TET}, {VTK_PYRAMID, SM_PYR}, {VTK_WEDGE, SM_WED}, {VTK_HEXAHEDRON, SM_HEX}};
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
        vtkIdType n;
        const vtkIdType* ids;
        grid->GetCellPoints(c, n, ids);
        std::vector<vtkIdType> v(ids, ids + n);
        int type = grid->GetCellType(c);
        // A cell that repeats an id may come out of its reflection unchanged.
        if (pick(c, type) && reverse_winding(type, v.data()) && !std::equal(v.begin(), v.end(), ids)) ++count[types.at(type)];
        out->InsertNextCell(type, n, v.data());
    }
    return out;
}

struct Mesh {
    const char* name;
    std::string path;
    const char* field;
    // Whether every cell has one right winding. motorBike holds pairs of cells on the same four
    // points, wound alike and so of opposite volume: either winding of such a pair is as right
    // as the other, and it keeps the one most of its cells came with.
    bool one_winding = true;
};

std::vector<Mesh> meshes() {
    static std::string mixed = write_mixed_mesh(temp_dir());
    return {{"bluntfin_tet", shared + "/bluntfin_tet.vtu", "Density"},
            {"bluntfin_hex", shared + "/bluntfin_hex.vtu", "Density"},
            {"flange", shared + "/flange/flange_010.vtu", "T"},
            {"motorBike", shared + "/motorBike_100.vtu", "p", false},
            {"mixed_all_types", mixed, "f"}};
}

// "tetra", "pyramid", "wedge", "hexahedron": every cell of that type; "1%", "10%", "50%": that
// share of all cells, drawn with a fixed seed.
const char* const rewindings[] = {"tetra", "pyramid", "wedge", "hexahedron", "1%", "10%", "50%"};

struct Rewinding {
    uint mesh;
    uint rewinding;
};

std::vector<Rewinding> rewinding_cases() {
    std::vector<Rewinding> cases;
    for (uint m = 0; m < meshes().size(); ++m)
        for (uint r = 0; r < std::size(rewindings); ++r) cases.push_back({m, r});
    return cases;
}

class Rewound : public testing::TestWithParam<Rewinding> {};

}  // namespace

TEST_P(Rewound, RendersAsTheOriginalAndEveryFaceStillRebuilds) {
    const Mesh mesh = meshes()[GetParam().mesh];
    const std::string how = rewindings[GetParam().rewinding];
    vtkSmartPointer<vtkUnstructuredGrid> grid = read_vtu(mesh.path);
    const std::map<std::string, int> by_type = {{"tetra", VTK_TETRA}, {"pyramid", VTK_PYRAMID}, {"wedge", VTK_WEDGE}, {"hexahedron", VTK_HEXAHEDRON}};
    std::mt19937 rng(1234 + GetParam().rewinding);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    double share = how.back() == '%' ? std::stod(how) / 100.0 : 0.0;
    std::array<uint64_t, SM_ELEMENT_TYPES> count{};
    auto pick = [&](vtkIdType, int type) { return share > 0.0 ? uniform(rng) < share : type == by_type.at(how); };
    vtkSmartPointer<vtkUnstructuredGrid> changed = rewound(grid, pick, count);
    uint64_t total = count[0] + count[1] + count[2] + count[3];
    if (total == 0) GTEST_SKIP() << mesh.name << " has no " << how << " cells";
    std::string dir = temp_dir();
    std::string path = write_vtu(changed, dir + "/rewound.vtu");

    Loaded original = load(mesh.path, mesh.field);
    Loaded l = load(path, mesh.field);
    std::array<uint64_t, SM_ELEMENT_TYPES> fixed{}, fixed_before{};
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (const ClusterTopology& topo : l.scene.topology) fixed[t] += topo.rewound[t];
        for (const ClusterTopology& topo : original.scene.topology) fixed_before[t] += topo.rewound[t];
    }
    // Exactly what this test re-wound is re-wound back.
    if (mesh.one_winding) {
        EXPECT_EQ(fixed_before, (std::array<uint64_t, SM_ELEMENT_TYPES>{})) << mesh.name << " as written";
        EXPECT_EQ(fixed, count) << mesh.name << ", " << how << ": cells re-wound per type";
    }
    for (size_t i = 0; i < l.scene.clusters.size(); ++i) {
        uint64_t failures = 0;
        for (const std::string& line : walk_all_faces(l.scene.clusters[i], l.scene.topology[i], failures))
            ADD_FAILURE() << mesh.name << ", " << how << ": " << line;
        EXPECT_EQ(failures, 0u) << mesh.name << ", " << how;
    }

    FrameSettings s = settings_for(original.scene, original.field, 48);
    FragmentLists a = gpu_lists(original.scene, s), b = gpu_lists(l.scene, s);
    std::vector<glm::vec4> before = composite(a), after = composite(b);
    Difference d = compare(before, after);
    EXPECT_GT(d.covered, 0.2) << mesh.name << ": the view misses the mesh";
    EXPECT_LE(d.max, 1.0 / 255) << mesh.name << ", " << how << " re-wound (" << total << " cells) vs the original: "
                                << describe(d, before, after, s.width);
    EXPECT_EQ(b.lost_segments, a.lost_segments) << mesh.name << ", " << how;
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Meshes, Rewound, testing::ValuesIn(rewinding_cases()), [](const testing::TestParamInfo<Rewinding>& i) {
    std::string name = std::string(meshes()[i.param.mesh].name) + "_" + rewindings[i.param.rewinding];
    if (name.back() == '%') name = name.substr(0, name.size() - 1) + "_percent";
    return name;
});

TEST(Winding, MotorBikeRendersAsBeforeAndItsFoldedCellsStayFolded) {
    // Folded cells are inverted but agree with their neighbours: re-winding them would tear the
    // mesh. Only cells cut off by non-manifold faces into components of their own may turn.
    Loaded l = load(shared + "/motorBike_100.vtu", "p");
    uint64_t inverted = 0, unorientable = 0, rewound_cells = 0;
    for (const ClusterTopology& t : l.scene.topology) {
        inverted += t.inverted_cells;
        unorientable += t.unorientable_cells;
        for (uint64_t r : t.rewound) rewound_cells += r;
    }
    EXPECT_GE(inverted, 685u) << "folded cells were re-wound";
    EXPECT_EQ(unorientable, 0u);
    EXPECT_LT(rewound_cells, 100u);
}

TEST(Winding, BrokenNeighboursEndTheirMarchesWithinThreeTimesTheCleanWork) {
    // Random ids in half the neighbour table: marches that lose their way must end, and the
    // frame must cost at most three times the element steps of the sound mesh's.
    Loaded l = load(shared + "/bluntfin_tet.vtu", "Density");
    FrameSettings s = settings_for(l.scene, l.field, 24);
    FragmentLists clean = render_cpu(l.scene, s);
    EXPECT_EQ(clean.lost_segments, 0u) << "a sound mesh loses no march";

    std::mt19937 rng(7);
    for (ClusterTopology& topo : l.scene.topology) {
        uint64_t tets = topo.tets.size();
        std::uniform_int_distribution<uint64_t> element(0, tets - 1);
        for (uint& n : topo.neighbors[SM_TET])
            if (rng() % 2) n = sm_encode_element(SM_TET, uint(element(rng)));
    }
    FragmentLists broken = render_cpu(l.scene, s);
    std::printf("element steps: clean %u, broken %u (%u segments lost)\n", clean.element_steps, broken.element_steps,
                broken.lost_segments);
    EXPECT_GT(broken.lost_segments, 0u);
    EXPECT_LE(double(broken.element_steps), 3.0 * double(clean.element_steps))
        << "element steps: broken " << broken.element_steps << ", clean " << clean.element_steps;
    EXPECT_GT(gpu_lists(l.scene, s).lost_segments, 0u) << "the GPU counts lost marches too";
}

namespace {

// Two pieces of n x n x n hexahedra each, side by side along x, their shared points jittered
// alike so that the interface quads are not planar, the second piece's points numbered in a
// random order. Writes the pieces, a .pvtu naming them, and the whole mesh as one .vtu.
std::string write_jittered_pieces(const std::string& dir, std::string& whole_path, uint& interface_quads) {
    const int n = 3;
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> jitter(-0.15, 0.15);
    auto whole = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto id = [&](int i, int j, int k) { return vtkIdType(i + (2 * n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= 2 * n; ++i) {
                bool inside = i > 0 && i < 2 * n && j > 0 && j < n && k > 0 && k < n;
                bool on_interface = i == n;
                double dx = on_interface || inside ? jitter(rng) : 0.0, dy = inside ? jitter(rng) : 0.0, dz = inside ? jitter(rng) : 0.0;
                points->InsertNextPoint(i + dx, j + dy, k + dz);
            }
    whole->SetPoints(points);
    auto field = vtkSmartPointer<vtkFloatArray>::New();
    field->SetName("f");
    for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) {
        double x[3];
        points->GetPoint(p, x);
        field->InsertNextValue(float(std::sin(x[0]) + 0.3 * x[1] * x[2]));
    }
    whole->GetPointData()->AddArray(field);
    std::vector<std::array<vtkIdType, 8>> cells[2];
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < 2 * n; ++i)
                cells[i >= n].push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
    for (const auto& side : cells)
        for (const auto& c : side) whole->InsertNextCell(VTK_HEXAHEDRON, 8, c.data());
    whole_path = write_vtu(whole, dir + "/whole.vtu");
    interface_quads = n * n;

    for (int piece = 0; piece < 2; ++piece) {
        std::vector<vtkIdType> used;
        for (const auto& c : cells[piece]) used.insert(used.end(), c.begin(), c.end());
        std::sort(used.begin(), used.end());
        used.erase(std::unique(used.begin(), used.end()), used.end());
        if (piece == 1) std::shuffle(used.begin(), used.end(), rng);
        std::map<vtkIdType, vtkIdType> local;
        auto part = vtkSmartPointer<vtkUnstructuredGrid>::New();
        auto pp = vtkSmartPointer<vtkPoints>::New();
        auto pf = vtkSmartPointer<vtkFloatArray>::New();
        pf->SetName("f");
        for (vtkIdType g : used) {
            local[g] = pp->InsertNextPoint(points->GetPoint(g));
            pf->InsertNextValue(field->GetValue(g));
        }
        part->SetPoints(pp);
        part->GetPointData()->AddArray(pf);
        for (const auto& c : cells[piece]) {
            vtkIdType v[8];
            for (int k = 0; k < 8; ++k) v[k] = local[c[k]];
            part->InsertNextCell(VTK_HEXAHEDRON, 8, v);
        }
        write_vtu(part, dir + "/piece" + std::to_string(piece) + ".vtu");
    }
    std::ofstream(dir + "/pieces.pvtu") << R"(<?xml version="1.0"?>
<VTKFile type="PUnstructuredGrid" version="0.1" byte_order="LittleEndian">
  <PUnstructuredGrid GhostLevel="0">
    <PPointData><PDataArray type="Float32" Name="f"/></PPointData>
    <PPoints><PDataArray type="Float32" NumberOfComponents="3"/></PPoints>
    <Piece Source="piece0.vtu"/>
    <Piece Source="piece1.vtu"/>
  </PUnstructuredGrid>
</VTKFile>
)";
    return dir + "/pieces.pvtu";
}

using Triangle = std::array<std::array<float, 3>, 3>;

// A cluster's shell triangles by position, each rotated to start at its smallest corner and
// listed as the neighbour across the face would list it (reversed) when `reverse` is set.
std::set<Triangle> shell_by_position(const Cluster& c, const ClusterTopology& topo, bool reverse) {
    std::set<Triangle> out;
    for (const ShellTriangle& t : topo.shell) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = c.points[t.v[reverse ? 2 - k : k]];
            tri[k] = {p.x, p.y, p.z};
        }
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        out.insert(tri);
    }
    return out;
}

}  // namespace

TEST(Winding, QuadsSharedByTwoPiecesSplitAlikeOnBothSides) {
    std::string dir = temp_dir(), whole_path;
    uint quads = 0;
    std::string pvtu = write_jittered_pieces(dir, whole_path, quads);
    Loaded parts = load(pvtu, "f");
    ASSERT_EQ(parts.scene.clusters.size(), 2u);
    std::set<Triangle> a = shell_by_position(parts.scene.clusters[0], parts.scene.topology[0], false);
    std::set<Triangle> b = shell_by_position(parts.scene.clusters[1], parts.scene.topology[1], true);
    std::vector<Triangle> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    EXPECT_EQ(common.size(), 2u * quads) << "every interface quad must give both pieces the same two triangles";

    Loaded whole = load(whole_path, "f");
    for (glm::vec3 direction : {glm::vec3(1.0f, -0.8f, 0.6f), glm::vec3(-1.0f, 0.1f, 0.2f)}) {
        FrameSettings s = settings_for(whole.scene, whole.field, 48, direction);
        s.termination = 1.0f;  // each piece's segment would stop at its own 0.99
        std::vector<glm::vec4> one = composite(gpu_lists(whole.scene, s)), two = composite(gpu_lists(parts.scene, s));
        Difference d = compare(one, two);
        EXPECT_GT(d.covered, 0.2);
        EXPECT_LE(d.max, 1.0 / 255) << "two pieces vs one: " << describe(d, one, two, s.width);
    }
    fs::remove_all(dir);
}
