// The shell triangles on the hull (renderer/hull.h), against every shell vertex tested against
// every triangle's plane: no triangle may be on the hull with a vertex beyond its plane, since the
// marcher would then miss the segments behind it.
#include "renderer/frame.h"
#include "renderer/mesh/progress.h"
#include "tests/unit/mesh_builder.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace sm;

namespace {

bool on_hull(const Scene& s, size_t c, size_t i) { return (s.hull[c][i / 32] >> (i % 32)) & 1u; }

// How far the farthest shell vertex of the scene lies beyond the plane of triangle i of cluster c.
double farthest_beyond(const Scene& s, size_t c, size_t i) {
    const ShellTriangle& t = s.topology[c].shell[i];
    glm::dvec3 a(s.clusters[c].points[t.v[0]]), b(s.clusters[c].points[t.v[1]]), e(s.clusters[c].points[t.v[2]]);
    glm::dvec3 n = glm::normalize(glm::cross(b - a, e - a));
    double farthest = -INFINITY;
    for (size_t k = 0; k < s.clusters.size(); ++k)
        for (const ShellTriangle& o : s.topology[k].shell)
            for (uint v : o.v) farthest = std::max(farthest, glm::dot(n, glm::dvec3(s.clusters[k].points[v]) - a));
    return farthest;
}

size_t hull_count(const Scene& s) {
    size_t n = 0;
    for (size_t c = 0; c < s.clusters.size(); ++c)
        for (size_t i = 0; i < s.topology[c].shell.size(); ++i) n += on_hull(s, c, i);
    return n;
}

Scene scene_of(const std::string& path) {
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    return dataset_scene(std::move(ds));
}

}  // namespace

TEST(Hull, HoldsEveryShellTriangleOfAConvexGrid) {
    for (Cluster c : {hex_grid(3, 2, 2), tet_grid(2, 3, 2)}) {
        Scene s = make_scene({c}, {std::vector<float>(c.points.size(), 0.0f)});
        EXPECT_EQ(hull_count(s), s.topology[0].shell.size()) << c.name;
    }
}

TEST(Hull, LeavesOffTheFacesThatTwoClustersShare) {
    // Two 2x2x2 grids side by side along x: the faces where they meet have the other grid beyond.
    Cluster left = hex_grid(2, 2, 2), right = hex_grid(2, 2, 2);
    for (glm::vec3& p : right.points) p.x += 2.0f;
    Scene s = make_scene({left, right}, {std::vector<float>(left.points.size()), std::vector<float>(right.points.size())});
    for (size_t c = 0; c < 2; ++c)
        for (size_t i = 0; i < s.topology[c].shell.size(); ++i) {
            const ShellTriangle& t = s.topology[c].shell[i];
            bool shared = true;
            for (uint v : t.v) shared = shared && s.clusters[c].points[v].x == 2.0f;
            EXPECT_EQ(on_hull(s, c, i), !shared) << "cluster " << c << ", shell triangle " << i;
        }
}

TEST(Hull, MatchesEveryVertexAgainstEveryPlaneOnTheFlange) {
    for (const std::string& path : {std::string(SHELLMARCH_DATA) + "/flange/flange_000.vtu",
                                    std::string(SHELLMARCH_SHARED_DATA) + "/flange/partitioned/flange_p4.pvd"}) {
        Scene s = scene_of(path);
        const double diagonal = glm::length(glm::dvec3(s.hi - s.lo));
        size_t total = 0, strict = 0;
        for (size_t c = 0; c < s.clusters.size(); ++c)
            for (size_t i = 0; i < s.topology[c].shell.size(); ++i) {
                double beyond = farthest_beyond(s, c, i);
                ++total;
                strict += beyond <= 1e-9 * diagonal;
                if (on_hull(s, c, i)) {
                    EXPECT_LE(beyond, 1e-6 * diagonal) << path << ": cluster " << c << ", shell triangle " << i << " is on the hull";
                }
            }
        // The flange is not convex: its bolt holes and bore are off the hull, its flat faces on it.
        EXPECT_GT(strict, 0u) << path;
        EXPECT_LT(strict, total) << path;
        EXPECT_GE(hull_count(s), strict) << path << ": " << total << " shell triangles";
    }
}
