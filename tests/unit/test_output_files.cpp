// A run's outputs: staged beside their paths, renamed only on commit, removed otherwise; every
// write and close checked.
#include "app/output_files.h"
#include "renderer/mesh/dataset.h"
#include "core/text_file.h"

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

// The message f throws, or "" if it throws nothing.
template <typename F>
std::string thrown(F f) {
    try {
        f();
        return "";
    } catch (const InputError& e) {
        return e.what();
    }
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
        EXPECT_NE(std::string(e.what()).find("/dev/full: cannot write the PNG: the disk is full"), std::string::npos) << e.what();
    }
}

TEST(OutputFiles, PathsAreCheckedForTheirFolderAndKind) {
    fs::path dir = temp_dir();
    auto refused = [](const std::string& path) { return thrown([&] { check_output_path("--out", path); }); };
    EXPECT_EQ(refused((dir / "fine.png").string()), "");
    EXPECT_NE(refused((dir / "no" / "x.png").string()).find("does not exist"), std::string::npos);
    EXPECT_NE(refused(dir.string()).find("not a regular file"), std::string::npos);
    EXPECT_NE(refused("/dev/full").find("not a regular file"), std::string::npos);
    EXPECT_NE(refused((dir / (std::string(300, 'x') + ".png")).string()).find("too long"), std::string::npos);
    fs::create_symlink("/dev/full", dir / "full.png");
    EXPECT_EQ(refused((dir / "full.png").string()), "") << "a link to a device is written through at the commit";
    fs::remove_all(dir);
}

TEST(OutputFiles, ALinkStaysALinkAndItsTargetGetsTheBytes) {
    fs::path dir = temp_dir();
    fs::create_directory(dir / "real");
    fs::create_symlink(dir / "real" / "a.png", dir / "a.png");  // not there yet: the link is written through all the same
    fs::create_symlink("/dev/full", dir / "full.json");
    {
        StagedOutputs outputs;
        stage_file(outputs, (dir / "a.png").string(), "image", "the PNG");
        EXPECT_EQ(names(dir), (std::vector<std::string>{"a.png", "full.json", "real"})) << "staged beside the target, not the link";
        commit_outputs(outputs);
    }
    EXPECT_TRUE(fs::is_symlink(dir / "a.png"));
    EXPECT_EQ(slurp(dir / "real" / "a.png"), "image");
    try {
        StagedOutputs outputs;
        stage_file(outputs, (dir / "real" / "b.png").string(), "image", "the PNG");
        stage_file(outputs, (dir / "full.json").string(), "statistics", "the statistics");
        commit_outputs(outputs);
        ADD_FAILURE() << "writing through a link to /dev/full succeeded";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("full.json: cannot write the statistics: the disk is full"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_symlink(dir / "full.json"));
    EXPECT_EQ(names(dir / "real"), std::vector<std::string>{"a.png"}) << "a device written at the commit fails before any rename";
    fs::remove_all(dir);
}

TEST(OutputFiles, OutputsThatAreOneFileAreRefused) {
    fs::path dir = temp_dir();
    const std::string a = (dir / "a.png").string();
    auto refused = [](const std::vector<std::pair<std::string, std::string>>& outputs) {
        return thrown([&] { check_distinct_outputs(outputs); });
    };
    EXPECT_EQ(refused({{"--out", a}, {"--stats", (dir / "s.json").string()}}), "");
    EXPECT_EQ(refused({{"--out", a}, {"--stats", a}}), "--out " + a + " and --stats " + a + " name the same file");
    const std::string spelled = (dir / "." / "a.png").string();
    EXPECT_EQ(refused({{"--out", a}, {"--out-raw", spelled}}), "--out " + a + " and --out-raw " + spelled + " name the same file");
    std::ofstream(a) << "there";
    fs::create_symlink(a, dir / "l.png");
    const std::string link = (dir / "l.png").string();
    EXPECT_NE(refused({{"--out", a}, {"--stats", link}}), "") << "a link to the file is the file";
    fs::remove_all(dir);
}

TEST(OutputFiles, WriteErrorsSayWhatIsWrong) {
    fs::path dir = temp_dir();
    auto error = [](const std::string& path) {
        return thrown([&] {
            StagedOutputs outputs;
            stage_file(outputs, path, "bytes", "the PNG");
        });
    };
    const std::string missing = error((dir / "no" / "a.png").string());
    EXPECT_NE(missing.find("the folder " + (dir / "no").string() + " does not exist"), std::string::npos) << missing;
    // A staged output's temporary has a short name; check_output_path refuses a long one first.
    const std::string long_name = thrown([&] { write_file((dir / (std::string(300, 'x') + ".png")).string(), "bytes", "the PNG"); });
    EXPECT_NE(long_name.find("too long"), std::string::npos) << long_name;
    const fs::path here = fs::current_path();
    fs::create_directory(dir / "gone");
    fs::current_path(dir / "gone");
    fs::remove(dir / "gone");
    const std::string gone = error("a.png");
    fs::current_path(here);
    EXPECT_NE(gone.find("the working directory does not exist"), std::string::npos) << gone;
    for (const std::string& e : {missing, long_name, gone}) EXPECT_EQ(e.find("disk"), std::string::npos) << e;
    fs::remove_all(dir);
}
