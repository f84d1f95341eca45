// OpenFOAM cases as `shellmarch render` and `info` read them (issue 37): the bundled flange,
// decomposed by decomposePar into 4 processor directories (data/openfoam/make_cases.sh). Its
// image matches the VTK oracle on VTK's own read of the same case, decomposed or reconstructed;
// 3 ranks equal 1; each processor is a cluster; and a case broken as copies break them is named.
#include "renderer/mesh/vtk_io.h"
#include "tests/mpi/reader_checks.h"

#include <nlohmann/json.hpp>

#include <vtkDummyController.h>
#include <vtkPOpenFOAMReader.h>

#include <filesystem>
#include <fstream>

using namespace reader_checks;
namespace fs = std::filesystem;

namespace {

const std::string flange = std::string(SHELLMARCH_DATA) + "/openfoam/flange";
constexpr int last_step = 3;  // t = 0.3
constexpr double last_time = 0.3;

// VTK's whole read of the case at a time: every processor (decomposed) or the root, the internal
// mesh with its cell fields averaged to the points, merged into one grid.
vtkSmartPointer<vtkUnstructuredGrid> vtk_read(const std::string& dir, bool decomposed, double time) {
    auto reader = vtkSmartPointer<vtkPOpenFOAMReader>::New();
    vtkNew<vtkDummyController> one_process;  // without a controller the reader dereferences none
    reader->SetController(one_process);
    reader->SetFileName((dir + "/flange.foam").c_str());
    reader->SetCaseType(decomposed ? 0 : 1);
    reader->CreateCellToPointOn();
    reader->UpdateInformation();
    reader->UpdateTimeStep(time);
    return merged_leaves(reader->GetOutput());
}

// A frame of the flange from outside; the default transfer function makes the cold part clear.
FrameSettings flange_frame(const Loaded& l) { return settings_for(l.scene, l.field, 64, {0.5, -1.0, 0.7}); }

std::vector<std::string> render_args(const std::string& path, const FrameSettings& s, const std::string& raw,
                                     std::vector<std::string> extra = {}) {
    return reader_checks::render_args(path, "T", last_step, s, raw, extra);
}

void expect_near_oracle(const std::vector<glm::vec4>& truth, const std::vector<glm::vec4>& image, const FrameSettings& s) {
    reader_checks::expect_near_oracle(truth, image, s, "the flange");
}

TEST(OpenFoam, ADecomposedCaseRendersAsVtkReadsItsProcessors) {
    LoadOptions decomposed;
    Loaded l = load(flange + "/flange.foam", "T", decomposed, last_step);
    ASSERT_EQ(l.scene.clusters.size(), 4u) << "one cluster per processor directory";
    FrameSettings s = flange_frame(l);
    TempDir dir;
    ASSERT_TRUE(exits_with(run(render_args(flange + "/flange.foam", s, dir / "one.raw")), 0));
    std::vector<glm::vec4> image = read_raw(dir / "one.raw", s);
    expect_near_oracle(oracle_of(vtk_read(flange, true, last_time), s, l.field), image, s);
    // The case directory names the same case as its .foam marker.
    ASSERT_TRUE(exits_with(run(render_args(flange, s, dir / "dir.raw")), 0));
    EXPECT_EQ(slurp(dir / "one.raw"), slurp(dir / "dir.raw"));
}

TEST(OpenFoam, ReconstructedReadsTheRootsOwnMesh) {
    LoadOptions reconstructed;
    reconstructed.foam_case = FoamCase::Reconstructed;
    Loaded l = load(flange + "/flange.foam", "T", reconstructed, last_step);
    ASSERT_EQ(l.scene.clusters.size(), 1u);
    FrameSettings s = flange_frame(l);
    TempDir dir;
    ASSERT_TRUE(exits_with(run(render_args(flange + "/flange.foam", s, dir / "root.raw", {"--case", "reconstructed"})), 0));
    expect_near_oracle(oracle_of(vtk_read(flange, false, last_time), s, l.field), read_raw(dir / "root.raw", s), s);
}

TEST(OpenFoam, ThreeRanksEqualOne) {
    Loaded l = load(flange + "/flange.foam", "T", {}, last_step);
    FrameSettings s = flange_frame(l);
    expect_three_ranks_equal_one([&](const std::string& raw) { return render_args(flange + "/flange.foam", s, raw); }, s);
}

TEST(OpenFoam, InfoListsTheProcessorsAsClustersAndEveryTimeDirectory) {
    RunResult r = run({"info", flange, "--json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["clusters"].size(), 4u) << r.out;
    uint64_t cells = 0;
    for (size_t p = 0; p < 4; ++p) {
        EXPECT_NE(j["clusters"][p]["name"].get<std::string>().find("processor" + std::to_string(p)), std::string::npos) << r.out;
        EXPECT_EQ(j["clusters"][p]["cells"].value("hexahedron", uint64_t(0)) + j["clusters"][p]["cells"].value("wedge", uint64_t(0)),
                  1428u)
            << "decomposePar gave each processor 1,428 cells: " << r.out;
        cells += 1428;
    }
    EXPECT_EQ(j["cell_count"].get<uint64_t>(), cells);
    EXPECT_EQ(j["timesteps"].get<uint64_t>(), 4u) << "the times 0, 0.1, 0.2 and 0.3: " << r.out;
    RunResult root = run({"info", flange, "--case", "reconstructed", "--json", "-q"});
    ASSERT_TRUE(exits_with(root, 0));
    EXPECT_EQ(nlohmann::json::parse(root.out)["clusters"].size(), 1u);
    EXPECT_EQ(nlohmann::json::parse(root.out)["cell_count"].get<uint64_t>(), cells);
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A copy of the bundled case to break.
std::string copy_case(const TempDir& dir) {
    const std::string to = dir / "flange";
    fs::copy(flange, to, fs::copy_options::recursive);
    return to;
}

TEST(OpenFoamBadInput, AMissingProcessorIsNamed) {
    TempDir dir;
    std::string c = copy_case(dir);
    fs::remove_all(c + "/processor1");
    EXPECT_TRUE(rejects(run({"info", c + "/flange.foam"}), "processor1 is missing"));
    fs::remove_all(c);
    c = copy_case(dir);
    fs::remove_all(c + "/processor3");  // the last: only decomposeParDict tells
    EXPECT_TRUE(rejects(run({"render", c, "--out", dir / "x.png"}), "processor3 is missing"));
    EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST(OpenFoamBadInput, ProcessorsWhoseTimesDifferAreNamed) {
    TempDir dir;
    std::string c = copy_case(dir);
    fs::remove_all(c + "/processor2/0.2");
    RunResult r = run({"info", c});
    EXPECT_TRUE(rejects(r, "processor2"));
    EXPECT_NE(r.err.find("time directories differ"), std::string::npos) << r.describe();
}

TEST(OpenFoamBadInput, ReconstructedWithoutARootMeshAndNotACaseAreSaid) {
    TempDir dir;
    std::string c = copy_case(dir);
    fs::remove_all(c + "/constant/polyMesh");
    EXPECT_TRUE(rejects(run({"info", c, "--case", "reconstructed"}), "reconstructPar"));
    EXPECT_TRUE(exits_with(run({"info", c, "-q"}), 0)) << "the processors are still there";
    fs::create_directories(dir / "empty");
    write_text(dir / "empty/case.foam", "");
    EXPECT_TRUE(rejects(run({"info", dir / "empty/case.foam"}), "not an OpenFOAM case"));
    EXPECT_TRUE(rejects(run({"info", dir / "empty"}), "is a directory"));
    RunResult r = run({"info", c, "--case", "recon"});
    EXPECT_TRUE(exits_with(r, 1) && r.err.find("--case") != std::string::npos) << r.describe();
}

TEST(OpenFoamBadInput, ABrokenMeshFileIsNamedNotACrash) {
    TempDir dir;
    std::string c = copy_case(dir);
    fs::remove(c + "/processor0/constant/polyMesh/points.gz");
    write_text(c + "/processor0/constant/polyMesh/points", "FoamFile { format ascii; class vectorField; object points; }\n3\n(\n(0 0 0)\n(1 0");
    EXPECT_TRUE(rejects(run({"info", c}), "processor0"));
}

}  // namespace
