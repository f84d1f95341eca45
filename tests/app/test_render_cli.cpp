// `shellmarch render` driven as a subprocess with the Vulkan validation layer on: its output files
// (PNG, raw float RGBA, stats JSON) against their contract, the GPU against --reference, the
// fragment modes, timesteps, transfer functions and cameras, and the way it fails on bad input
// (exit 1 with "shellmarch: error: " naming the file or option, or CLI11's code; no signal, no hang).

#include "tests/app/run_binary.h"
#include "tests/app/render_images.h"
#include "renderer/frame.h"

#include <glm/common.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <vtkBiQuadraticQuadraticWedge.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkExodusIIWriter.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkQuadraticHexahedron.h>
#include <vtkQuadraticTetra.h>
#include <vtkSmartPointer.h>
#include <vtkTriQuadraticHexahedron.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <signal.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <tuple>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using namespace app_test;

const fs::path shared = SHELLMARCH_SHARED_DATA;
const std::string flange = std::string(SHELLMARCH_DATA) + "/flange/flange.pvd";
const std::string bluntfin = (shared / "bluntfin_tet.vtu").string();

const bool quiet_vtk = [] {
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_ERROR);
    return true;
}();

::testing::AssertionResult err_has(const RunResult& r, const std::string& needle) {
    if (lower(r.err).find(lower(needle)) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "stderr lacks '" << needle << "'" << r.describe();
}


// A usage error: a non-zero exit (1, or CLI11's own code), no signal, stderr naming the option.
// Refused, exit 1, naming the option, in a message of a few lines at most.
::testing::AssertionResult refuses(const RunResult& r, const std::string& option) {
    if (!(r.exited && r.code == 1)) return ::testing::AssertionFailure() << "expected exit 1" << r.describe();
    if (r.err.size() > 1000) return ::testing::AssertionFailure() << "a message of " << r.err.size() << " bytes" << r.describe();
    return err_has(r, option);
}

// What a folder holds, sorted: a failed run must leave nothing of its own there.
std::vector<std::string> names(const TempDir& dir) {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir.path)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
}

// ---------------------------------------------------------------------------------------------
// Images (Image, load_raw, same_image and the meshes written to render: tests/app/render_images.h)

uint32_t be32(const std::string& s, size_t at) {
    return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
           uint32_t(uint8_t(s[at + 3]));
}

// The flange's bounds, read with VTK from its first timestep.
std::array<double, 6> flange_bounds() {
    static std::array<double, 6> b = [] {
        auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
        reader->SetFileName((std::string(SHELLMARCH_DATA) + "/flange/flange_000.vtu").c_str());
        reader->Update();
        std::array<double, 6> out{};
        reader->GetOutput()->GetBounds(out.data());
        return out;
    }();
    return b;
}

std::string triple(double x, double y, double z) {
    char s[128];
    std::snprintf(s, sizeof s, "%.17g,%.17g,%.17g", x, y, z);
    return s;
}

// ---------------------------------------------------------------------------------------------
// 1. The flange: PNG, raw and stats

TEST(render_cli_Flange, PngRawAndStats) {
    TempDir dir;
    const std::string png = dir / "a.png", raw = dir / "a.raw", stats = dir / "s.json";
    RunResult r = run({"render", flange, "--field", "T", "--size", "40x30", "--out", png, "--out-raw", raw, "--stats", stats});
    ASSERT_TRUE(exits_with(r, 0));

    std::string p = slurp(png);
    ASSERT_GE(p.size(), 24u) << png << " is missing or too short" << r.describe();
    EXPECT_EQ(p.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << "no PNG signature" << r.describe();
    EXPECT_EQ(p.substr(12, 4), "IHDR") << r.describe();
    EXPECT_EQ(be32(p, 16), 40u) << "PNG width" << r.describe();
    EXPECT_EQ(be32(p, 20), 30u) << "PNG height" << r.describe();

    Image img;
    ASSERT_TRUE(load_raw(raw, 40, 30, img)) << r.describe();
    int covered = img.covered(), opaque = 0;
    for (size_t i = 3; i < img.rgba.size(); i += 4) opaque += img.rgba[i] >= 1.0f;
    EXPECT_GT(covered, 0) << "nothing drawn" << r.describe();
    EXPECT_LT(opaque, 40 * 30) << "every pixel opaque" << r.describe();
    for (auto [x, y] : {std::pair{0, 0}, {39, 0}, {0, 29}, {39, 29}})
        EXPECT_EQ(img.px(x, y)[3], 0.0f) << "the default view should leave the corner (" << x << ", " << y << ") empty"
                                         << r.describe();

    json s;
    ASSERT_NO_THROW(s = json::parse(slurp(stats))) << stats << " is not JSON" << r.describe();
    ASSERT_TRUE(s.contains("frames") && s["frames"].is_array() && s["frames"].size() == 1) << s.dump(2);
    const json& f = s["frames"][0];
    for (const char* k : {"integrate_ms", "composite_ms", "total_ms", "fragments"})
        EXPECT_TRUE(f.contains(k) && f[k].is_number()) << "frames[0] lacks " << k << "\n" << s.dump(2);
    EXPECT_GT(f.value("fragments", 0.0), 0.0) << s.dump(2);
    for (const char* k : {"integrate_ms", "composite_ms", "total_ms"}) EXPECT_GE(f.value(k, -1.0), 0.0) << k << "\n" << s.dump(2);
    ASSERT_TRUE(s.contains("memory") && s["memory"].is_object()) << s.dump(2);
    for (const char* k : {"vertices_bytes", "scalars_bytes", "connectivity_bytes", "shell_bytes", "elements_compact_bytes",
                          "elements_uncompacted_bytes"})
        EXPECT_TRUE(s["memory"].contains(k) && s["memory"][k].is_number_unsigned()) << "memory lacks " << k << "\n" << s.dump(2);
    EXPECT_NE(s.value("device", std::string()).find("llvmpipe"), std::string::npos) << s.dump(2);

    RunResult ri = run({"info", flange, "--json", "-q"});
    ASSERT_TRUE(exits_with(ri, 0));
    json info = json::parse(ri.out, nullptr, false);
    ASSERT_TRUE(info.is_object() && info.contains("memory")) << ri.out;
    // The renderer's own search structure is render's only: info builds none.
    json memory = s["memory"];
    EXPECT_GT(memory.value("traversal_bytes", uint64_t(0)), 0u) << "the BLAS and TLAS\n" << s.dump(2);
    memory.erase("traversal_bytes");
    EXPECT_EQ(memory, info["memory"]) << "render --stats and info --json report different memory\n  render: "
                                      << s["memory"].dump() << "\n  info:   " << info["memory"].dump();
}

// The PNG is the raw image over --background, rounded to 8 bits, in the same row order.
TEST(render_cli_Flange, PngIsRawOverBackground) {
    TempDir dir;
    const std::string png = dir / "b.png";
    const float bg[3] = {0.25f, 0.5f, 0.75f};
    Image img;
    RunResult r;
    ASSERT_TRUE(render_raw(flange, 40, 30, {"--out", png, "--background", "0.25,0.5,0.75"}, dir, "b", img, &r));
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(png.c_str(), &w, &h, &n, 3);
    ASSERT_NE(data, nullptr) << png << ": " << stbi_failure_reason() << r.describe();
    std::vector<unsigned char> rgb(data, data + size_t(w) * size_t(h) * 3);
    stbi_image_free(data);
    ASSERT_EQ(w, 40);
    ASSERT_EQ(h, 30);
    int worst = 0, wx = 0, wy = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                float v = img.px(x, y)[c] + (1.0f - img.px(x, y)[3]) * bg[c];
                int expect = int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
                int d = std::abs(expect - int(rgb[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c)]));
                if (d > worst) worst = d, wx = x, wy = y;
            }
    EXPECT_LE(worst, 1) << "PNG differs from raw over the background by " << worst << "/255 at (" << wx << ", " << wy
                        << ")" << r.describe();
}

// Row order: a camera whose look-at point lies well below the mesh puts the mesh in the top rows;
// one looking to the right of it (+x, with the camera looking along +y and up = +z) puts it left.
TEST(render_cli_Flange, RawStartsWithTheTopRow) {
    auto b = flange_bounds();
    double cx = (b[0] + b[1]) / 2, cy = (b[2] + b[3]) / 2, cz = (b[4] + b[5]) / 2;
    double d = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
    // At distance 3d with fovy 60 the view is 3.46d tall; the mesh (at most d across) sits 0.6d
    // above (and to the left of) the centre of the view.
    std::string camera = triple(cx + 0.6 * d, cy - 3 * d, cz - 0.6 * d) + ":" + triple(cx + 0.6 * d, cy, cz - 0.6 * d) +
                         ":0,0,1:60";
    TempDir dir;
    Image img;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--camera", camera}, dir, "c", img));
    int top = 0, bottom = 0, left = 0, right = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x)
            if (img.px(x, y)[3] > 0.0f) (y < 16 ? top : bottom)++, (x < 16 ? left : right)++;
    EXPECT_GT(top, 0) << "camera " << camera;
    EXPECT_EQ(bottom, 0) << "the mesh should be in the top half only (top row first); camera " << camera;
    EXPECT_GT(left, 0) << "camera " << camera;
    EXPECT_EQ(right, 0) << "the mesh should be in the left half only; camera " << camera;
}

// ---------------------------------------------------------------------------------------------
// 2. The GPU against --reference

TEST(render_cli_Reference, BluntfinGpuMatchesReference) {
    TempDir dir;
    Image gpu, ref;
    ASSERT_TRUE(render_raw(bluntfin, 32, 32, {"--field", "Density"}, dir, "gpu", gpu));
    ASSERT_TRUE(render_raw(bluntfin, 32, 32, {"--field", "Density", "--reference"}, dir, "ref", ref));
    EXPECT_GT(gpu.covered(), 0);
    EXPECT_LE(max_diff(gpu, ref), one_level) << diff_text(gpu, ref);
}

// ---------------------------------------------------------------------------------------------
// 3. Fragment modes

TEST(render_cli_Fragments, ModesOnTheFlange) {
    TempDir dir;
    std::vector<std::string> modes{"two-pass", "fixed:1:merge", "fixed:4:drop", "fixed:8:merge", "fixed:1:drop"};
    std::vector<Image> img(modes.size());
    for (size_t i = 0; i < modes.size(); ++i) {
        SCOPED_TRACE("--fragments " + modes[i]);
        std::string stats = dir / ("s" + std::to_string(i) + ".json");
        ASSERT_TRUE(render_raw(flange, 40, 30, {"--fragments", modes[i], "--stats", stats}, dir, "f" + std::to_string(i), img[i]));
        EXPECT_GT(img[i].covered(), 0);
        if (modes[i] == "two-pass") {
            json s = json::parse(slurp(stats), nullptr, false);
            EXPECT_TRUE(s.is_object() && s["frames"][0].contains("segment_search_ms"))
                << "two-pass stats lack segment_search_ms\n" << s.dump(2);
        }
    }
    EXPECT_LE(max_diff(img[0], img[3]), one_level) << "two-pass against fixed:8:merge: " << diff_text(img[0], img[3]);
    // Merging into one fragment still accounts for every segment: close to two-pass (checked: equal).
    EXPECT_LE(max_diff(img[0], img[1]), one_level) << "two-pass against fixed:1:merge: " << diff_text(img[0], img[1]);
    // Keeping only the nearest segment loses the ones behind it (checked: differs by far more).
    EXPECT_GT(max_diff(img[0], img[4]), 10 * one_level) << "two-pass against fixed:1:drop: " << diff_text(img[0], img[4]);
}

// ---------------------------------------------------------------------------------------------
// 4. Timesteps

TEST(render_cli_Timestep, FirstAndLastDifferAndBeyondIsRejected) {
    TempDir dir;
    Image t0, t10;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T", "--timestep", "0"}, dir, "t0", t0));
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T", "--timestep", "10"}, dir, "t10", t10));
    EXPECT_GT(max_diff(t0, t10), 10 * one_level) << "T spreads over time: " << diff_text(t0, t10);
    RunResult r = run({"render", flange, "--size", "32x32", "--timestep", "11", "--out-raw", dir / "t11.raw", "-q"});
    EXPECT_TRUE(rejects(r, "timestep"));
    EXPECT_TRUE(err_has(r, "flange.pvd"));
}

TEST(render_cli_Timestep, MovieFramesEqualOneShotRenders) {
    TempDir dir;
    RunResult r = run({"render", flange, "--field", "T", "--size", "48x40", "--timesteps", "2:10:4", "--out", dir / "f_%02d.png",
                       "--stats", dir / "stats.json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    EXPECT_FALSE(fs::exists(dir / "f_03.png"));
    nlohmann::json stats = nlohmann::json::parse(slurp(dir / "stats.json"));
    ASSERT_EQ(stats["frames"].size(), 3u);
    for (int k : {2, 6, 10}) {
        char name[32];
        std::snprintf(name, sizeof name, "f_%02d.png", k);
        ASSERT_TRUE(fs::exists(dir / name)) << name;
        RunResult one = run({"render", flange, "--field", "T", "--size", "48x40", "--timestep", std::to_string(k), "--out",
                             dir / "one.png", "-q"});
        ASSERT_TRUE(exits_with(one, 0));
        EXPECT_EQ(slurp(dir / name), slurp(dir / "one.png")) << "timestep " << k << ": the movie frame differs from a one-shot render";
        EXPECT_EQ(stats["frames"][(k - 2) / 4]["timestep"].get<int>(), k);
    }
}

TEST(render_cli_Timestep, BadMoviesAreRejected) {
    TempDir dir;
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "5:2", "--out", dir / "f_%d.png"}), "--timesteps"));
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "0:2:0", "--out", dir / "f_%d.png"}), "--timesteps"));
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "0:2", "--out", dir / "f.png"}), "%d"));
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "0:2", "--out", dir / "f_%d_%d.png"}), "%d"));
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "0:2", "--out", dir / "f_%s.png"}), "%d"));
    EXPECT_TRUE(rejects(run({"render", flange, "--timesteps", "0:2", "--out", dir / "f_%d.png", "--out-raw", dir / "x.raw"}),
                        "--out-raw"));
    RunResult beyond = run({"render", flange, "--size", "8x8", "--timesteps", "9:12", "--out", dir / "f_%d.png", "-q"});
    EXPECT_TRUE(rejects(beyond, "--timesteps"));
    EXPECT_TRUE(err_has(beyond, "flange.pvd"));
}

std::vector<unsigned char> png_rgb(const std::string& path) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
    if (!data) return {};
    std::vector<unsigned char> rgb(data, data + size_t(w) * size_t(h) * 3);
    stbi_image_free(data);
    return rgb;
}

int png_max_diff(const std::string& a, const std::string& b) {
    std::vector<unsigned char> x = png_rgb(a), y = png_rgb(b);
    if (x.size() != y.size() || x.empty()) return 256;
    int d = 0;
    for (size_t i = 0; i < x.size(); ++i) d = std::max(d, std::abs(int(x[i]) - int(y[i])));
    return d;
}

// The default view turned half way round its up vector (+y) about the look-at point: eye
// (lx - (ex - lx), ey, lz - (ez - lz)), computed here from the bounds as default_pose frames them.
TEST(render_cli_Orbit, FramesTurnAboutTheLookAtPoint) {
    TempDir dir;
    RunResult r = run({"render", flange, "--field", "T", "--size", "48x40", "--orbit", "4", "--out", dir / "o_%d.png", "--stats",
                       dir / "stats.json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json stats = nlohmann::json::parse(slurp(dir / "stats.json"));
    ASSERT_EQ(stats["frames"].size(), 4u);
    EXPECT_DOUBLE_EQ(stats["frames"][2]["yaw_deg"].get<double>(), 180.0);
    ASSERT_TRUE(exits_with(run({"render", flange, "--field", "T", "--size", "48x40", "--out", dir / "one.png", "-q"}), 0));
    EXPECT_LE(png_max_diff(dir / "o_0.png", dir / "one.png"), 1) << "frame 0 is the start view";
    EXPECT_GT(png_max_diff(dir / "o_1.png", dir / "o_0.png"), 20) << "a quarter turn shows";
    auto b = flange_bounds();
    sm::CameraPose v = sm::default_pose(glm::dvec3(b[0], b[2], b[4]), glm::dvec3(b[1], b[3], b[5]));
    glm::dvec3 eye = v.look + glm::dvec3(-(v.eye.x - v.look.x), v.eye.y - v.look.y, -(v.eye.z - v.look.z));
    std::string camera = triple(eye.x, eye.y, eye.z) + ":" + triple(v.look.x, v.look.y, v.look.z) + ":0,1,0:" +
                         std::to_string(v.fovy_deg);
    ASSERT_TRUE(exits_with(run({"render", flange, "--field", "T", "--size", "48x40", "--camera", camera, "--out", dir / "half.png", "-q"}), 0));
    EXPECT_LE(png_max_diff(dir / "o_2.png", dir / "half.png"), 1) << "frame 2 of 4 is the view from the other side";
    EXPECT_TRUE(rejects(run({"render", flange, "--orbit", "0"}), "--orbit"));
    EXPECT_TRUE(rejects(run({"render", flange, "--orbit", "3", "--out", dir / "x.png"}), "%d"));
    EXPECT_TRUE(rejects(run({"render", flange, "--orbit", "3", "--timesteps", "0:2", "--out", dir / "x%d.png"}), "--orbit"));
}

// ---------------------------------------------------------------------------------------------
// 5. Transfer functions

TEST(render_cli_TransferFunction, ParaViewJsonAndItsFailures) {
    TempDir dir;
    const std::string tf = dir / "tf.json";
    write_text(tf, R"([{"Name":"x","RGBPoints":[273,0,0,1, 573,1,0,0],"Points":[273,0,0.5,0, 573,0.8,0.5,0]}])");
    Image a, b, dflt;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T", "--tf", tf}, dir, "tf", a));
    EXPECT_GT(a.covered(), 0);
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T", "--tf", tf, "--tf-range", "300,400"}, dir, "tfr", b));
    EXPECT_GT(max_diff(a, b), 10 * one_level) << "--tf-range 300,400 with --tf: " << diff_text(a, b);
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T"}, dir, "dflt", dflt));
    EXPECT_GT(max_diff(a, dflt), 10 * one_level) << "--tf against the default: " << diff_text(a, dflt);

    const std::string broken = dir / "broken_tf.json", no_rgb = dir / "no_rgb_points.json",
                      missing = dir / "missing_tf.json";
    write_text(broken, R"([{"Name":"x","RGBPoints":[273,0,0,)");
    write_text(no_rgb, R"([{"Name":"x","Points":[273,0,0.5,0, 573,0.8,0.5,0]}])");
    for (const std::string& file : {broken, no_rgb, missing}) {
        RunResult r = run({"render", flange, "--size", "16x16", "--tf", file, "--out-raw", dir / "x.raw", "-q"});
        EXPECT_TRUE(rejects(r, fs::path(file).filename().string()));
    }
}

TEST(render_cli_TransferFunction, RangeChangesTheDefault) {
    TempDir dir;
    Image a, b;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T"}, dir, "a", a));
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--field", "T", "--tf-range", "300,400"}, dir, "b", b));
    EXPECT_GT(max_diff(a, b), 10 * one_level) << diff_text(a, b);
}

// ---------------------------------------------------------------------------------------------
// 6. Cameras

TEST(render_cli_Camera, LookingAwaySeesNothing) {
    auto b = flange_bounds();
    double cx = (b[0] + b[1]) / 2, cy = (b[2] + b[3]) / 2, cz = (b[4] + b[5]) / 2, far = 10 * (b[1] - b[0] + b[3] - b[2]);
    std::string camera = triple(cx + far, cy, cz) + ":" + triple(cx + 2 * far, cy, cz) + ":0,0,1:60";
    TempDir dir;
    Image img;
    RunResult r;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--camera", camera}, dir, "away", img, &r));
    EXPECT_EQ(img.covered(), 0) << "camera " << camera;
    for (float v : img.rgba) ASSERT_EQ(v, 0.0f) << "camera " << camera;
    EXPECT_TRUE(err_has(r, "the frame shows nothing: no ray meets")) << "an empty frame should say so";
}

TEST(render_cli_Camera, AnInvisibleTransferFunctionIsNamed) {
    TempDir dir;
    write_text(dir / "clear.json", R"([{"RGBPoints":[0,1,1,1, 1000,1,1,1],"Points":[0,0,0.5,0, 1000,0,0.5,0]}])");
    Image img;
    RunResult r;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--tf", dir / "clear.json"}, dir, "clear", img, &r));
    EXPECT_EQ(img.covered(), 0);
    EXPECT_TRUE(err_has(r, "the transfer function's opacity is 0 for 'T'"));
    ASSERT_TRUE(render_raw(flange, 32, 32, {}, dir, "seen", img, &r));
    EXPECT_GT(img.covered(), 0);
    EXPECT_EQ(r.err.find("shows nothing"), std::string::npos) << r.describe();
}

TEST(render_cli_Camera, InsideTheMeshSeesIt) {
    auto b = flange_bounds();
    double cx = (b[0] + b[1]) / 2, cy = (b[2] + b[3]) / 2, cz = (b[4] + b[5]) / 2;
    std::string camera = triple(cx, cy, cz) + ":" + triple(cx + 1, cy, cz) + ":0,0,1:90";
    TempDir dir;
    Image gpu, ref;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--camera", camera}, dir, "inside", gpu));
    EXPECT_GT(gpu.covered(), 0) << "camera " << camera;
    ASSERT_TRUE(render_raw(flange, 32, 32, {"--camera", camera, "--reference"}, dir, "inside_ref", ref));
    EXPECT_LE(max_diff(gpu, ref), one_level) << "camera " << camera << ": GPU against --reference: " << diff_text(gpu, ref);
}

TEST(render_cli_Camera, BadCamerasAreRejected) {
    TempDir dir;
    for (const char* camera : {"1,2,3:4,5,6:0,0,1",            // three parts
                               "1,2,3:4,5,6:0,0,1:30:5",       // five parts
                               "1,2:4,5,6:0,0,1:30",           // two numbers for the eye
                               "a,2,3:4,5,6:0,0,1:30",         // not a number
                               "0,0,0:1,0,0:0,0,1:30x",        // not a number
                               "1,2,3:1,2,3:0,0,1:30",         // eye == look
                               "0,0,0:1,0,0:2,0,0:30",         // up along the view direction
                               "0,0,0:1,0,0:0,0,0:30",         // no up
                               "0,0,0:1,0,0:0,0,1:0",          // fovy 0
                               "0,0,0:1,0,0:0,0,1:190",        // fovy 190
                               "0,0,0:1,0,0:0,0,1:-10"}) {     // fovy < 0
        SCOPED_TRACE(std::string("--camera ") + camera);
        RunResult r = run({"render", flange, "--size", "16x16", "--camera", camera, "--out-raw", dir / "x.raw", "-q"});
        EXPECT_TRUE(rejects(r, "--camera"));
    }
}

// Non-finite camera numbers pass as numbers and render an empty image with exit 0 (a product bug
// at the time of writing); run with --gtest_also_run_disabled_tests.
TEST(render_cli_Camera, NonFiniteCamerasAreRejected) {
    TempDir dir;
    for (const char* camera : {"nan,0,0:1,0,0:0,0,1:30", "0,0,0:inf,0,0:0,0,1:30", "0,0,0:1,0,0:0,0,1:nan", ""}) {
        SCOPED_TRACE(std::string("--camera '") + camera + "'");
        RunResult r = run({"render", flange, "--size", "16x16", "--camera", camera, "--out-raw", dir / "x.raw", "-q"});
        EXPECT_TRUE(rejects(r, "--camera"));
    }
}

// ---------------------------------------------------------------------------------------------
// 6b. Large offsets and spans: ParaView shifts and scales in double before going to float, and so
// must we. Each image is compared with the same mesh and field without the offset.

// The flange's first timestep with its points moved by `shift` (in double) and, besides T, the
// point field "q": T mapped onto [0, 0.02], times `scale`, plus `offset`, written as doubles.
std::string flange_moved(const TempDir& dir, const std::string& name, glm::dvec3 shift, double offset, double scale) {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName((std::string(SHELLMARCH_DATA) + "/flange/flange_000.vtu").c_str());
    reader->Update();
    vtkUnstructuredGrid* grid = reader->GetOutput();
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
        double p[3];
        grid->GetPoint(i, p);
        points->InsertNextPoint(p[0] + shift.x, p[1] + shift.y, p[2] + shift.z);
    }
    grid->SetPoints(points);
    vtkDataArray* t = grid->GetPointData()->GetArray("T");
    double range[2];
    t->GetRange(range);
    auto q = vtkSmartPointer<vtkDoubleArray>::New();
    q->SetName("q");
    for (vtkIdType i = 0; i < t->GetNumberOfTuples(); ++i)
        q->InsertNextValue(offset + scale * 0.02 * (t->GetComponent(i, 0) - range[0]) / (range[1] - range[0]));
    grid->GetPointData()->AddArray(q);
    return write_vtu(grid, dir / name);
}

// ---------------------------------------------------------------------------------------------
// Quadratic cells (issue 37): cut into linear cells along their own nodes.

TEST(render_cli_Quadratic, Tet10WithALinearFieldRendersAsItsLinearTets) {
    // Each coarse cube cut into six tetrahedra around its diagonal; the 10-node tetrahedra put
    // their mid-edge nodes on the grid points halfway along, where the linear field is the mean.
    TempDir dir;
    GridMesh m;
    vtkNew<vtkQuadraticTetra> tet10;
    std::vector<std::vector<int>> linear, quadratic;
    const glm::ivec3 axis[3] = {{2, 0, 0}, {0, 2, 0}, {0, 0, 2}};
    const int order[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < m.n; ++k)
        for (int j = 0; j < m.n; ++j)
            for (int i = 0; i < m.n; ++i)
                for (const auto& o : order) {
                    glm::ivec3 v0(2 * i, 2 * j, 2 * k), v1 = v0 + axis[o[0]], v2 = v1 + axis[o[1]], v3 = v2 + axis[o[2]];
                    linear.push_back({m.id(v0), m.id(v1), m.id(v2), m.id(v3)});
                    quadratic.push_back(nodes_at(m, tet10, v0, v1, v2, v3));
                }
    const std::string l = m.write(dir, "linear.vtu", VTK_TETRA, linear, linear_field);
    const std::string q = m.write(dir, "tet10.vtu", VTK_QUADRATIC_TETRA, quadratic, linear_field, true);
    Image a, b;
    ASSERT_TRUE(render_both(l, q, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "10-node tetrahedra whose mid-edge nodes carry the linear field";
    EXPECT_TRUE(three_ranks_equal_one(q, dir));
    EXPECT_EQ(info_number(q, "quadratic_cells"), quadratic.size());
    EXPECT_EQ(info_number(q, "cell_count"), 8 * quadratic.size());
    // A cluster array labels every cell a quadratic cell is cut into.
    RunResult parts = run({"info", q, "--json", "-q", "--cluster-array", "part"});
    ASSERT_TRUE(exits_with(parts, 0));
    json j = json::parse(parts.out);
    ASSERT_EQ(j["clusters"].size(), 2u) << parts.out;
    for (const json& c : j["clusters"]) EXPECT_EQ(c["cells"].value("tetra", uint64_t(0)), 4 * quadratic.size()) << parts.out;
}

TEST(render_cli_Quadratic, Hex27AndWedge18FollowTheirCurvedEdges) {
    // On a bent grid, a 27-node hexahedron over 2x2x2 grid cells (and an 18-node wedge over the
    // same prisms) cut along its nodes is those grid cells: the image must be the fine mesh's,
    // whatever the field.
    TempDir dir;
    GridMesh m;
    m.bent = true;
    vtkNew<vtkTriQuadraticHexahedron> hex27;
    vtkNew<vtkBiQuadraticQuadraticWedge> wedge18;
    const auto [fine_hexes, coarse_hexes] = m.hexes(hex27);
    const auto [fine_wedges, coarse_wedges] = m.wedges(wedge18);
    const std::string fh = m.write(dir, "hexes.vtu", VTK_HEXAHEDRON, fine_hexes, curved_field);
    const std::string qh = m.write(dir, "hex27.vtu", VTK_TRIQUADRATIC_HEXAHEDRON, coarse_hexes, curved_field);
    const std::string fw = m.write(dir, "wedges.vtu", VTK_WEDGE, fine_wedges, curved_field);
    const std::string qw = m.write(dir, "wedge18.vtu", VTK_BIQUADRATIC_QUADRATIC_WEDGE, coarse_wedges, curved_field);
    Image a, b;
    ASSERT_TRUE(render_both(fh, qh, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "27-node hexahedra on a bent grid";
    ASSERT_TRUE(render_both(fw, qw, dir, a, b));
    EXPECT_TRUE(same_image(a, b)) << "18-node wedges on a bent grid";
    EXPECT_EQ(info_number(qh, "cell_count"), fine_hexes.size());
    EXPECT_EQ(info_number(qw, "cell_count"), fine_wedges.size());
}

// The .vtu as VTK's Exodus II writer writes it: one element block per cell type, the point
// fields as nodal variables.
std::string as_exodus(const std::string& vtu, const std::string& out) {
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(vtu.c_str());
    reader->Update();
    vtkNew<vtkUnstructuredGrid> grid;
    grid->DeepCopy(reader->GetOutput());
    // Exodus lists a HEX20's vertical edges before its top ones, and VTK's reader reorders them;
    // VTK 9.1's writer does not, so the file is put in Exodus's order here, as a solver writes it.
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
        if (grid->GetCellType(c) != VTK_QUADRATIC_HEXAHEDRON) continue;
        vtkNew<vtkIdList> ids;
        grid->GetCellPoints(c, ids);
        for (vtkIdType k = 12; k < 16; ++k) {
            vtkIdType top = ids->GetId(k);
            ids->SetId(k, ids->GetId(k + 4));
            ids->SetId(k + 4, top);
        }
        grid->ReplaceCell(c, 20, ids->GetPointer(0));
    }
    vtkNew<vtkIntArray> block;
    block->SetName("ObjectId");
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) block->InsertNextValue(grid->GetCellType(c));
    grid->GetCellData()->AddArray(block);
    vtkNew<vtkExodusIIWriter> writer;
    writer->SetFileName(out.c_str());
    writer->SetInputData(grid);
    writer->WriteAllTimeStepsOff();
    writer->Write();
    return out;
}

TEST(render_cli_Quadratic, ExodusTetra10AndHex20BlocksRenderAsTheirVtu) {
    // Exodus numbers a HEX20's nodes its own way; VTK's reader maps them to VTK's order, and the
    // cut must then follow the same nodes as for the .vtu. (VTK 9.1's writer cannot write HEX27:
    // it names the block's type "UNKNOWN CELL TYPE".)
    TempDir dir;
    GridMesh m;
    m.bent = true;
    vtkNew<vtkQuadraticTetra> tet10;
    vtkNew<vtkQuadraticHexahedron> hex20;
    std::vector<std::vector<int>> tets;  // a corner tetrahedron of each coarse cube
    for (int k = 0; k < m.n; ++k)
        for (int j = 0; j < m.n; ++j)
            for (int i = 0; i < m.n; ++i) {
                const glm::ivec3 o(2 * i, 2 * j, 2 * k);
                tets.push_back(nodes_at(m, tet10, o, o + glm::ivec3(2, 0, 0), o + glm::ivec3(0, 2, 0), o + glm::ivec3(0, 0, 2)));
            }
    const std::pair<std::string, std::string> cases[] = {
        {m.write(dir, "hex20.vtu", VTK_QUADRATIC_HEXAHEDRON, m.hexes(hex20).second, curved_field), "hex20.e"},
        {m.write(dir, "tet10.vtu", VTK_QUADRATIC_TETRA, tets, curved_field), "tet10.e"}};
    for (const auto& [vtu, exo] : cases) {
        SCOPED_TRACE(exo);
        const std::string e = as_exodus(vtu, dir / exo);
        // VTK's writer leaves out the points no cell uses, and with them a part of the field's
        // range: both images take the .vtu's range.
        std::vector<std::string> view = unit_cube_view;
        view.insert(view.end(), {"--tf-range", "-1,2.6"});
        Image a, b;
        ASSERT_TRUE(render_raw(vtu, 48, 40, view, dir, "a", a));
        ASSERT_TRUE(render_raw(e, 48, 40, view, dir, "b", b));
        EXPECT_TRUE(same_image(a, b));
        EXPECT_EQ(info_number(e, "quadratic_cells"), info_number(vtu, "quadratic_cells"));
        EXPECT_GT(info_number(e, "quadratic_cells"), 0u);
    }
}

// ---------------------------------------------------------------------------------------------
// EnSight Gold (issue 37): a case written here as the format's spec lays out ASCII files.

// The tets of `cells` as EnSight parts (part k holds the cells whose index mod `parts` is k, each
// with its own coordinates), and a node variable "f" at times 0 and 1: f(p) * (1 + t).
std::string write_ensight(const TempDir& dir, const GridMesh& m, const std::vector<std::vector<int>>& cells, int parts) {
    auto line = [](std::ostream& o, double x) {
        char t[32];
        std::snprintf(t, sizeof t, "%12.5e\n", x);
        o << t;
    };
    auto count = [](std::ostream& o, size_t n) {
        char t[32];
        std::snprintf(t, sizeof t, "%10zu\n", n);
        o << t;
    };
    std::ofstream geo(dir / "mesh.geo");
    std::ofstream var[2] = {std::ofstream(dir / "mesh.f0000"), std::ofstream(dir / "mesh.f0001")};
    geo << "grid\nwritten by test_render_cli\nnode id off\nelement id off\n";
    for (auto& v : var) v << "f\n";
    for (int part = 0; part < parts; ++part) {
        std::map<int, size_t> local;  // grid point -> the part's node, from 1
        std::vector<int> order;
        for (size_t c = size_t(part); c < cells.size(); c += size_t(parts))
            for (int id : cells[c])
                if (local.emplace(id, order.size() + 1).second) order.push_back(id);
        geo << "part\n";
        count(geo, size_t(part + 1));
        geo << "part " << part + 1 << "\ncoordinates\n";
        count(geo, order.size());
        for (int axis = 0; axis < 3; ++axis)
            for (int id : order) {
                const int n = 2 * m.n + 1;
                glm::dvec3 p = m.at(id % n, (id / n) % n, id / (n * n));
                line(geo, p[axis]);
            }
        geo << "tetra4\n";
        count(geo, (cells.size() - size_t(part) + size_t(parts) - 1) / size_t(parts));
        for (size_t c = size_t(part); c < cells.size(); c += size_t(parts)) {
            for (int id : cells[c]) {
                char t[16];
                std::snprintf(t, sizeof t, "%10zu", local[id]);
                geo << t;
            }
            geo << "\n";
        }
        for (int step = 0; step < 2; ++step) {
            var[step] << "part\n";
            count(var[step], size_t(part + 1));
            var[step] << "coordinates\n";
            const int n = 2 * m.n + 1;
            for (int id : order) line(var[step], linear_field(m.at(id % n, (id / n) % n, id / (n * n))) * (1.0 + step));
        }
    }
    const std::string path = dir / "mesh.case";
    write_text(path, "FORMAT\ntype: ensight gold\n\nGEOMETRY\nmodel: mesh.geo\n\nVARIABLE\nscalar per node: 1 f mesh.f****\n\n"
                     "TIME\ntime set: 1\nnumber of steps: 2\nfilename start number: 0\nfilename increment: 1\ntime values: 0.0 1.0\n");
    return path;
}

double twice_linear_field(glm::dvec3 p) { return 2.0 * linear_field(p); }

TEST(render_cli_EnSight, PartsAreClustersAndTimestepsRenderAsTheSameVtu) {
    TempDir dir;
    GridMesh m;
    std::vector<std::vector<int>> tets;
    const glm::ivec3 axis[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const int order[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < 2 * m.n; ++k)
        for (int j = 0; j < 2 * m.n; ++j)
            for (int i = 0; i < 2 * m.n; ++i)
                for (const auto& o : order) {
                    glm::ivec3 v0(i, j, k), v1 = v0 + axis[o[0]], v2 = v1 + axis[o[1]], v3 = v2 + axis[o[2]];
                    tets.push_back({m.id(v0), m.id(v1), m.id(v2), m.id(v3)});
                }
    const std::string ensight = write_ensight(dir, m, tets, 2);
    // The same cells as one .vtu, cut into the same two clusters by its cell array.
    const std::string vtu = m.write(dir, "same.vtu", VTK_TETRA, tets, twice_linear_field, true);
    RunResult r = run({"info", ensight, "--json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    json j = json::parse(r.out);
    EXPECT_EQ(j["clusters"].size(), 2u) << "a cluster per part\n" << r.out;
    EXPECT_EQ(j.value("timesteps", 0), 2) << r.out;
    EXPECT_EQ(j.value("cell_count", uint64_t(0)), tets.size()) << r.out;
    const std::vector<std::string> view{"--camera", "2.2,1.5,2.7:0.5,0.5,0.5:0,1,0:25", "--dt", "0.004", "--unit-distance", "0.15",
                                        "--tf-range", "0,12", "--field", "f"};
    std::vector<std::string> a_args = view, b_args = view;
    a_args.insert(a_args.end(), {"--timestep", "1"});
    b_args.insert(b_args.end(), {"--cluster-array", "part"});
    Image a, b;
    ASSERT_TRUE(render_raw(ensight, 48, 40, a_args, dir, "ensight", a));
    ASSERT_TRUE(render_raw(vtu, 48, 40, b_args, dir, "vtu", b));
    EXPECT_TRUE(same_image(b, a)) << "EnSight timestep 1 against the .vtu with its values";
    // A part that names a missing file, and a case that names a missing geometry.
    fs::remove(dir / "mesh.f0001");
    EXPECT_TRUE(refuses(run({"render", ensight, "--timestep", "1", "--out-raw", dir / "x.raw", "-q"}), "mesh.case"));
    fs::remove(dir / "mesh.geo");
    EXPECT_TRUE(refuses(run({"info", ensight, "-q"}), "mesh.case"));
}

TEST(render_cli_Quadratic, OtherHigherOrderCellsAreNamed) {
    TempDir dir;
    GridMesh m;
    std::vector<int> ids(19);
    for (int k = 0; k < 19; ++k) ids[size_t(k)] = k;
    const std::string path = m.write(dir, "pyramid19.vtu", VTK_TRIQUADRATIC_PYRAMID, {ids}, linear_field);
    EXPECT_TRUE(refuses(run({"render", path, "--out-raw", dir / "x.raw", "-q"}), "vtkTriQuadraticPyramid"));
}

TEST(render_cli_Offsets, AMeshAtUtmCoordinatesRendersAsItDoesAtZero) {
    TempDir dir;
    const glm::dvec3 utm(512345.678, 4234567.891, 1234.5);
    const std::string home = flange_moved(dir, "home.vtu", glm::dvec3(0.0), 0.0, 1.0);
    const std::string far = flange_moved(dir, "far.vtu", utm, 0.0, 1.0);
    Image a, b;
    ASSERT_TRUE(render_raw(home, 48, 40, {"--field", "T"}, dir, "home", a));
    RunResult r;
    ASSERT_TRUE(render_raw(far, 48, 40, {"--field", "T"}, dir, "far", b, &r));
    EXPECT_TRUE(same_image(a, b)) << "the default camera" << r.describe();
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << "nothing to warn of" << r.describe();

    // A camera and a point light given in the file's units, UTM included.
    auto b_ = flange_bounds();
    glm::dvec3 centre(0.5 * (b_[0] + b_[1]), 0.5 * (b_[2] + b_[3]), 0.5 * (b_[4] + b_[5])), eye = centre + glm::dvec3(0.06, 0.04, 0.09);
    auto camera = [&](glm::dvec3 o) {
        return triple(eye.x + o.x, eye.y + o.y, eye.z + o.z) + ":" + triple(centre.x + o.x, centre.y + o.y, centre.z + o.z) + ":0,1,0:30";
    };
    auto light = [&](glm::dvec3 o) { return "point:" + triple(eye.x + o.x, eye.y + o.y + 0.05, eye.z + o.z); };
    ASSERT_TRUE(render_raw(home, 48, 40, {"--field", "T", "--camera", camera({}), "--shading", "phong", "--light", light({})}, dir, "home_lit", a));
    ASSERT_TRUE(render_raw(far, 48, 40, {"--field", "T", "--camera", camera(utm), "--shading", "phong", "--light", light(utm)}, dir,
                           "far_lit", b, &r));
    EXPECT_TRUE(same_image(a, b)) << "a camera and a point light in UTM coordinates" << r.describe();
}

TEST(render_cli_Offsets, AFieldOnALargeOffsetRendersAsWithoutIt) {
    // Absolute pressure near 1e5 varying by hundredths: a float holds 1e5 to 0.008 only.
    TempDir dir;
    const std::string plain = flange_moved(dir, "plain.vtu", glm::dvec3(0.0), 0.0, 1.0);
    const std::string offset = flange_moved(dir, "offset.vtu", glm::dvec3(0.0), 1e5, 1.0);
    Image a, b;
    ASSERT_TRUE(render_raw(plain, 48, 40, {"--field", "q", "--tf-range", "0.005,0.015"}, dir, "plain", a));
    RunResult r;
    ASSERT_TRUE(render_raw(offset, 48, 40, {"--field", "q", "--tf-range", "100000.005,100000.015"}, dir, "offset", b, &r));
    EXPECT_TRUE(same_image(a, b)) << r.describe();
    // And a session's transfer function over the same range, read from ParaView's JSON.
    write_text(dir / "tf.json", R"([{"RGBPoints":[100000.005,0,0,1, 100000.015,1,0,0],"Points":[100000.005,0,0.5,0, 100000.015,0.8,0.5,0]}])");
    write_text(dir / "tf0.json", R"([{"RGBPoints":[0.005,0,0,1, 0.015,1,0,0],"Points":[0.005,0,0.5,0, 0.015,0.8,0.5,0]}])");
    ASSERT_TRUE(render_raw(plain, 48, 40, {"--field", "q", "--tf", dir / "tf0.json"}, dir, "plain_tf", a));
    ASSERT_TRUE(render_raw(offset, 48, 40, {"--field", "q", "--tf", dir / "tf.json"}, dir, "offset_tf", b, &r));
    EXPECT_TRUE(same_image(a, b)) << "--tf over 100000.005 to 100000.015" << r.describe();
}

TEST(render_cli_Offsets, FieldsAndRangesBeyondAFloatsSpanRender) {
    // q spans [-1.8e38, 1.8e38]: its span, 3.6e38, is past the largest float.
    TempDir dir;
    const std::string plain = flange_moved(dir, "plain.vtu", glm::dvec3(0.0), 0.0, 1.0);
    const std::string wide = flange_moved(dir, "wide.vtu", glm::dvec3(0.0), -1.8e38, 1.8e38 / 0.01);
    Image a, b;
    ASSERT_TRUE(render_raw(plain, 48, 40, {"--field", "q"}, dir, "plain", a));
    RunResult r;
    ASSERT_TRUE(render_raw(wide, 48, 40, {"--field", "q"}, dir, "wide", b, &r));
    EXPECT_TRUE(same_image(a, b)) << "the field's own range" << r.describe();
    // A table over +-3e38 maps 0.01 -+ 0.01 * 3 / 1.8 of the plain field.
    ASSERT_TRUE(render_raw(plain, 48, 40, {"--field", "q", "--tf-range", "-0.00666666666666667,0.0266666666666667"}, dir, "plain3", a));
    ASSERT_TRUE(render_raw(wide, 48, 40, {"--field", "q", "--tf-range", "-3e38,3e38"}, dir, "wide3", b, &r));
    EXPECT_TRUE(same_image(a, b)) << "--tf-range -3e38,3e38" << r.describe();
    EXPECT_TRUE(refuses(run({"render", plain, "--tf-range", "-1e39,1", "-q"}), "--tf-range"));
}

TEST(render_cli_Offsets, ASeriesWhosePointsMoveIsRefusedNotDrawnOnTheFirstStep) {
    TempDir dir;
    flange_moved(dir, "s_0.vtu", glm::dvec3(0.0), 0.0, 1.0);
    flange_moved(dir, "s_1.vtu", glm::dvec3(0.001, 0.0, 0.0), 0.0, 1.0);
    write_text(dir / "s.pvd", R"(<VTKFile type="Collection" version="0.1"><Collection>
<DataSet timestep="0" file="s_0.vtu"/><DataSet timestep="1" file="s_1.vtu"/></Collection></VTKFile>
)");
    for (int ranks : {1, 3}) {
        SCOPED_TRACE(std::to_string(ranks) + " ranks");
        RunResult r = ranks == 1 ? run({"render", dir / "s.pvd", "--out", dir / "x.png", "-q"})
                                 : run_mpi(ranks, {"render", dir / "s.pvd", "--out", dir / "x.png", "-q"});
        EXPECT_TRUE(exits_with(r, 1));
        EXPECT_TRUE(err_has(r, "timestep 1 (s_1.vtu)")) << "names the step and its file";
        EXPECT_TRUE(err_has(r, "moves the points")) << r.describe();
        EXPECT_FALSE(fs::exists(dir / "x.png"));
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Bad options, 8. unwritable outputs

TEST(render_cli_BadInput, BadOptionsNameTheOption) {
    TempDir dir;
    const std::vector<std::pair<std::string, std::string>> bad{
        {"--size", "0x10"},           {"--size", "abc"},          {"--size", "100000x10"},      {"--size", "10x"},
        {"--fragments", "fixed:0:drop"}, {"--fragments", "fixed:4:keep"}, {"--fragments", "whatever"},
        {"--fragments", "fixed:2000:drop"}, {"--background", "1,2"}, {"--tf-range", "400,300"}, {"--tf-range", "1"},
        {"--timestep", "-1"},         {"--partition", "0"},       {"--shading", "gouraud"}};
    for (const auto& [option, value] : bad) {
        SCOPED_TRACE(option + " " + value);
        RunResult r = run({"render", flange, option, value, "--out-raw", dir / "x.raw", "-q"});
        EXPECT_TRUE(refuses(r, option));
        EXPECT_FALSE(fs::exists(dir / "x.raw")) << "a raw image was written" << r.describe();
    }
    RunResult r = run({"render", flange, "--size", "16x16", "--field", "nope", "--out-raw", dir / "x.raw", "-q"});
    EXPECT_TRUE(rejects(r, "'nope'"));
    EXPECT_TRUE(err_has(r, "flange.pvd"));
    EXPECT_TRUE(err_has(r, "fields: T")) << "the message should list the fields";
    EXPECT_TRUE(refuses(run({"render", flange, "--no-such-option"}), "--no-such-option"));
    EXPECT_TRUE(refuses(run({"render"}), "FILE"));
}

// --dt and --unit-distance that are not positive are silently replaced by their defaults (exit 0),
// and a --background outside [0, 1] is accepted (a product bug at the time of writing).
TEST(render_cli_BadInput, NonPositiveSpacingAndOutOfRangeBackground) {
    TempDir dir;
    for (const auto& [option, value] : std::vector<std::pair<std::string, std::string>>{
             {"--dt", "0"}, {"--dt", "-1"}, {"--dt", "nan"}, {"--unit-distance", "0"}, {"--unit-distance", "-1"},
             // Numbers a float cannot hold: 0 and infinity where they are used.
             {"--dt", "1e-50"}, {"--dt", "1e300"}, {"--unit-distance", "1e-50"}, {"--unit-distance", "1e300"},
             {"--background", "2,0,0"}, {"--background", "nan,0,0"}}) {
        SCOPED_TRACE(option + " " + value);
        EXPECT_TRUE(refuses(run({"render", flange, "--size", "16x16", option, value, "--out-raw", dir / "x.raw", "-q"}), option));
    }
}

// render of the flange at size to DIR/NAME.raw with more options; a lit frame's first compile of
// the lit marcher takes a minute or more on lavapipe.
RunResult render_lit(const TempDir& dir, const std::string& name, const std::string& size, const std::vector<std::string>& more) {
    std::vector<std::string> args{"render", flange, "--size", size, "--out-raw", dir / (name + ".raw"), "-q"};
    args.insert(args.end(), more.begin(), more.end());
    return run(args, 600);
}

TEST(render_cli_Shading, PhongLightsTheFrameAndItsSettingsAreChecked) {
    TempDir dir;
    auto render = [&](const std::string& name, const std::vector<std::string>& more) { return render_lit(dir, name, "32x32", more); };
    ASSERT_TRUE(exits_with(render("plain", {}), 0));
    ASSERT_TRUE(exits_with(render("lit", {"--shading", "phong"}), 0));
    ASSERT_TRUE(exits_with(render("dim", {"--shading", "phong", "--phong", "0.1,0.3,0,1", "--light", "0,1,0"}), 0));
    Image plain, lit, dim;
    ASSERT_TRUE(load_raw(dir / "plain.raw", 32, 32, plain));
    ASSERT_TRUE(load_raw(dir / "lit.raw", 32, 32, lit));  // lit colours stay premultiplied, at most alpha
    ASSERT_TRUE(load_raw(dir / "dim.raw", 32, 32, dim));
    double plain_sum = 0, lit_sum = 0, dim_sum = 0;
    for (size_t i = 0; i < plain.rgba.size(); ++i) {
        if (i % 4 == 3) {
            EXPECT_NEAR(plain.rgba[i], lit.rgba[i], 1e-5) << "lighting changes colours, not opacity: float " << i;
            continue;
        }
        plain_sum += plain.rgba[i];
        lit_sum += lit.rgba[i];
        dim_sum += dim.rgba[i];
    }
    EXPECT_GT(std::abs(lit_sum - plain_sum), 0.01 * plain_sum) << "--shading phong changed nothing";
    EXPECT_LT(dim_sum, 0.5 * plain_sum) << "weights of at most 0.4 in all must darken the frame";
    for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
             {"--shading", "phong", "--phong", "2,0,0,1"},
             {"--shading", "phong", "--phong", "0.3,0.7,0.2,5000"},
             {"--shading", "phong", "--phong", "0.3,0.7"},
             {"--shading", "phong", "--light", "0,0,0"},
             {"--shading", "phong", "--light", "up"}}) {
        SCOPED_TRACE(bad[2] + " " + bad[3]);
        EXPECT_TRUE(refuses(render("bad", bad), bad[2]));
    }
    EXPECT_TRUE(refuses(render("bad", {"--phong", "0.1,0.3,0,1"}), "only with --shading phong"));
    EXPECT_FALSE(fs::exists(dir / "bad.raw"));
}

TEST(render_cli_Shading, ShadowsAndOcclusionDarkenTheFrameAndTheirSettingsAreChecked) {
    TempDir dir;
    auto render = [&](const std::string& name, const std::vector<std::string>& more) { return render_lit(dir, name, "24x24", more); };
    ASSERT_TRUE(exits_with(render("plain", {}), 0));
    ASSERT_TRUE(exits_with(render("sun", {"--shadows", "--light", "1,2,0.5"}), 0));
    // The flange's centre: a point light inside the volume.
    ASSERT_TRUE(exits_with(render("lamp", {"--shadows", "--light", "point:0,-0.0025,-0.01075"}), 0));
    ASSERT_TRUE(exits_with(render("ao", {"--ao", "4", "--ao-radius", "0.02"}), 0));
    ASSERT_TRUE(exits_with(render("sun4", {"--shadows", "--light", "1,2,0.5", "--shadow-step", "4"}), 0));
    Image plain, sun, lamp, ao, sun4;
    ASSERT_TRUE(load_raw(dir / "plain.raw", 24, 24, plain));
    ASSERT_TRUE(load_raw(dir / "sun.raw", 24, 24, sun));
    ASSERT_TRUE(load_raw(dir / "sun4.raw", 24, 24, sun4));
    ASSERT_TRUE(load_raw(dir / "lamp.raw", 24, 24, lamp));
    ASSERT_TRUE(load_raw(dir / "ao.raw", 24, 24, ao));
    double plain_sum = 0, sun_sum = 0, lamp_sum = 0, ao_sum = 0, apart = 0, coarse_apart = 0, coarse_bias = 0;
    for (size_t i = 0; i < plain.rgba.size(); ++i) {
        if (i % 4 == 3) {
            EXPECT_NEAR(plain.rgba[i], sun.rgba[i], 1e-4) << "shadows change colours, not opacity: float " << i;
            EXPECT_NEAR(plain.rgba[i], ao.rgba[i], 1e-4) << "occlusion changes colours, not opacity: float " << i;
            continue;
        }
        EXPECT_LE(sun.rgba[i], plain.rgba[i] + 1e-4) << "a shadow only takes light away: float " << i;
        EXPECT_LE(ao.rgba[i], plain.rgba[i] + 1e-4) << "occlusion only takes light away: float " << i;
        plain_sum += plain.rgba[i];
        sun_sum += sun.rgba[i];
        lamp_sum += lamp.rgba[i];
        ao_sum += ao.rgba[i];
        apart += std::abs(sun.rgba[i] - lamp.rgba[i]);
        coarse_apart += std::abs(sun.rgba[i] - sun4.rgba[i]);
        coarse_bias += sun4.rgba[i] - sun.rgba[i];
    }
    EXPECT_LT(sun_sum, 0.95 * plain_sum) << "--shadows darkened nothing";
    EXPECT_LT(ao_sum, 0.95 * plain_sum) << "--ao darkened nothing";
    EXPECT_LT(lamp_sum, 0.95 * plain_sum) << "a light inside the volume is dimmed by what lies around it";
    EXPECT_GT(apart, 0.01 * plain_sum) << "the point light casts the same shadows as the directional one";
    EXPECT_GT(coarse_apart, 0.0) << "--shadow-step 4 samples the shadow rays as --shadow-step 1 does";
    EXPECT_LT(coarse_apart, 0.04 * sun_sum) << "--shadow-step 4 casts other shadows, not coarser ones";
    // Coarse samples of a varying field let a little more light through on the whole (the mean of
    // exp(-x) over noisy optical depths x is above exp(-mean x)): 2% here. Samples a half spacing
    // off the middle of their stretches made it 6%.
    EXPECT_LT(std::abs(coarse_bias), 0.04 * sun_sum) << "--shadow-step 4 lets more or less light through on the whole";
    for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
             {"--shadows", "--light", "1,2"},
             {"--shadows", "--light", "point:1,2"},
             {"--shadows", "--light", "point:a,b,c"},
             {"--shadows", "--light", "0,0,0"}}) {
        SCOPED_TRACE(bad[1] + " " + bad[2]);
        EXPECT_TRUE(refuses(render("bad", bad), "--light"));
    }
    EXPECT_TRUE(refuses(render("bad", {"--light", "1,1,1"}), "only with --shading phong or --shadows"));
    EXPECT_TRUE(refuses(render("bad", {"--ao", "65"}), "--ao: expected 0 to 64 rays"));
    EXPECT_TRUE(refuses(render("bad", {"--ao", "4", "--ao-radius", "0"}), "--ao-radius: must be a positive number"));
    EXPECT_TRUE(refuses(render("bad", {"--ao-radius", "0.02"}), "give --ao N too"));
    for (const char* step : {"0.5", "65", "nan"})
        EXPECT_TRUE(refuses(render("bad", {"--shadows", "--shadow-step", step}), "--shadow-step: expected 1 to 64 sample spacings")) << step;
    EXPECT_TRUE(refuses(render("bad", {"--shadow-step", "2"}), "give --shadows or --ao N too"));
    EXPECT_TRUE(refuses(render("bad", {"--shadows", "--sampler", "point-query"}), "the point-query sampler does not light samples"));
    EXPECT_FALSE(fs::exists(dir / "bad.raw"));
}

TEST(render_cli_BadInput, ADtTooFineForTheMeshNamesTheSmallest) {
    // 1e-9 on the 0.15-unit flange: 10^8 samples a ray, a frame of days. Refused after loading,
    // within seconds, at one rank and at three.
    TempDir dir;
    for (int ranks : {1, 3}) {
        std::vector<std::string> args{"render", flange, "--size", "16x16", "--dt", "1e-9", "--out-raw", dir / "x.raw", "-q"};
        RunResult r = ranks > 1 ? run_mpi(ranks, args, 60) : run(args, 60);
        EXPECT_TRUE(rejects(r, "the smallest dt for this mesh and camera is")) << ranks << " ranks";
        EXPECT_FALSE(fs::exists(dir / "x.raw"));
    }
}

// A session's mistakes are named by its file and key, not by the option each stands in for;
// a dt too fine for the flange is found only after loading.
TEST(render_cli_Session, ErrorsNameTheFileAndTheKeyNotTheOption) {
    TempDir dir;
    const json good = flange_session();
    const std::string path = dir / "s.json";
    for (const auto& [key, value, what] : std::vector<std::tuple<std::string, json, std::string>>{
             {"camera", {{"eye", {0, 0, 1}}, {"look_at", {0, 0, 1}}, {"up", {0, 1, 0}}, {"fovy_deg", 30}}, "\"camera\": the eye"},
             {"background", {2, 0, 0}, "\"background\": each of r, g, b"},
             {"dt", 1e-40, "\"dt\": must be a positive number"},
             {"dt", 1e-9, "\"dt\" 1e-09 would take more than"}}) {
        SCOPED_TRACE(key + " " + value.dump());
        json s = good;
        s[key] = value;
        std::ofstream(path) << s.dump(2);
        RunResult r = run({"render", flange, "--session", path, "--out-raw", dir / "x.raw", "-q"}, 60);
        EXPECT_TRUE(rejects(r, path + ": " + what));
        EXPECT_EQ(r.err.find("--"), std::string::npos) << r.describe();
    }
}

TEST(render_cli_BadInput, AFifoIsRefusedNotWaitedOn) {
    TempDir dir;
    const std::string fifo = dir / "mesh.vtu";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    RunResult r = run({"render", fifo, "--size", "16x16", "--out-raw", dir / "x.raw", "-q"}, 30);
    EXPECT_TRUE(rejects(r, fifo + ": not a regular file"));
    r = run({"render", flange, "--size", "16x16", "--tf", dir.path.string(), "--out-raw", dir / "x.raw", "-q"}, 30);
    EXPECT_TRUE(rejects(r, dir.path.string() + ": not a regular file"));
}

TEST(render_cli_BadInput, OutputsAreCheckedBeforeLoading) {
    TempDir dir;
    // The output's folder is checked first: the error names it, not the mesh that is not there.
    RunResult r = run({"render", dir / "not_there.vtu", "--out", "/nonexistent/dir/x.png", "-q"});
    EXPECT_TRUE(rejects(r, "/nonexistent/dir"));
    // A device is no place for an output: writes to /dev/full fail, and a rename would replace it.
    for (const std::string option : {"--out", "--out-raw", "--stats"}) {
        SCOPED_TRACE(option);
        EXPECT_TRUE(rejects(run({"render", flange, "--size", "16x16", option, "/dev/full", "-q"}), "/dev/full: not a regular file"));
    }
}

TEST(render_cli_BadInput, AHeatmapFolderThatIsAFileIsRefusedBeforeAnythingIsWritten) {
    // It failed only after --out and --out-raw had been written. Neither may be left, nor any
    // temporary; a run that fails later removes what it staged (test_output_files).
    TempDir dir;
    write_text(dir / "taken", "a file");
    RunResult r = run({"render", flange, "--size", "16x16", "--out", dir / "a.png", "--out-raw", dir / "a.raw", "--heatmap",
                       dir / "taken", "-q"});
    EXPECT_TRUE(rejects(r, "taken: not a folder"));
    EXPECT_EQ(names(dir), std::vector<std::string>{"taken"}) << "outputs or temporaries left behind" << r.describe();
}

TEST(render_cli_Outputs, ALinkStaysALinkAndItsTargetGetsTheBytes) {
    TempDir dir;
    fs::create_directory(dir / "real");
    fs::create_symlink(dir / "real/a.png", dir / "a.png");
    fs::create_symlink("/dev/stdout", dir / "stdout.json");
    RunResult r = run({"render", flange, "--size", "16x16", "--out", dir / "a.png", "--stats", dir / "stdout.json", "-q"});
    ASSERT_TRUE(exits_with(r, 0));
    EXPECT_TRUE(fs::is_symlink(dir / "a.png") && fs::is_symlink(dir / "stdout.json")) << "a link replaced by a file";
    EXPECT_EQ(slurp(dir / "real/a.png").substr(0, 4), "\x89PNG") << "the link's target";
    EXPECT_TRUE(json::accept(r.out)) << "--stats through /dev/stdout: '" << r.out << "'";
}

TEST(render_cli_Outputs, AFullDiskBehindALinkLeavesNoOutput) {
    TempDir dir;
    fs::create_symlink("/dev/full", dir / "full.json");
    RunResult r = run({"render", flange, "--size", "16x16", "--out", dir / "a.png", "--stats", dir / "full.json", "-q"});
    EXPECT_TRUE(rejects(r, dir / "full.json" + ": cannot write the statistics: the disk is full"));
    EXPECT_EQ(names(dir), std::vector<std::string>{"full.json"}) << "the PNG or a temporary left behind" << r.describe();
    EXPECT_TRUE(fs::is_symlink(dir / "full.json"));
}

TEST(render_cli_Outputs, TwoOutputsNamingOneFileAreRefusedBeforeRendering) {
    TempDir dir;
    const std::string a = dir / "a.png";
    for (const std::string option : {"--out-raw", "--stats", "--error-heatmap"}) {
        RunResult r = run({"render", flange, "--size", "16x16", "--out", a, option, a, "-q"});
        EXPECT_TRUE(rejects(r, "--out " + a + " and " + option + " " + a + " name the same file"));
    }
    fs::create_directory(dir / "heat");
    const std::string all = dir / "heat/fragments_all.png", frame = dir / "o_1.png";
    EXPECT_TRUE(rejects(run({"render", flange, "--size", "16x16", "--heatmap", dir / "heat", "--stats", all, "-q"}),
                        "--stats " + all + " and --heatmap " + all + " name the same file"));
    EXPECT_TRUE(rejects(run({"render", flange, "--size", "16x16", "--orbit", "2", "--out", dir / "o_%d.png", "--stats", frame, "-q"}),
                        "--out " + frame + " and --stats " + frame + " name the same file"));
    EXPECT_EQ(names(dir), std::vector<std::string>{"heat"}) << "an output left behind";
    EXPECT_TRUE(fs::is_empty(dir / "heat"));
}

TEST(render_cli_Outputs, EveryFramesPathIsCheckedBeforeRendering) {
    TempDir dir;
    fs::create_directory(dir / "f_1.png");  // where frame 1 would go
    for (const auto& frames : {std::vector<std::string>{"--orbit", "2"}, {"--timesteps", "0:1"}}) {
        SCOPED_TRACE(frames[0]);
        RunResult r = run({"render", flange, "--size", "16x16", frames[0], frames[1], "--out", dir / "f_%d.png", "-q"});
        EXPECT_TRUE(rejects(r, dir / "f_1.png" + ": not a regular file"));
        EXPECT_EQ(names(dir), std::vector<std::string>{"f_1.png"}) << "frame 0 left behind" << r.describe();
    }
    fs::create_directory(dir / "0");
    RunResult r = run({"render", flange, "--size", "16x16", "--orbit", "2", "--out", dir / "%d/f.png", "-q"});
    EXPECT_TRUE(rejects(r, "the folder " + dir / "1" + " does not exist"));
    EXPECT_TRUE(fs::is_empty(dir / "0")) << "frame 0 left behind" << r.describe();
}

TEST(render_cli_Outputs, ANameTooLongIsSaidBeforeLoading) {
    TempDir dir;
    RunResult r = run({"render", dir / "not_there.vtu", "--out", dir / (std::string(300, 'x') + ".png"), "-q"});
    EXPECT_TRUE(rejects(r, "too long"));
    EXPECT_FALSE(err_has(r, "disk"));
}

TEST(render_cli_BadInput, AFrameTooLargeForTheDeviceSaysWhatToDo) {
    // 16384^2 pixels of 1024 fragments: 5 TiB of lists, which failed deep in the driver.
    TempDir dir;
    RunResult r = run({"render", flange, "--size", "16384x16384", "--fragments", "fixed:1024:drop", "--out-raw", dir / "x.raw", "-q"}, 120);
    EXPECT_TRUE(exits_with(r, 2));
    EXPECT_TRUE(err_has(r, "--fragments two-pass"));
    EXPECT_FALSE(fs::exists(dir / "x.raw"));
}

TEST(render_cli_BadInput, AFrameWhoseListsTheDeviceCannotAllocateIsRefusedBeforeAllocating) {
    // 8192^2 with the default fixed:8:merge lists: 10 GiB in one buffer, which vkCreateBuffer
    // refused with a bare ErrorOutOfDeviceMemory. The estimate comes first and names the frame.
    TempDir dir;
    RunResult r = run({"render", flange, "--size", "8192x8192", "--out-raw", dir / "x.raw", "-q"}, 120);
    EXPECT_TRUE(exits_with(r, 2));
    EXPECT_TRUE(err_has(r, "a 8192x8192 frame with --fragments fixed:8:merge needs a buffer of 10240 MiB"));
    EXPECT_TRUE(err_has(r, "a smaller --size, or --fragments two-pass"));
    EXPECT_FALSE(fs::exists(dir / "x.raw"));
}

TEST(render_cli_Traversal, AutoTakesComputeOnACpuDeviceAndEveryTraversalGivesItsImage) {
    // lavapipe runs ray queries in software, several times slower than the BVH searched in the
    // compute shader: auto takes compute there (the GPUs' choices: test_device_choice).
    // SHELLMARCH_NO_RAY_QUERY=1 makes lavapipe look like a device with ray-tracing pipelines but
    // no ray queries (an A100's, say); SHELLMARCH_NO_RAY_TRACING=1 like one without ray tracing.
    TempDir dir;
    auto render = [&](const std::string& name, const std::vector<std::string>& more) {
        std::vector<std::string> args{"render", flange, "--size", "48x48", "--out-raw", dir / (name + ".raw"), "--stats",
                                      dir / (name + ".json"), "-q"};
        args.insert(args.end(), more.begin(), more.end());
        return run(args);
    };
    ASSERT_TRUE(exits_with(render("auto", {}), 0));
    ASSERT_TRUE(exits_with(render("ray_query", {"--traversal", "ray-query"}), 0));
    ASSERT_TRUE(exits_with(render("pipeline", {"--traversal", "pipeline"}), 0));
    const nlohmann::json stats = nlohmann::json::parse(slurp(dir / "auto.json"));
    EXPECT_EQ(stats["traversal"], "compute") << "lavapipe is a CPU device";
    EXPECT_EQ(stats["ranks"][0]["traversal"], "compute") << stats.dump(2);
    EXPECT_EQ(nlohmann::json::parse(slurp(dir / "ray_query.json"))["traversal"], "ray-query");
    EXPECT_EQ(nlohmann::json::parse(slurp(dir / "pipeline.json"))["traversal"], "pipeline");
    EXPECT_EQ(slurp(dir / "ray_query.raw"), slurp(dir / "auto.raw")) << "the traversals give the flange the same image";
    EXPECT_EQ(slurp(dir / "pipeline.raw"), slurp(dir / "auto.raw")) << "the traversals give the flange the same image";
    setenv("SHELLMARCH_NO_RAY_QUERY", "1", 1);
    RunResult refused = render("refused", {"--traversal", "ray-query"});
    unsetenv("SHELLMARCH_NO_RAY_QUERY");
    setenv("SHELLMARCH_NO_RAY_TRACING", "1", 1);
    RunResult no_pipeline = render("no_pipeline", {"--traversal", "pipeline"});
    unsetenv("SHELLMARCH_NO_RAY_TRACING");
    RunResult told = run({"render", flange, "--size", "16x16"});
    EXPECT_TRUE(exits_with(refused, 2));
    EXPECT_TRUE(err_has(refused, "has no ray queries"));
    EXPECT_TRUE(err_has(refused, "use --traversal pipeline or --traversal compute"));
    EXPECT_FALSE(fs::exists(dir / "refused.raw"));
    EXPECT_TRUE(exits_with(no_pipeline, 2));
    EXPECT_TRUE(err_has(no_pipeline, "has no ray-tracing pipelines"));
    EXPECT_TRUE(err_has(told, "on llvmpipe")) << "the device is named";
    EXPECT_TRUE(err_has(told, "shell traversal compute")) << "the choice is printed";
    RunResult unknown = run({"render", flange, "--traversal", "rtx"});
    EXPECT_TRUE(exits_with(unknown, 1));
    EXPECT_TRUE(err_has(unknown, "--traversal: rtx not in {auto,ray-query,pipeline,compute}"));
}

TEST(render_cli_Device, TheDeviceIsChosenByIndexOrNameAndOneThatIsNotThereIsRefusedWithTheList) {
    TempDir dir;
    RunResult by_index = run({"render", flange, "--size", "16x16", "--device", "0", "--stats", dir / "index.json"});
    ASSERT_TRUE(exits_with(by_index, 0));
    const nlohmann::json stats = nlohmann::json::parse(slurp(dir / "index.json"));
    EXPECT_NE(stats["ranks"][0]["device"].get<std::string>().find("llvmpipe"), std::string::npos) << stats.dump(2);
    EXPECT_TRUE(exits_with(run({"render", flange, "--size", "16x16", "--device", "LLVMpipe", "-q"}), 0)) << "any part of the name, any case";
    for (const auto& [how, result] : std::vector<std::pair<std::string, RunResult>>{
             {"--device 7", run({"render", flange, "--size", "16x16", "--device", "7", "--out-raw", dir / "x.raw", "-q"})},
             {"--device nosuch", run({"render", flange, "--size", "16x16", "--device", "nosuch", "--out-raw", dir / "x.raw", "-q"})}}) {
        SCOPED_TRACE(how);
        EXPECT_TRUE(exits_with(result, 2));
        EXPECT_TRUE(err_has(result, "the devices here are:"));
        EXPECT_TRUE(err_has(result, "0: llvmpipe")) << "the list names each device";
        EXPECT_TRUE(err_has(result, "traversals ray-query, pipeline, compute"));
    }
    RunResult before_loading = run({"render", dir / "not_there.vtu", "--device", "7", "-q"});
    EXPECT_TRUE(exits_with(before_loading, 2)) << "the device is refused before the mesh is read";
    EXPECT_TRUE(err_has(before_loading, "device 7 is not there"));
    setenv("SHELLMARCH_DEVICE", "nosuch", 1);
    RunResult from_env = run({"render", flange, "--size", "16x16", "--out-raw", dir / "x.raw", "-q"});
    RunResult flag_wins = run({"render", flange, "--size", "16x16", "--device", "0", "-q"});
    unsetenv("SHELLMARCH_DEVICE");
    EXPECT_TRUE(exits_with(from_env, 2));
    EXPECT_TRUE(err_has(from_env, "no device that can render is named like 'nosuch'"));
    EXPECT_TRUE(exits_with(flag_wins, 0)) << "--device overrides SHELLMARCH_DEVICE";
    EXPECT_FALSE(fs::exists(dir / "x.raw"));
}

TEST(render_cli_Device, NoVulkanDriverIsSaidInWordsBeforeTheMeshIsRead) {
    setenv("VK_ICD_FILENAMES", "/nonexistent/icd.json", 1);
    RunResult r = run({"render", flange, "--size", "16x16", "-q"});
    unsetenv("VK_ICD_FILENAMES");
    EXPECT_TRUE(exits_with(r, 2));
    EXPECT_TRUE(err_has(r, "no Vulkan driver found"));
    EXPECT_FALSE(err_has(r, "vkCreateInstance")) << "not the raw call";
}

TEST(render_cli_Device, InfoListsTheDevicesAndTheOneThisRankTakes) {
    RunResult text = run({"info", "--devices"});
    ASSERT_TRUE(exits_with(text, 0));
    EXPECT_NE(text.out.find("0: llvmpipe"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("(CPU, "), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("rank 0 ("), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("takes device 0, llvmpipe"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("--traversal auto is compute there"), std::string::npos) << text.out;
    RunResult j = run({"info", "--devices", "--json"});
    ASSERT_TRUE(exits_with(j, 0));
    const nlohmann::json list = nlohmann::json::parse(j.out);
    EXPECT_EQ(list["devices"][0]["type"], "CPU") << j.out;
    EXPECT_EQ(list["ranks"][0]["device"], 0) << j.out;
    RunResult refused = run({"info", "--devices", "--device", "9"});
    EXPECT_TRUE(exits_with(refused, 2));
    EXPECT_TRUE(err_has(refused, "device 9 is not there"));
    EXPECT_TRUE(exits_with(run({"info"}), 1)) << "info takes a FILE or --devices";
}

TEST(render_cli_BadInput, MissingFile) {
    TempDir dir;
    const std::string file = dir / "not_there.vtu";
    RunResult r = run({"render", file, "--size", "16x16", "--out-raw", dir / "x.raw", "-q"});
    EXPECT_TRUE(rejects(r, "not_there.vtu"));
}

TEST(render_cli_BadInput, UnwritableOutputsNameThePath) {
    for (const auto& [option, path] : std::vector<std::pair<std::string, std::string>>{
             {"--out", "/nonexistent/dir/x.png"}, {"--out-raw", "/nonexistent/dir/x.raw"}, {"--stats", "/nonexistent/dir/x.json"}}) {
        SCOPED_TRACE(option + " " + path);
        RunResult r = run({"render", flange, "--size", "16x16", option, path, "-q"});
        EXPECT_TRUE(rejects(r, path));
    }
}

}  // namespace
