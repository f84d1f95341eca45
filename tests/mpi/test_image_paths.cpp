// The image `shellmarch render` writes, for every sampler, fragment mode and traversal, by each
// path a frame can take to it: on one rank the image path (serve_render_alone: fixed lists
// composited by the marcher itself, two-pass lists by composite.comp), on one rank the lists
// path (--error-heatmap asks serve_render for the other compositor's image too, so the frame
// goes through the deep compositor), and on three ranks the lists path over MPI. All three must
// be the same non-blank image: the fragment-list tests never saw the image path, and
// --sampler point-query with fixed lists once left it blank on one rank.
#include "tests/app/run_binary.h"
#include "tests/gpu/render_check.h"

using namespace app_test;
using namespace render_check;

namespace {

const std::string flange = std::string(SHELLMARCH_DATA) + "/flange/flange.pvd";

// Small, to keep the test fast.
const FrameSettings frame = [] {
    FrameSettings s;
    s.width = s.height = 48;
    return s;
}();

struct Combination {
    std::string sampler, fragments, traversal;
};

// How gtest (and so ctest) shows a combination.
void PrintTo(const Combination& c, std::ostream* os) { *os << c.sampler << " " << c.fragments << " " << c.traversal; }

std::string name(const Combination& c) {
    std::string n = c.sampler + "_" + c.fragments + "_" + c.traversal;
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return n;
}

std::vector<Combination> combinations() {
    std::vector<Combination> all;
    // At 48x48 the flange's pixels hold at most 8 fragments (fixed:7:drop differs from two-pass,
    // fixed:8:drop does not): 10 never overflows, on one rank or on each of three, so every path
    // has the same fragments. An overflowing list would not: each rank drops or merges its own.
    for (const char* fragments : {"two-pass", "fixed:10:drop", "fixed:10:merge"}) {
        for (const char* traversal : {"ray-query", "pipeline", "compute"}) all.push_back({"march", fragments, traversal});
        // The point-query sampler finds no shells: create_gpu_marcher gives it the compute
        // traversal whatever --traversal says, so one traversal covers it.
        all.push_back({"point-query", fragments, "compute"});
    }
    return all;
}

// The last timestep, whose field varies (at timestep 0 it is 273 K everywhere), from the default
// camera; --partition 4 makes several clusters, so that three ranks split them and one rank's
// lists gather segments of several.
std::vector<std::string> render_args(const Combination& c, const std::string& raw) {
    return {"render", flange, "--field", "T", "--timestep", "10", "--partition", "4",
            "--size", std::to_string(frame.width) + "x" + std::to_string(frame.height), "--sampler", c.sampler,
            "--fragments", c.fragments, "--traversal", c.traversal, "--out-raw", raw, "-q"};
}

class ImagePaths : public ::testing::TestWithParam<Combination> {};

// Bit-identical: every path marches the same segments (or samples) into the same fragments,
// since the flange's clusters do not overlap, and blends them in the same depth order with the
// same sm_blend_under, up to the same termination; no two fragments of a pixel share a depth.
TEST_P(ImagePaths, OneRankImageEqualsItsListsAndThreeRanks) {
    const Combination& c = GetParam();
    TempDir dir;
    RunResult image = run(render_args(c, dir / "image.raw"));
    ASSERT_TRUE(exits_with(image, 0));
    std::vector<std::string> lists_args = render_args(c, dir / "lists.raw");
    lists_args.insert(lists_args.end(), {"--error-heatmap", dir / "error.png"});
    RunResult lists = run(lists_args);
    ASSERT_TRUE(exits_with(lists, 0));
    RunResult ranks = run_mpi(3, render_args(c, dir / "ranks.raw"));
    ASSERT_TRUE(exits_with(ranks, 0));

    std::vector<glm::vec4> a = read_raw(dir / "image.raw", frame), b = read_raw(dir / "lists.raw", frame),
                           m = read_raw(dir / "ranks.raw", frame);
    ASSERT_FALSE(a.empty() || b.empty() || m.empty()) << "raw images missing or of the wrong size";
    Difference alone = compare(a, b), over_mpi = compare(b, m);
    EXPECT_GT(alone.covered, 0.1) << "the image path should see the mesh (21% of the pixels)" << image.describe();
    EXPECT_GT(over_mpi.covered, 0.1) << "the lists path should see the mesh (21% of the pixels)" << lists.describe();
    EXPECT_EQ(alone.max, 0.0) << "1 rank, image path vs lists path: " << describe(alone, a, b, frame.width) << image.describe();
    EXPECT_EQ(over_mpi.max, 0.0) << "1 rank, lists path vs 3 ranks: " << describe(over_mpi, b, m, frame.width)
                                 << ranks.describe();
}

INSTANTIATE_TEST_SUITE_P(Flange, ImagePaths, ::testing::ValuesIn(combinations()),
                         [](const auto& info) { return name(info.param); });

}  // namespace
