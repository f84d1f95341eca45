// `mpirun -np N shellmarch render` at 1 to 4 ranks: the N-rank image equals the one-process
// image on partitioned meshes whose clusters interlock, from outside and from inside the mesh;
// the single-fragment compositor is visibly wrong where the deep one matches the VTK oracle; a
// rank that fails ends the job with its rank and the cause, and nothing hangs.
#include "tests/app/run_binary.h"
#include "tests/gpu/render_check.h"

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <regex>

using namespace app_test;
using namespace render_check;

namespace {

struct Case {
    std::string name, path, field;
    std::vector<std::string> load_args;  // how the CLI makes the clusters
    LoadOptions load;                    // the same, for loading it here
    int timestep = 0;
};

std::vector<Case> cases() {
    LoadOptions metis;
    metis.partition = 8;
    return {{"flange_p4", shared + "/flange/partitioned/flange_p4.pvd", "T", {}, {}, 30},
            {"bluntfin_metis8", shared + "/bluntfin_tet.vtu", "Density", {"--partition", "8"}, metis, 0}};
}

std::string triple(glm::vec3 v) {
    char s[128];
    std::snprintf(s, sizeof s, "%.9g,%.9g,%.9g", v.x, v.y, v.z);
    return s;
}

std::string camera_arg(const CameraPose& v) {
    char fovy[32];
    std::snprintf(fovy, sizeof fovy, "%.9g", v.fovy_deg);
    return triple(v.eye) + ":" + triple(v.look) + ":" + triple(v.up) + ":" + fovy;
}

std::string number(float x) {
    char s[32];
    std::snprintf(s, sizeof s, "%.9g", x);
    return s;
}

// The centroid of the cell nearest the centre of the bounds: a point inside the mesh.
glm::dvec3 inside_point(const Scene& scene) {
    glm::vec3 centre(0.5 * (scene.lo + scene.hi) - scene.origin), best(0.0f);
    float nearest = INFINITY;
    for (const Cluster& c : scene.clusters)
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
            for (uint e = 0; e < c.cell_count(t); ++e) {
                glm::vec3 sum(0.0f);
                for (uint k = 0; k < SM_VERTEX_COUNT[t]; ++k) sum += c.points[c.cells[t][e * SM_VERTEX_COUNT[t] + k]];
                glm::vec3 p = sum / float(SM_VERTEX_COUNT[t]);
                if (glm::length(p - centre) < nearest) {
                    nearest = glm::length(p - centre);
                    best = p;
                }
            }
    return scene.origin + glm::dvec3(best);
}

struct Frame {
    std::string name;
    FrameSettings settings;
};

// Two views from outside and one from inside, each with its dt and unit distance.
std::vector<Frame> frames(const Loaded& l, uint size) {
    std::vector<Frame> f = {{"outside", settings_for(l.scene, l.field, size)},
                            {"outside, from below", settings_for(l.scene, l.field, size, {-0.4f, 0.7f, -1.0f})}};
    FrameSettings in = settings_for(l.scene, l.field, size);
    in.view.eye = inside_point(l.scene);
    in.view.look = in.view.eye + glm::dvec3(1.0, 0.3, 0.2);
    in.view.up = {0.0f, 0.0f, 1.0f};
    in.view.fovy_deg = 90.0f;
    f.push_back({"inside", in});
    return f;
}

std::vector<std::string> render_args(const Case& c, const FrameSettings& s, const std::string& raw) {
    std::vector<std::string> a{"render", c.path, "--field", c.field, "--timestep", std::to_string(c.timestep),
                               "--size", std::to_string(s.width) + "x" + std::to_string(s.height),
                               "--camera", camera_arg(s.view), "--dt", number(s.dt), "--unit-distance", number(s.unit_distance),
                               "--fragments", "two-pass", "--out-raw", raw, "-q"};
    a.insert(a.end(), c.load_args.begin(), c.load_args.end());
    return a;
}

Loaded load_case(const Case& c) { return load(c.path, c.field, c.load, size_t(c.timestep)); }

RunResult render_mpi(int ranks, const Case& c, const FrameSettings& s, const std::string& raw,
                     const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = render_args(c, s, raw);
    args.insert(args.end(), extra.begin(), extra.end());
    return run_mpi(ranks, args);
}

// An RGB PNG of the frame's size, or nothing.
std::vector<unsigned char> read_png(const std::string& path, const FrameSettings& s) {
    int w = 0, h = 0, n = 0;
    unsigned char* p = stbi_load(path.c_str(), &w, &h, &n, 3);
    std::vector<unsigned char> v;
    if (p && w == int(s.width) && h == int(s.height)) v.assign(p, p + size_t(w) * h * 3);
    stbi_image_free(p);
    return v;
}

class RankCount : public ::testing::TestWithParam<int> {};

TEST_P(RankCount, ImageEqualsTheOneProcessImage) {
    const int ranks = GetParam();
    for (const Case& c : cases()) {
        Loaded l = load_case(c);
        for (const Frame& f : frames(l, 40)) {
            SCOPED_TRACE(c.name + ", " + f.name + ", " + std::to_string(ranks) + " ranks");
            TempDir dir;
            RunResult one = run(render_args(c, f.settings, dir / "one.raw"));
            ASSERT_TRUE(exits_with(one, 0));
            RunResult many = run_mpi(ranks, render_args(c, f.settings, dir / "many.raw"));
            ASSERT_TRUE(exits_with(many, 0));
            std::vector<glm::vec4> a = read_raw(dir / "one.raw", f.settings), b = read_raw(dir / "many.raw", f.settings);
            ASSERT_FALSE(a.empty() || b.empty()) << "raw images of the wrong size" << many.describe();
            Difference d = compare(a, b);
            EXPECT_GT(d.covered, 0.05) << "the view should see the mesh";
            EXPECT_LE(d.max, 1.0 / 255) << "one process vs " << ranks << " ranks: " << describe(d, a, b, f.settings.width)
                                        << many.describe();
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Mpi, RankCount, ::testing::Values(1, 2, 3, 4), [](const auto& info) {
    return std::to_string(info.param) + "ranks";
});

TEST(MpiTraversal, ThreeRanksWithTheComputeTraversalEqualOneWithRayQueries) {
    for (const Case& c : cases()) {
        Loaded l = load_case(c);
        for (const Frame& f : frames(l, 40)) {
            SCOPED_TRACE(c.name + ", " + f.name);
            TempDir dir;
            std::vector<std::string> one_args = render_args(c, f.settings, dir / "one.raw");
            one_args.insert(one_args.end(), {"--traversal", "ray-query"});
            RunResult one = run(one_args);
            ASSERT_TRUE(exits_with(one, 0));
            RunResult many = render_mpi(3, c, f.settings, dir / "many.raw", {"--traversal", "compute"});
            ASSERT_TRUE(exits_with(many, 0));
            std::vector<glm::vec4> a = read_raw(dir / "one.raw", f.settings), b = read_raw(dir / "many.raw", f.settings);
            ASSERT_FALSE(a.empty() || b.empty()) << "raw images of the wrong size" << many.describe();
            Difference d = compare(a, b);
            EXPECT_GT(d.covered, 0.05) << "the view should see the mesh";
            EXPECT_LE(d.max, 1.0 / 255) << "1 rank, ray-query vs 3 ranks, compute: " << describe(d, a, b, f.settings.width)
                                        << many.describe();
        }
    }
}

TEST(MpiCompositor, SingleFragmentIsVisiblyWrongWhereDeepMatchesTheOracle) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name + ", 4 ranks");
        Loaded l = load_case(c);
        FrameSettings s = settings_for(l.scene, l.field, 48);
        TempDir dir;
        RunResult deep = render_mpi(4, c, s, dir / "deep.raw", {"--error-heatmap", dir / "error.png", "--stats", dir / "stats.json"});
        ASSERT_TRUE(exits_with(deep, 0));
        RunResult single = render_mpi(4, c, s, dir / "single.raw", {"--compositor", "single"});
        ASSERT_TRUE(exits_with(single, 0));
        std::vector<glm::vec4> d = read_raw(dir / "deep.raw", s), f = read_raw(dir / "single.raw", s);
        ASSERT_FALSE(d.empty() || f.empty());

        // The oracle reads the file whole with VTK: every piece, or the piece METIS split.
        std::string oracle_path = c.name == "flange_p4" ? shared + "/flange/partitioned/flange_030.pvtu" : c.path;
        std::vector<glm::vec4> truth = oracle_image(oracle_path, l.field, s);
        Difference against_oracle = compare(truth, d);
        EXPECT_LE(against_oracle.mean, 1.0 / 255) << "deep vs VTK oracle: " << describe(against_oracle, truth, d, s.width);
        EXPECT_LE(against_oracle.p99, 4.0 / 255) << "deep vs VTK oracle: " << describe(against_oracle, truth, d, s.width);
        Difference wrong = compare(d, f);
        EXPECT_GT(wrong.max, 4.0 / 255) << "single-fragment vs deep should differ visibly: " << describe(wrong, d, f, s.width);

        // --error-heatmap measures the same difference.
        nlohmann::json stats = nlohmann::json::parse(slurp(dir / "stats.json"));
        float most = 0.0f;
        for (size_t p = 0; p < d.size(); ++p) most = std::max(most, glm::length(d[p] - f[p]));
        EXPECT_NEAR(stats["error_heatmap"]["max_l2"].get<double>(), most, 1e-5) << stats.dump(2);
        EXPECT_GT(stats["error_heatmap"]["pixels_over_1_255"].get<uint64_t>(), 0u) << stats.dump(2);
        std::vector<unsigned char> png = read_png(dir / "error.png", s);
        ASSERT_FALSE(png.empty()) << "cannot read the error heatmap, or it has the wrong size";
        for (uint p = 0; p < s.width * s.height; ++p) {
            bool same = glm::length(d[p] - f[p]) == 0.0f;
            bool black = png[3 * p] == 0 && png[3 * p + 1] == 0 && png[3 * p + 2] == 0;
            if (same) {
                EXPECT_TRUE(black) << "pixel " << p % s.width << "," << p / s.width << " has no error but is not black";
            }
        }
    }
}

TEST(MpiStats, EveryRankReportsItsShareAndHeatmapsAddUp) {
    const Case c = cases()[0];
    Loaded l = load_case(c);
    FrameSettings s = settings_for(l.scene, l.field, 32);
    TempDir dir;
    RunResult r = render_mpi(3, c, s, dir / "img.raw", {"--stats", dir / "stats.json", "--heatmap", dir / "heat"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json j = nlohmann::json::parse(slurp(dir / "stats.json"));
    ASSERT_EQ(j["ranks"].size(), 3u) << j.dump(2);
    EXPECT_EQ(j["ranks"][0]["clusters"], 0) << "rank 0 displays and renders nothing";
    EXPECT_EQ(j["ranks"][0]["fragments"], 0);
    uint64_t clusters = 0, fragments = 0, cells = 0;
    for (const auto& rank : j["ranks"]) {
        clusters += rank["clusters"].get<uint64_t>();
        fragments += rank["fragments"].get<uint64_t>();
        cells += rank["cells"].get<uint64_t>();
    }
    EXPECT_EQ(clusters, 4u);
    uint64_t scene_cells = 0;
    for (const Cluster& cl : l.scene.clusters) scene_cells += cl.cell_count();
    EXPECT_EQ(cells, scene_cells);
    const auto& frame = j["frames"][0];
    EXPECT_EQ(frame["fragments"].get<uint64_t>(), fragments);
    EXPECT_GT(frame["bytes_exchanged"].get<uint64_t>(), 0u);
    for (const char* phase : {"integrate_ms", "exchange_ms", "composite_ms", "gather_ms", "frame_ms"})
        EXPECT_GE(frame[phase].get<double>(), 0.0) << phase;

    for (const auto& rank : j["ranks"]) EXPECT_EQ(rank["clusters_from_rank0"], 0) << "each piece of flange_p4 is one cluster";

    // Heatmaps: rank 0's is black; where the image is empty, so is the combined one.
    std::vector<glm::vec4> img = read_raw(dir / "img.raw", s);
    ASSERT_FALSE(img.empty());
    auto load_png = [&](const std::string& name) { return read_png(dir / ("heat/" + name), s); };
    std::vector<unsigned char> rank0 = load_png("fragments_rank0.png"), all = load_png("fragments_all.png");
    ASSERT_FALSE(rank0.empty() || all.empty()) << "missing heatmaps" << r.describe();
    for (unsigned char v : rank0) ASSERT_EQ(v, 0);
    for (int rank : {1, 2}) ASSERT_FALSE(load_png("fragments_rank" + std::to_string(rank) + ".png").empty()) << rank;
    for (size_t p = 0; p < img.size(); ++p) {
        bool drawn = all[3 * p] || all[3 * p + 1] || all[3 * p + 2];
        if (img[p].w == 0.0f) {
            EXPECT_FALSE(drawn) << "pixel " << p << " has no fragments but a heat";
        } else {
            EXPECT_TRUE(drawn) << "pixel " << p << " has fragments but no heat";
        }
    }
}

TEST(MpiStats, ClustersCutFromOnePieceAreSentByRankZero) {
    const Case c = cases()[1];  // bluntfin_tet, one piece, METIS into 8
    Loaded l = load_case(c);
    FrameSettings s = settings_for(l.scene, l.field, 16);
    TempDir dir;
    RunResult r = render_mpi(3, c, s, dir / "img.raw", {"--stats", dir / "stats.json"});
    ASSERT_TRUE(exits_with(r, 0));
    nlohmann::json j = nlohmann::json::parse(slurp(dir / "stats.json"));
    uint64_t received = 0;
    for (const auto& rank : j["ranks"]) {
        EXPECT_EQ(rank["clusters_from_rank0"], rank["clusters"]) << "rank " << rank["rank"] << " should read no part of the piece itself";
        received += rank["clusters_from_rank0"].get<uint64_t>();
    }
    EXPECT_EQ(received, 8u) << j.dump(2);
}

// A copy of flange_p4's first timesteps, with a piece of the last one cut short: rank 0's survey
// reads only timestep 0, so the failure comes from the worker that owns the piece.
std::string write_broken_series(const TempDir& dir, int steps) {
    std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (int t = 0; t < steps; ++t) {
        char base[32];
        std::snprintf(base, sizeof base, "flange_%03d", t);
        fs::copy_file(shared + "/flange/partitioned/" + base + ".pvtu", dir / (std::string(base) + ".pvtu"));
        for (int p = 0; p < 4; ++p) {
            std::string piece = std::string(base) + "_" + std::to_string(p) + ".vtu";
            fs::copy_file(shared + "/flange/partitioned/" + piece, dir / piece);
        }
        pvd += "<DataSet timestep=\"" + std::to_string(t) + "\" file=\"" + base + ".pvtu\"/>\n";
    }
    pvd += "</Collection>\n</VTKFile>\n";
    std::ofstream(dir / "broken.pvd") << pvd;
    char last[32];
    std::snprintf(last, sizeof last, "flange_%03d", steps - 1);
    std::string piece = dir / (std::string(last) + "_1.vtu");
    fs::resize_file(piece, fs::file_size(piece) / 2);
    return std::string(last) + ".pvtu piece 1";  // how the error names it
}

TEST(MpiFailure, AWorkerWithABadPieceEndsTheJobNamingItsRank) {
    TempDir dir;
    std::string bad = write_broken_series(dir, 3);
    RunResult r = run_mpi(3, {"render", dir / "broken.pvd", "--size", "16x16", "--out-raw", dir / "x.raw", "-q"}, 60);
    ASSERT_TRUE(r.exited) << "the job must end by itself" << r.describe();
    EXPECT_EQ(r.code, 1) << r.describe();
    EXPECT_TRUE(std::regex_search(r.err, std::regex("shellmarch: rank [12] of 3: error: .*" + bad))) << r.describe();
    EXPECT_FALSE(fs::exists(dir / "x.raw")) << "a failed job writes no image";
}

TEST(MpiFailure, RankZeroFailingEndsTheJob) {
    TempDir dir;
    RunResult r = run_mpi(3, {"render", shared + "/bluntfin_tet.vtu", "--field", "NoSuchField", "--size", "16x16", "-q"}, 60);
    ASSERT_TRUE(r.exited) << r.describe();
    EXPECT_EQ(r.code, 1) << r.describe();
    EXPECT_TRUE(std::regex_search(r.err, std::regex("shellmarch: rank 0 of 3: error: .*bluntfin_tet.vtu: no field 'NoSuchField'")))
        << r.describe();
}

TEST(MpiFailure, NoVulkanDeviceOnTheWorkersEndsTheJob) {
    TempDir dir;
    setenv("VK_ICD_FILENAMES", (dir / "no_such_icd.json").c_str(), 1);
    RunResult r = run_mpi(3, {"render", shared + "/flange/partitioned/flange_p4.pvd", "--size", "16x16", "-q"}, 60);
    unsetenv("VK_ICD_FILENAMES");
    ASSERT_TRUE(r.exited) << r.describe();
    EXPECT_EQ(r.code, 2) << r.describe();
    EXPECT_TRUE(std::regex_search(r.err, std::regex("shellmarch: rank [12] of 3: Vulkan error: "))) << r.describe();
}

TEST(MpiFailure, LightingOverSeveralRanksIsRefusedOnce) {
    // Thesis 3.4: the effects need the whole mesh on one rank.
    for (const std::string effect : {"--shading", "--shadows", "--ao"}) {
        std::vector<std::string> args{"render", shared + "/bluntfin_tet.vtu", effect, "--size", "16x16"};
        if (effect != "--shadows") args.insert(args.begin() + 3, effect == "--ao" ? "4" : "phong");
        RunResult r = run_mpi(2, args, 60);
        EXPECT_TRUE(rejects(r, (effect == "--shading" ? "--shading phong" : effect) + ": lighting needs the whole mesh on one rank"));
        size_t first = r.err.find("shellmarch: error:");
        EXPECT_EQ(r.err.find("shellmarch: error:", first + 1), std::string::npos) << "reported more than once" << r.describe();
    }
}

TEST(MpiFailure, ABadOptionIsReportedOnceAndEveryRankExits) {
    RunResult r = run_mpi(3, {"render", shared + "/bluntfin_tet.vtu", "--size", "0x0"}, 60);
    EXPECT_TRUE(rejects(r, "--size"));
    size_t first = r.err.find("shellmarch: error:");
    EXPECT_EQ(r.err.find("shellmarch: error:", first + 1), std::string::npos) << "reported more than once" << r.describe();
    // The same for what the command line parser finds, before MPI starts: exit 1, said once.
    r = run_mpi(3, {"render", shared + "/bluntfin_tet.vtu", "--no-such-option"}, 60);
    EXPECT_TRUE(exits_with(r, 1));
    first = r.err.find("--no-such-option");
    EXPECT_NE(first, std::string::npos) << r.describe();
    EXPECT_EQ(r.err.find("--no-such-option", first + 1), std::string::npos) << "reported more than once" << r.describe();
}

}  // namespace
