// The pipeline traversal (traces from a ray-generation shader) and the compute traversal (a BVH
// searched in a compute shader) against ray queries on the same device: the same fragments, the
// same image; its triangle test and BVH search against plain
// geometry on the host; and the point-query sampler against the VTK oracle.
#include "renderer/reference/bvh_search_cpu.h"
#include "tests/gpu/render_check.h"

#include <gtest/gtest.h>

#include <random>

using namespace render_check;

namespace {

struct Case {
    const char* name;
    std::string path;
    const char* field;
};

std::vector<Case> cases() {
    return {{"bluntfin_tet", shared + "/bluntfin_tet.vtu", "Density"},
            {"flange", shared + "/flange/flange_010.vtu", "T"},
            {"flange_p4", shared + "/flange/partitioned/flange_p4.pvd", "T"},
            {"motorBike_100", shared + "/motorBike_100.vtu", "p"}};
}

class Traversals : public testing::TestWithParam<int> {};

}  // namespace

TEST_P(Traversals, PipelineAndComputeGiveTheFragmentsAndImageOfRayQueries) {
    Case c = cases()[size_t(GetParam())];
    Loaded l = load(c.path, c.field);
    const glm::dvec3 centre = 0.5 * (l.scene.lo + l.scene.hi);
    struct Shot {
        const char* name;
        glm::dvec3 direction;
        float distance;  // from the centre, in diagonals: 0.05 puts the eye inside the bounds
    };
    for (Shot shot : {Shot{"outside", {1.0f, -0.8f, 0.6f}, 1.6f}, Shot{"from below", {-0.3f, 0.2f, -1.0f}, 1.6f},
                      Shot{"inside", {0.4f, 1.0f, 0.3f}, 0.05f}}) {
        SCOPED_TRACE(std::string(c.name) + ", " + shot.name);
        FrameSettings s = settings_for(l.scene, l.field, 64, shot.direction);
        s.view.eye = centre + shot.distance * glm::length(l.scene.hi - l.scene.lo) * glm::normalize(shot.direction);
        if (shot.distance < 1.0f) s.view.fovy_deg = 90.0f;
        FragmentLists rq = gpu_lists(l.scene, s, Traversal::RayQuery);
        EXPECT_GT(rq.total(), 0u) << "the view misses the mesh";
        std::vector<glm::vec4> a = composite(rq);
        for (Traversal t : {Traversal::Pipeline, Traversal::Compute}) {
            SCOPED_TRACE(traversal_name(t));
            FragmentLists other = gpu_lists(l.scene, s, t);
            EXPECT_EQ(other.total(), rq.total()) << "fragments";
            size_t differing = 0;
            for (size_t p = 0; p < rq.counts.size(); ++p) differing += rq.counts[p] != other.counts[p];
            EXPECT_EQ(differing, 0u) << "pixels whose fragment count differs";
            std::vector<glm::vec4> b = composite(other);
            Difference d = compare(a, b);
            EXPECT_LE(d.max, 1.0 / 255) << traversal_name(t) << " vs ray-query: " << describe(d, a, b, s.width);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Meshes, Traversals, testing::Range(0, 4),
                         [](const testing::TestParamInfo<int>& i) { return std::string(cases()[size_t(i.param)].name); });

class PointQuery : public testing::TestWithParam<int> {};

TEST_P(PointQuery, WithinTheOracleBounds) {
    static std::string mixed = write_mixed_mesh(temp_dir());
    const Case c = GetParam() < 4 ? cases()[size_t(GetParam())] : Case{"mixed_with_pyramids", mixed, "f"};
    // The oracle reads one file: the partitioned flange is held to the whole one's image.
    const std::string oracle_file = c.name == std::string("flange_p4") ? shared + "/flange/flange_000.vtu" : c.path;
    Loaded l = load(c.path, c.field);
    FrameSettings s = settings_for(l.scene, l.field, 48);
    FragmentLists lists = gpu_lists(l.scene, s, Traversal::Auto, Sampler::PointQuery);
    EXPECT_EQ(lists.lost_segments, 0u);
    std::vector<glm::vec4> image = composite(lists), vtk = oracle_image(oracle_file, l.field, s);
    Difference d = compare(vtk, image);
    EXPECT_GT(d.covered, 0.05) << "the view misses the mesh";
    EXPECT_LE(d.mean, 1.0 / 255) << c.name << " point-query vs VTK: " << describe(d, vtk, image, s.width);
    EXPECT_LE(d.p99, 4.0 / 255) << c.name << " point-query vs VTK: " << describe(d, vtk, image, s.width);
}

INSTANTIATE_TEST_SUITE_P(Meshes, PointQuery, testing::Range(0, 5), [](const testing::TestParamInfo<int>& i) {
    return i.param < 4 ? std::string(cases()[size_t(i.param)].name) : std::string("mixed_with_pyramids");
});

TEST(BvhSearch, TheTriangleTestKeepsOnlyFacesTheRayLeavesBy) {
    // The facing from the sign of the sheared determinant, held to dot(normal, d) in double.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int kept = 0, culled = 0;
    for (int i = 0; i < 20000; ++i) {
        glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
        glm::vec3 o = glm::vec3(u(rng), u(rng), u(rng)) * 3.0f, target = (a + b + c) / 3.0f;
        glm::vec3 d = glm::normalize(target - o);
        glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
        double facing = glm::dot(n, glm::dvec3(d)) / glm::length(n);
        if (std::abs(facing) < 1e-3) continue;  // grazing: the sign is up to rounding
        float t = 0.0f;
        bool hit = sm::sm_leaving_hit(sm::sm_ray_shear(d), o, a, b, c, t);
        EXPECT_EQ(hit, facing > 0) << "triangle " << i << ": dot(n, d) = " << facing;
        if (hit) {
            glm::vec3 at = o + t * d;
            // Rounding grows as the ray grazes the plane: about an ulp of t over the facing.
            EXPECT_NEAR(glm::length(at - target), 0.0f, 1e-5f + 1e-6f * t / float(facing)) << "triangle " << i << ": t = " << t;
        }
        (hit ? kept : culled) += 1;
    }
    EXPECT_GT(kept, 5000);
    EXPECT_GT(culled, 5000);
}

TEST(BvhSearch, ARayThroughAnEdgeOrVertexHitsAFace) {
    // A fan of four triangles around the origin in z = 0, normals +z; rays along +z through their
    // shared edges and the shared vertex must not slip between them.
    const glm::vec3 centre(0.0f), ring[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
    for (glm::vec3 through : {glm::vec3(0.0f), glm::vec3(0.5f, 0.0f, 0.0f), glm::vec3(0.0f, -0.25f, 0.0f), glm::vec3(-0.3f, 0.0f, 0.0f)}) {
        for (glm::vec3 d : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(0.3f, -0.2f, 1.0f))}) {
            glm::vec3 o = through - 2.0f * d;
            int hits = 0;
            for (int k = 0; k < 4; ++k) {
                float t;
                hits += sm::sm_leaving_hit(sm::sm_ray_shear(d), o, centre, ring[k], ring[(k + 1) % 4], t);
            }
            EXPECT_GE(hits, 1) << "through (" << through.x << ", " << through.y << ")";
        }
    }
}

TEST(BvhSearch, FindsWhatEveryTriangleTriedInTurnFinds) {
    // The search against a loop over every shell triangle, with the same triangle test, on a real
    // shell: rays from outside and inside, exits and entries of one cluster.
    Loaded l = load(shared + "/flange/partitioned/flange_p4.pvd", "T");
    ShellBvh bvh = build_shell_bvh(l.scene);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    // In the clusters' own coordinates, as the BVH holds them.
    const glm::vec3 lo(l.scene.lo - l.scene.origin), hi(l.scene.hi - l.scene.origin), size = hi - lo;
    int found = 0, entered_forward = 0, known_entries = 0, disagree = 0;
    for (int i = 0; i < 3000; ++i) {
        glm::vec3 o = lo + size * glm::vec3(u(rng) * 1.4f - 0.2f, u(rng) * 1.4f - 0.2f, u(rng) * 1.4f - 0.2f);
        glm::vec3 target = lo + size * glm::vec3(u(rng), u(rng), u(rng));
        glm::vec3 d = glm::normalize(target - o);
        float best = 3.0e38f;
        uint cluster = 0, prim = 0;
        bool any = false;
        for (const BvhTriangle& tri : bvh.triangles) {
            float t;
            if (sm::sm_leaving_hit(sm::sm_ray_shear(d), o, tri.a, tri.b, tri.c, t) && t >= 0.0f && t < best) {
                best = t;
                cluster = tri.cluster;
                prim = tri.prim;
                any = true;
            }
        }
        float t;
        uint c, p;
        uint forward_entry;
        bool hit = sm::sm_bvh_find_exit(&bvh, o, d, 0.0f, t, c, p, forward_entry);
        ASSERT_EQ(hit, any) << "ray " << i;
        if (!hit) continue;
        ++found;
        EXPECT_EQ(t, best) << "ray " << i << ": cluster " << c << " prim " << p << " vs cluster " << cluster << " prim " << prim;
        // The entry the exit search met on the way, where it gives one: the farthest triangle
        // before the exit that the ray enters by, of any cluster, and only where it is the exit's
        // cluster's. (It gives none where a farther entry, met while the exit it knew was farther,
        // took its place.)
        float last = -3.0e38f;
        uint last_cluster = 0, last_prim = 0;
        for (const BvhTriangle& tri : bvh.triangles) {
            float te;
            if (sm::sm_triangle_hit(sm::sm_ray_shear(d), o, tri.a, tri.b, tri.c, te) == sm::SM_HIT_ENTERING && te >= 0.0f &&
                te < best && te >= last) {
                last = te;
                last_cluster = tri.cluster;
                last_prim = tri.prim;
            }
        }
        bool known = last > -3.0e38f && last_cluster == c;
        if (!known) {
            EXPECT_EQ(forward_entry, sm::SM_NO_ELEMENT) << "ray " << i << ": last entry at " << last << " in cluster " << last_cluster;
        }
        known_entries += known;
        if (known && forward_entry != sm::SM_NO_ELEMENT) {
            ++entered_forward;
            EXPECT_EQ(forward_entry, last_prim) << "ray " << i << " in cluster " << c << ", entered at t = " << last;
        }
        uint entry;
        bool entered = sm::sm_bvh_find_entry(&bvh, o + t * d, -d, 1e-6f, c, entry);
        bool expected = false;
        float nearest = 3.0e38f;
        uint want = 0;
        for (const BvhTriangle& tri : bvh.triangles) {
            float te;
            if (tri.cluster == c && sm::sm_leaving_hit(sm::sm_ray_shear(-d), o + t * d, tri.a, tri.b, tri.c, te) && te >= 1e-6f &&
                te < nearest) {
                nearest = te;
                want = tri.prim;
                expected = true;
            }
        }
        EXPECT_EQ(entered, expected) << "ray " << i;
        if (entered && expected) {
            EXPECT_EQ(entry, want) << "ray " << i << " in cluster " << c;
        }
        // Where the exit search gives an entry clear of the backward search's start, that search
        // finds the same.
        if (forward_entry != sm::SM_NO_ELEMENT && t - last > 2e-6f && (!entered || entry != forward_entry)) ++disagree;
    }
    EXPECT_GT(found, 1000) << "too few rays hit the shell for the test to mean much";
    EXPECT_GT(entered_forward, 300) << "the exit search met too few entries for the test to mean much";
    EXPECT_GT(entered_forward, 0.9 * known_entries) << "the exit search gave too few of the entries before its exits";
    EXPECT_EQ(disagree, 0) << "of " << entered_forward << " entries met on the way";
}
