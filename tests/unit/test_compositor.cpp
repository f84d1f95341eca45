// The deep compositor with virtual ranks in one process: hand-made fragment lists with known
// answers, random lists against compositing everything in one place, and the partitioned flange
// rendered cluster by cluster as if each were a rank.
#include "mpi/compositor.h"
#include "tests/gpu/render_check.h"

#include <gtest/gtest.h>

#include <random>

using namespace sm;

namespace {

Fragment frag(float r, float g, float b, float a, float depth) {
    // Premultiplied: colour times opacity.
    return Fragment{glm::vec4(r * a, g * a, b * a, a), depth};
}

// Per-pixel lists, pixel p's fragments given in lists[p].
FragmentLists make_lists(uint width, uint height, const std::vector<std::vector<Fragment>>& lists) {
    FragmentLists l;
    l.width = width;
    l.height = height;
    l.counts.assign(size_t(width) * height, 0);
    l.offsets.assign(size_t(width) * height, 0);
    for (size_t p = 0; p < lists.size(); ++p) {
        l.offsets[p] = uint(l.fragments.size());
        l.counts[p] = uint(lists[p].size());
        l.fragments.insert(l.fragments.end(), lists[p].begin(), lists[p].end());
    }
    for (size_t p = lists.size(); p < l.counts.size(); ++p) l.offsets[p] = uint(l.fragments.size());
    return l;
}

glm::vec4 over(glm::vec4 front, glm::vec4 back) { return front + (1.0f - front.w) * back; }

void expect_near(glm::vec4 a, glm::vec4 b, const std::string& what) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(a[k], b[k], 1e-6) << what << ", channel " << k;
}

}  // namespace

TEST(Regions, WorkersOwnBandsAndRankZeroDisplays) {
    Regions one = make_regions(10, 7, 1);
    EXPECT_EQ(one.pixel_count(0), 70u);
    for (uint ranks : {2u, 3u, 4u, 9u}) {
        Regions r = make_regions(10, 7, ranks);
        EXPECT_EQ(r.pixel_count(0), 0u) << ranks << " ranks: rank 0 only displays";
        uint64_t covered = 0;
        for (uint k = 1; k < ranks; ++k) {
            EXPECT_EQ(r.first_pixel(k), covered) << ranks << " ranks, rank " << k;
            covered += r.pixel_count(k);
        }
        EXPECT_EQ(covered, 70u) << ranks << " ranks";
    }
}

TEST(DeepCompositor, EmptyPixelsStayEmpty) {
    std::vector<FragmentLists> ranks(3, make_lists(4, 3, {}));
    for (const glm::vec4& p : deep_composite(ranks, make_regions(4, 3, 3))) expect_near(p, glm::vec4(0.0f), "empty");
}

TEST(DeepCompositor, InterleavedDepthsFromTwoRanks) {
    // Rank 1 has a segment in front of and behind rank 2's, as an interlocking cluster makes.
    Fragment a1 = frag(1, 0, 0, 0.5f, 1.0f), a3 = frag(0, 0, 1, 0.5f, 3.0f), b2 = frag(0, 1, 0, 0.5f, 2.0f);
    std::vector<FragmentLists> ranks = {make_lists(1, 1, {{}}), make_lists(1, 1, {{a1, a3}}), make_lists(1, 1, {{b2}})};
    glm::vec4 deep = deep_composite(ranks, make_regions(1, 1, 3))[0];
    expect_near(deep, over(over(a1.rgba, b2.rgba), a3.rgba), "deep");
    glm::vec4 single = single_fragment_composite(ranks)[0];
    expect_near(single, over(over(a1.rgba, a3.rgba), b2.rgba), "single fragment");
    EXPECT_GT(std::abs(deep.y - single.y), 0.05f) << "the single-fragment compositor puts rank 2 behind rank 1's back segment";
}

TEST(DeepCompositor, EveryRankContributesToOnePixel) {
    std::vector<FragmentLists> ranks;
    glm::vec4 expected(0.0f);
    std::vector<Fragment> all;
    for (uint r = 0; r < 4; ++r) {
        Fragment f = frag(0.25f * r, 1.0f - 0.25f * r, 0.5f, 0.3f, 4.0f - float(r));  // rank 3 nearest
        all.push_back(f);
        ranks.push_back(make_lists(2, 2, {{}, {f}, {}, {}}));
    }
    for (int r = 3; r >= 0; --r) expected = over(expected, all[size_t(r)].rgba);
    std::vector<glm::vec4> image = deep_composite(ranks, make_regions(2, 2, 4));
    expect_near(image[1], expected, "pixel 1");
    expect_near(image[0], glm::vec4(0.0f), "pixel 0");
}

TEST(DeepCompositor, EqualDepthsGoByRankThenListOrder) {
    Fragment red = frag(1, 0, 0, 0.6f, 2.0f), blue = frag(0, 0, 1, 0.6f, 2.0f), green = frag(0, 1, 0, 0.6f, 2.0f);
    std::vector<FragmentLists> ranks = {make_lists(1, 1, {{blue, green}}), make_lists(1, 1, {{red}})};
    glm::vec4 p = deep_composite(ranks, make_regions(1, 1, 1))[0];
    expect_near(p, over(over(blue.rgba, green.rgba), red.rgba), "rank 0's list first, in its order, then rank 1");
}

TEST(DeepCompositor, RandomListsEqualCompositingEverythingInOnePlace) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const uint w = 9, h = 7;
    for (uint ranks = 1; ranks <= 4; ++ranks) {
        std::vector<FragmentLists> per_rank;
        std::vector<std::vector<Fragment>> merged(w * h);
        for (uint r = 0; r < ranks; ++r) {
            std::vector<std::vector<Fragment>> lists(w * h);
            for (uint p = 0; p < w * h; ++p) {
                uint n = rng() % 4;
                for (uint k = 0; k < n; ++k) lists[p].push_back(frag(u(rng), u(rng), u(rng), u(rng), 10.0f * u(rng)));
                merged[p].insert(merged[p].end(), lists[p].begin(), lists[p].end());
            }
            per_rank.push_back(make_lists(w, h, lists));
        }
        std::vector<glm::vec4> deep = deep_composite(per_rank, make_regions(w, h, ranks));
        std::vector<glm::vec4> one_place = composite(make_lists(w, h, merged));
        for (uint p = 0; p < w * h; ++p) expect_near(deep[p], one_place[p], std::to_string(ranks) + " ranks, pixel " + std::to_string(p));
    }
}

TEST(DeepCompositor, StopsAtTheTerminationOpacityAsTheRayDoes) {
    const glm::vec4 red = frag(1, 0, 0, 0.995f, 1.0f).rgba, blue = frag(0, 0, 1, 0.5f, 2.0f).rgba;
    for (float termination : {0.99f, 1.0f}) {
        FragmentLists l = make_lists(1, 1, {{frag(0, 0, 1, 0.5f, 2.0f), frag(1, 0, 0, 0.995f, 1.0f)}});
        l.termination = termination;
        glm::vec4 expected = termination < 1.0f ? red : over(red, blue);
        expect_near(composite(l)[0], expected, "an opaque fragment in front, termination " + std::to_string(termination));
        expect_near(deep_composite({l}, make_regions(1, 1, 1))[0], expected, "deep, termination " + std::to_string(termination));
    }
    // Opaque together: 0.6, then 0.98 makes 0.992, and the third is left out.
    FragmentLists l = make_lists(1, 1, {{frag(1, 1, 1, 0.6f, 1.0f), frag(0, 1, 0, 0.98f, 2.0f), frag(0, 0, 1, 0.9f, 3.0f)}});
    l.termination = 0.99f;
    expect_near(composite(l)[0], over(frag(1, 1, 1, 0.6f, 1.0f).rgba, frag(0, 1, 0, 0.98f, 2.0f).rgba), "opaque together");
}

TEST(DeepCompositor, WhatARankLeavesOutBehindAnOpaqueFragmentMakesNoDifference) {
    // The marcher stops a pixel's ray after a fragment that alone reaches the termination
    // opacity, on each rank by itself: compositing stops there anyway, so the image is the same
    // at any rank count.
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const uint w = 9, h = 7;
    const float termination = 0.9f;
    for (uint ranks = 1; ranks <= 4; ++ranks) {
        std::vector<FragmentLists> full, cut;
        for (uint r = 0; r < ranks; ++r) {
            std::vector<std::vector<Fragment>> lists(w * h), kept(w * h);
            for (uint p = 0; p < w * h; ++p) {
                uint n = rng() % 5;
                for (uint k = 0; k < n; ++k) lists[p].push_back(frag(u(rng), u(rng), u(rng), u(rng), 10.0f * u(rng)));
                std::sort(lists[p].begin(), lists[p].end(), [](const Fragment& a, const Fragment& b) { return a.depth < b.depth; });
                for (const Fragment& f : lists[p]) {
                    kept[p].push_back(f);
                    if (f.rgba.w >= termination) break;
                }
            }
            full.push_back(make_lists(w, h, lists));
            cut.push_back(make_lists(w, h, kept));
            full.back().termination = cut.back().termination = termination;
        }
        std::vector<glm::vec4> a = deep_composite(full, make_regions(w, h, ranks)), b = deep_composite(cut, make_regions(w, h, ranks));
        for (uint p = 0; p < w * h; ++p) expect_near(a[p], b[p], std::to_string(ranks) + " ranks, pixel " + std::to_string(p));
    }
}

TEST(DeepCompositor, FlangeClustersAsVirtualRanksMatchOneRank) {
    // Each of flange_p4's four non-convex clusters rendered alone, as a rank would, then deep
    // composited, equals the four rendered together; the single-fragment compositor does not.
    using namespace render_check;
    Loaded all = load(shared + "/flange/partitioned/flange_p4.pvd", "T", {}, 30);  // warm throughout
    ASSERT_EQ(all.scene.clusters.size(), 4u);
    FrameSettings s = settings_for(all.scene, all.field, 32);
    std::vector<glm::vec4> together = composite(render_cpu(all.scene, s));
    std::vector<FragmentLists> per_rank;
    for (size_t c = 0; c < all.scene.clusters.size(); ++c) {
        Scene one = make_scene({all.scene.clusters[c]}, {all.scene.scalars[c]}, all.scene.origin, all.scene.value_map);
        per_rank.push_back(render_cpu(one, s));
    }
    std::vector<glm::vec4> deep = deep_composite(per_rank, make_regions(s.width, s.height, 4));
    Difference d = compare(together, deep);
    EXPECT_GT(d.covered, 0.2);
    EXPECT_LE(d.max, 1.0 / 255) << "deep, 4 virtual ranks vs 1 rank: " << describe(d, together, deep, s.width);
    std::vector<glm::vec4> single = single_fragment_composite(per_rank);
    Difference e = compare(together, single);
    EXPECT_GT(e.max, 4.0 / 255) << "the single-fragment compositor should be visibly wrong on interlocking clusters: "
                                << describe(e, together, single, s.width);
}
