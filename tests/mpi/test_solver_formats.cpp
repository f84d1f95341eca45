// Solvers' own formats as `shellmarch render` and `info` read them (issue 37). CGNS: files written
// at test time by make_cgns with the CGNS library itself (tests/cgns/make_cgns.cpp), read by
// shellmarch through VTK's vtkCGNSReader after its own walk of the file (cgns_checks.cpp). Each
// image matches the VTK oracle on VTK's own read of the same file; 3 ranks equal 1; each zone is a
// cluster, each solution a timestep; and broken files are named, never a crash. Fluent: the
// flange as OpenFOAM's foamMeshToFluent and foamDataToFluent write it (data/fluent/make_cases.sh),
// read by VTK's vtkFLUENTReader: against the oracle likewise, each cell zone a cluster.
#include "tests/mpi/reader_checks.h"

#include <nlohmann/json.hpp>

#include <vtkCGNSReader.h>
#include <vtkFLUENTReader.h>
#include <vtkCellDataToPointData.h>

#include <filesystem>
#include <fstream>

using namespace reader_checks;
namespace fs = std::filesystem;

namespace {

// The files make_cgns writes, once per test process.
const std::string& cgns_dir() {
    static TempDir dir;
    static const std::string path = [] {
        RunResult r = run_argv({SHELLMARCH_MAKE_CGNS, dir.path.string()}, 60);
        if (!(r.exited && r.code == 0)) throw std::runtime_error("make_cgns failed:" + r.describe());
        return dir.path.string();
    }();
    return path;
}

std::string cgns(const std::string& name) { return cgns_dir() + "/" + name; }

// Each block's cell arrays averaged to its points, as ParaView's Cell Data to Point Data does.
vtkSmartPointer<vtkDataSet> cell_data_to_points(vtkUnstructuredGrid* block) {
    auto average = vtkSmartPointer<vtkCellDataToPointData>::New();
    average->SetInputData(block);
    average->PassCellDataOff();
    average->Update();
    return vtkSmartPointer<vtkDataSet>(average->GetOutput());
}

// VTK's read of a CGNS file at a time, as ParaView reads it: every base, every array, each
// zone's cell arrays averaged to its points, the zones merged into one grid.
vtkSmartPointer<vtkUnstructuredGrid> vtk_read_cgns(const std::string& path, double time) {
    auto reader = vtkSmartPointer<vtkCGNSReader>::New();
    reader->SetFileName(path.c_str());
    reader->UpdateInformation();
    reader->EnableAllBases();
    reader->EnableAllPointArrays();
    reader->EnableAllCellArrays();
    reader->UpdateTimeStep(time);
    return merged_leaves(reader->GetOutput(), cell_data_to_points);
}

// VTK's read of a Fluent case and its .dat, likewise.
vtkSmartPointer<vtkUnstructuredGrid> vtk_read_fluent(const std::string& path) {
    auto reader = vtkSmartPointer<vtkFLUENTReader>::New();
    reader->SetFileName(path.c_str());
    reader->UpdateInformation();
    reader->EnableAllCellArrays();
    reader->Update();
    return merged_leaves(reader->GetOutput(), cell_data_to_points);
}

const std::string fluent = std::string(SHELLMARCH_DATA) + "/fluent";

FrameSettings channel_frame(const Loaded& l) { return settings_for(l.scene, l.field, 64, {0.4, -1.0, 0.8}); }

TEST(Cgns, EachSolutionRendersAsVtkReadsItAtItsTime) {
    const std::string bent = cgns("bent.cgns");
    const double times[2] = {0.5, 1.0};
    std::string previous;
    for (size_t step = 0; step < 2; ++step) {
        Loaded l = load(bent, "T", {}, step);
        ASSERT_EQ(l.scene.clusters.size(), 3u) << "one cluster per zone";
        FrameSettings s = channel_frame(l);
        TempDir dir;
        ASSERT_TRUE(exits_with(run(render_args(bent, "T", step, s, dir / "t.raw")), 0));
        expect_near_oracle(oracle_of(vtk_read_cgns(bent, times[step]), s, l.field), read_raw(dir / "t.raw", s), s,
                           "bent.cgns at t = " + number(times[step]));
        EXPECT_NE(slurp(dir / "t.raw"), previous) << "the two solutions differ";
        previous = slurp(dir / "t.raw");
    }
    // A vector's magnitude: VTK joins VelocityX, VelocityY and VelocityZ.
    Loaded l = load(bent, "Velocity", {}, 1);
    FrameSettings s = channel_frame(l);
    TempDir dir;
    ASSERT_TRUE(exits_with(run(render_args(bent, "Velocity", 1, s, dir / "v.raw")), 0));
    expect_near_oracle(oracle_of(vtk_read_cgns(bent, 1.0), s, l.field), read_raw(dir / "v.raw", s), s, "bent.cgns's Velocity");
}

TEST(Cgns, CellCentredSolutionsAreAveragedToThePointsAsParaViewDoes) {
    const std::string steady = cgns("steady.cgns");
    for (const char* field : {"T", "P"}) {
        Loaded l = load(steady, field);
        ASSERT_EQ(l.scene.clusters.size(), 1u);
        EXPECT_EQ(l.field.source, std::string(field) == "P" ? FieldSource::Cell : FieldSource::Point);
        FrameSettings s = channel_frame(l);
        TempDir dir;
        ASSERT_TRUE(exits_with(run(render_args(steady, field, 0, s, dir / "s.raw")), 0));
        expect_near_oracle(oracle_of(vtk_read_cgns(steady, 0.0), s, l.field), read_raw(dir / "s.raw", s), s,
                           std::string("steady.cgns's ") + field);
    }
}

TEST(Cgns, ThreeRanksEqualOne) {
    const std::string bent = cgns("bent.cgns");
    Loaded l = load(bent, "T", {}, 1);
    FrameSettings s = channel_frame(l);
    expect_three_ranks_equal_one([&](const std::string& raw) { return render_args(bent, "T", 1, s, raw); }, s);
}

TEST(Cgns, InfoListsTheZonesAsClustersAndTheSolutionsAsTimesteps) {
    RunResult r = run({"info", cgns("bent.cgns"), "--json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["clusters"].size(), 3u) << r.out;
    const char* zones[3] = {"Hexahedra", "Prisms", "Tetrahedra"};
    const char* kinds[3] = {"hexahedron", "wedge", "tetra"};
    const uint64_t cells[3] = {288, 576, 1728};
    for (size_t z = 0; z < 3; ++z) {
        EXPECT_NE(j["clusters"][z]["name"].get<std::string>().find(std::string("zone '") + zones[z] + "'"), std::string::npos) << r.out;
        EXPECT_EQ(j["clusters"][z]["cells"].value(kinds[z], uint64_t(0)), cells[z]) << r.out;
    }
    EXPECT_EQ(j["cell_count"].get<uint64_t>(), 288u + 576u + 1728u);
    EXPECT_EQ(j["timesteps"].get<uint64_t>(), 2u) << r.out;
    EXPECT_EQ(j["times"], nlohmann::json::parse("[0.5, 1.0]")) << r.out;
    // Without iterative data: one timestep, the vertex and the cell-centred solution both offered.
    RunResult steady = run({"info", cgns("steady.cgns"), "--json", "-q"});
    ASSERT_TRUE(exits_with(steady, 0));
    nlohmann::json k = nlohmann::json::parse(steady.out);
    EXPECT_EQ(k["timesteps"].get<uint64_t>(), 1u);
    EXPECT_EQ(k["fields"].size(), 2u) << steady.out;
    EXPECT_EQ(k["cells"]["hexahedron"].get<uint64_t>() + k["cells"]["wedge"].get<uint64_t>(), 192u)
        << "the MIXED section's cells, not its boundary quadrilaterals: " << steady.out;
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST(CgnsBadInput, AStructuredZoneIsNamed) {
    RunResult r = run({"info", cgns("structured.cgns")});
    EXPECT_TRUE(rejects(r, "zone 'Block' is structured; shellmarch reads unstructured zones"));
    EXPECT_NE(r.err.find("structured.cgns"), std::string::npos) << r.describe();
}

TEST(CgnsBadInput, TruncatedAndForeignFilesAreNamed) {
    TempDir dir;
    const std::string whole = slurp(cgns("bent.cgns"));
    for (size_t keep : {size_t(100), whole.size() / 2, whole.size() - 1}) {
        write_bytes(dir / "cut.cgns", whole.substr(0, keep));
        RunResult r = run({"info", dir / "cut.cgns"});
        EXPECT_TRUE(rejects(r, "cut.cgns")) << "kept " << keep << " bytes";
        EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.describe();
    }
    write_bytes(dir / "text.cgns", "CGNS? no: a text file\n");
    EXPECT_TRUE(rejects(run({"info", dir / "text.cgns"}), "text.cgns: not a CGNS file"));
    fs::copy_file(std::string(SHELLMARCH_DATA) + "/flange/flange_000.vtu", dir / "vtu.cgns");
    EXPECT_TRUE(rejects(run({"render", dir / "vtu.cgns", "--out", dir / "x.png"}), "vtu.cgns: not a CGNS file"));
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    write_bytes(dir / "empty.cgns", "");
    EXPECT_TRUE(rejects(run({"info", dir / "empty.cgns"}), "empty"));
}

// Files VTK's reader reads without a word: past its cell types (section_gap), garbage values
// (short_solution), zeros for coordinates it lacks (short_coordinates).
TEST(CgnsBadInput, ClaimsTheNodesCannotHoldAreNamedBeforeVtkReadsThem) {
    const std::vector<std::pair<std::string, std::string>> broken = {
        {"node_number", "/Base/Hexahedra/Cells: node number 28 is not one of the zone's 27 points"},
        {"section_gap", "/Base/Hexahedra/Cells: its cells start at 2"},
        {"short_coordinates", "'CoordinateZ' holds 24 values but the zone has 27 points"},
        {"short_solution", "array 'T' holds 26 values but the zone has 27 points"},
        {"times", "TimeValues lists 2 times for 3 steps"},
        {"no_base", "no CGNSBase_t node: not a CGNS file"},
    };
    for (const auto& [file, message] : broken) {
        RunResult r = run({"info", cgns("broken/" + file + ".cgns")});
        EXPECT_TRUE(rejects(r, file + ".cgns: ")) << file;
        EXPECT_NE(r.err.find(message), std::string::npos) << r.describe();
    }
    // Under mpirun the job ends, every rank with it.
    TempDir dir;
    RunResult many = run_mpi(3, {"render", cgns("broken/section_gap.cgns"), "--out", dir / "x.png"});
    EXPECT_TRUE(exits_with(many, 1));
    EXPECT_NE(many.err.find("section_gap.cgns: /Base/Hexahedra/Cells: its cells start at 2"), std::string::npos) << many.describe();
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// The flange's temperature, as foamDataToFluent writes T: one cell zone, and two.
TEST(Fluent, ACaseAndItsDataRenderAsVtkReadsThem) {
    for (const char* name : {"flange", "flange_zones"}) {
        const std::string cas = fluent + "/" + name + ".cas";
        Loaded l = load(cas, "TEMPERATURE");
        ASSERT_EQ(l.scene.clusters.size(), std::string(name) == "flange" ? 1u : 2u) << "one cluster per cell zone";
        EXPECT_EQ(l.field.source, FieldSource::Cell);
        FrameSettings s = settings_for(l.scene, l.field, 64, {0.5, -1.0, 0.7});
        TempDir dir;
        ASSERT_TRUE(exits_with(run(render_args(cas, "TEMPERATURE", 0, s, dir / "f.raw")), 0));
        expect_near_oracle(oracle_of(vtk_read_fluent(cas), s, l.field), read_raw(dir / "f.raw", s), s, std::string(name) + ".cas");
    }
}

TEST(Fluent, ThreeRanksEqualOne) {
    const std::string cas = fluent + "/flange_zones.cas";
    Loaded l = load(cas, "TEMPERATURE");
    FrameSettings s = settings_for(l.scene, l.field, 64, {0.5, -1.0, 0.7});
    expect_three_ranks_equal_one([&](const std::string& raw) { return render_args(cas, "TEMPERATURE", 0, s, raw); }, s);
}

TEST(Fluent, InfoListsTheCellZonesAsClustersByTheirNames) {
    RunResult r = run({"info", fluent + "/flange_zones.cas", "--json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["clusters"].size(), 2u) << r.out;
    EXPECT_NE(j["clusters"][0]["name"].get<std::string>().find("cell zone 1 'fluid-1'"), std::string::npos) << r.out;
    EXPECT_NE(j["clusters"][1]["name"].get<std::string>().find("cell zone 3 'fluid-2'"), std::string::npos) << r.out;
    // Each zone's own points, not the case's 7,189: VTK's reader gives every zone all of them.
    EXPECT_LT(j["clusters"][0]["points"].get<uint64_t>(), 7189u) << r.out;
    EXPECT_EQ(j["cell_count"].get<uint64_t>(), 5712u) << "5,340 hexahedra and 372 prisms";
    EXPECT_EQ(j["timesteps"].get<uint64_t>(), 1u);
    ASSERT_EQ(j["fields"].size(), 1u) << r.out;
    EXPECT_EQ(j["fields"][0]["name"], "TEMPERATURE");
}

TEST(FluentBadInput, TruncatedForeignAndDatalessCasesAreNamed) {
    TempDir dir;
    const std::string cas = slurp(fluent + "/flange.cas"), dat = slurp(fluent + "/flange.dat");
    write_bytes(dir / "cut.cas", cas.substr(0, cas.size() / 2));
    write_bytes(dir / "cut.dat", dat);
    RunResult r = run({"info", dir / "cut.cas"});
    EXPECT_TRUE(rejects(r, "cut.cas: ends inside a section"));
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.describe();
    // A .dat cut short: VTK's reader drops its field without a word.
    write_bytes(dir / "short.cas", cas);
    write_bytes(dir / "short.dat", dat.substr(0, dat.size() - 100));
    EXPECT_TRUE(rejects(run({"info", dir / "short.cas"}), "short.dat: ends inside a section"));
    write_bytes(dir / "text.cas", "a text file\n");
    EXPECT_TRUE(rejects(run({"info", dir / "text.cas"}), "text.cas: not a Fluent file"));
    // Without its .dat: the mesh alone, said.
    write_bytes(dir / "mesh.cas", cas);
    RunResult mesh = run({"info", dir / "mesh.cas", "--json"});
    ASSERT_TRUE(exits_with(mesh, 0));
    EXPECT_NE(mesh.err.find("no mesh.dat beside it"), std::string::npos) << mesh.describe();
    EXPECT_EQ(nlohmann::json::parse(mesh.out)["cell_count"].get<uint64_t>(), 5712u);
}

}  // namespace
