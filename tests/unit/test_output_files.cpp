// A run's outputs: staged beside their paths, renamed only on commit, removed otherwise; every
// write and close checked.
#include "app/output_files.h"
#include "renderer/mesh/dataset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace sm;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
    std::string tmpl = (fs::temp_directory_path() / "shellmarch_outputs_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    return tmpl;
}

std::vector<std::string> names(const fs::path& dir) {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(OutputFiles, OnlyACommittedRunLeavesItsOutputs) {
    fs::path dir = temp_dir();
    {
        StagedOutputs outputs;
        stage_file(outputs, (dir / "a.png").string(), "first", "a");
        stage_file(outputs, (dir / "b.raw").string(), "second", "b");
        EXPECT_EQ(names(dir).size(), 2u) << "two temporaries";
        EXPECT_FALSE(fs::exists(dir / "a.png")) << "nothing at the final path before the commit";
    }
    EXPECT_TRUE(names(dir).empty()) << "an uncommitted run removes its temporaries";
    {
        StagedOutputs outputs;
        stage_file(outputs, (dir / "a.png").string(), "first", "a");
        stage_file(outputs, (dir / "b.raw").string(), "second", "b");
        commit_outputs(outputs);
    }
    EXPECT_EQ(names(dir), (std::vector<std::string>{"a.png", "b.raw"}));
    EXPECT_EQ(slurp(dir / "a.png"), "first");
    EXPECT_EQ(slurp(dir / "b.raw"), "second");
    fs::remove_all(dir);
}

TEST(OutputFiles, AFolderMadeForOutputsGoesWithAFailedRun) {
    fs::path dir = temp_dir();
    fs::create_directory(dir / "kept");
    {
        StagedOutputs outputs;
        stage_folder(outputs, "--heatmap", (dir / "made").string());
        stage_folder(outputs, "--heatmap", (dir / "kept").string());
        stage_file(outputs, (dir / "made" / "a.png").string(), "first", "a");
        stage_file(outputs, (dir / "kept" / "b.png").string(), "second", "b");
        EXPECT_TRUE(fs::is_directory(dir / "made"));
    }
    EXPECT_EQ(names(dir), std::vector<std::string>{"kept"}) << "the folder this run made is gone, the one it found is not";
    EXPECT_TRUE(names(dir / "kept").empty());
    {
        StagedOutputs outputs;
        stage_folder(outputs, "--heatmap", (dir / "made").string());
        stage_file(outputs, (dir / "made" / "a.png").string(), "first", "a");
        commit_outputs(outputs);
    }
    EXPECT_EQ(names(dir / "made"), std::vector<std::string>{"a.png"}) << "a committed run keeps its folder";
    try {
        StagedOutputs outputs;
        stage_folder(outputs, "--heatmap", (dir / "made" / "a.png").string());
        ADD_FAILURE() << "a folder was made over a file";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--heatmap"), std::string::npos) << e.what();
    }
    fs::remove_all(dir);
}

TEST(OutputFiles, AFullDiskIsAnErrorNamingTheFile) {
    try {
        write_file("/dev/full", std::string(1 << 16, 'x'), "the PNG");
        FAIL() << "writing to /dev/full succeeded";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/full: cannot write the PNG"), std::string::npos) << e.what();
    }
}

TEST(OutputFiles, PathsAreCheckedForTheirFolderAndKind) {
    fs::path dir = temp_dir();
    auto refused = [](const std::string& path) {
        try {
            check_output_path("--out", path);
            return std::string();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
    };
    EXPECT_EQ(refused((dir / "fine.png").string()), "");
    EXPECT_NE(refused((dir / "no" / "x.png").string()).find("does not exist"), std::string::npos);
    EXPECT_NE(refused(dir.string()).find("not a regular file"), std::string::npos);
    EXPECT_NE(refused("/dev/full").find("not a regular file"), std::string::npos);
    fs::remove_all(dir);
}
