// The CPU reference marcher alone, so that the shared marcher source also runs under ASan and
// UBSan: against the VTK oracle on a mixed mesh, the analytic slab on a box of tets, and the
// lit samples' gradients against analytic ones.
#include "tests/gpu/render_check.h"
#include "tests/unit/mesh_builder.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace render_check;

TEST(ReferenceMarcher, MixedMeshMatchesVtk) {
    std::string dir = temp_dir();
    std::string path = write_mixed_mesh(dir);
    Loaded l = load(path, "f");
    FrameSettings s = settings_for(l.scene, l.field, 24);
    for (uint mode : {SM_LISTS_STORE, SM_LISTS_FIXED_DROP, SM_LISTS_FIXED_MERGE}) {
        s.list_mode = mode;
        std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s));
        std::vector<glm::vec4> vtk = oracle_image(path, l.field, s);
        Difference d = compare(vtk, reference);
        EXPECT_GT(d.covered, 0.2);
        EXPECT_LE(d.mean, 1.0 / 255) << "list mode " << mode << ": " << describe(d, vtk, reference, s.width);
        EXPECT_LE(d.p99, 4.0 / 255) << "list mode " << mode << ": " << describe(d, vtk, reference, s.width);
    }
    std::filesystem::remove_all(dir);
}

TEST(ReferenceMarcher, TetBoxGivesBeerLambert) {
    std::string dir = temp_dir();
    Loaded l = load(write_tet_box(dir), "f");
    FrameSettings s = tet_box_view(7);
    std::vector<glm::vec4> image = composite(render_cpu(l.scene, s));
    for (uint y = 0; y < s.height; ++y)
        for (uint x = 0; x < s.width; ++x) {
            double one_sample;
            double expected = tet_box_alpha(s, x, y, one_sample);
            EXPECT_NEAR(image[y * s.width + x].w, expected, one_sample + 1e-5) << "pixel " << x << ", " << y;
        }
    std::filesystem::remove_all(dir);
}

TEST(Gradient, OfALinearFieldIsItsSlopeInEveryCellTypeAndAtTheShell) {
    // Taps of 0.3 from the centre and from near each corner of every cell (1 x 1 x 0.7 cubes,
    // pyramids 0.35 high): they cross into neighbours, and near the shell, or the tets' faces that
    // do not conform, the difference is one-sided. A linear field's is exact in every case.
    std::string dir = temp_dir();
    Loaded l = load(write_mixed_mesh(dir, true), "f");
    const Cluster& c = l.scene.clusters.at(0);
    uint64_t taps = 0;
    for (uint type = 0; type < SM_ELEMENT_TYPES; ++type) {
        ASSERT_GT(c.cell_count(type), 0u) << "the mesh has every cell type";
        for (uint e = 0; e < c.cell_count(type); ++e) {
            const uint n = SM_VERTEX_COUNT[type];
            glm::vec3 centre(0.0f);
            for (uint k = 0; k < n; ++k) centre += c.points[c.cells[type][e * n + k]] / float(n);
            for (uint k = 0; k <= n; ++k) {
                glm::vec3 x = k == n ? centre : 0.85f * c.points[c.cells[type][e * n + k]] + 0.15f * centre;
                glm::vec3 g = gradient_cpu(l.scene, 0, type, e, x, 0.3f);
                ++taps;
                ASSERT_LE(glm::length(g - MIXED_SLOPE), 2e-4f)
                    << "type " << type << " element " << e << " at (" << x.x << ", " << x.y << ", " << x.z << "): gradient ("
                    << g.x << ", " << g.y << ", " << g.z << ")";
            }
        }
    }
    EXPECT_GT(taps, 1000u);
    std::filesystem::remove_all(dir);
}

TEST(Gradient, TapsInOtherElementsReadTheirValues) {
    // f = |x - 1| on unit cubes split into tets: linear in each tet, with a kink on the plane x = 1.
    // At x = 0.9 the taps at 0.6 and 1.2 lie on either side, so the marched difference is
    // (0.2 - 0.4) / 0.6 = -1/3; one taken from the sample's own tet alone would be its slope, -1.
    Cluster c = tet_grid(3, 2, 2);
    std::vector<float> f;
    for (const glm::vec3& p : c.points) f.push_back(std::abs(p.x - 1.0f));
    Scene scene = make_scene({c}, {f});
    const Cluster& cluster = scene.clusters[0];
    const glm::vec3 x(0.9f, 0.55f, 1.3f);
    uint found = 0;
    for (uint e = 0; e < cluster.cell_count(SM_TET); ++e) {
        glm::vec3 p[4];
        for (uint k = 0; k < 4; ++k) p[k] = cluster.points[cluster.cells[SM_TET][e * 4 + k]];
        glm::vec3 l = glm::inverse(glm::mat3(p[1] - p[0], p[2] - p[0], p[3] - p[0])) * (x - p[0]);
        if (glm::min(l.x, glm::min(l.y, l.z)) < 0.0f || l.x + l.y + l.z > 1.0f) continue;
        ++found;
        glm::vec3 g = gradient_cpu(scene, 0, SM_TET, e, x, 0.3f);
        EXPECT_NEAR(g.x, -1.0f / 3.0f, 1e-5f) << "tet " << e;
        EXPECT_NEAR(g.y, 0.0f, 1e-5f) << "tet " << e;
        EXPECT_NEAR(g.z, 0.0f, 1e-5f) << "tet " << e;
    }
    EXPECT_EQ(found, 1u) << "the point lies inside one tet";
}

TEST(Gradient, ProbesAlongEdgesAndThroughVerticesStillGiveTheSlope) {
    // Taps from points on the grid's edges and at its vertices run along edges and through
    // vertices, where the probes' left tests tie; in every tet that holds the point (touching it
    // counts) the gradient of a linear field must still be its slope.
    Cluster c = tet_grid(2, 2, 2);
    std::vector<float> f;
    for (const glm::vec3& p : c.points) f.push_back(0.3f + glm::dot(MIXED_SLOPE, p));
    Scene scene = make_scene({c}, {f});
    const Cluster& cluster = scene.clusters[0];
    uint checked = 0;
    for (glm::vec3 x : {glm::vec3(1.0f, 1.0f, 0.5f), glm::vec3(1.0f, 0.5f, 1.0f), glm::vec3(0.5f, 1.0f, 1.0f), glm::vec3(1.0f, 1.0f, 1.0f),
                        glm::vec3(0.5f, 0.5f, 0.5f), glm::vec3(1.0f, 0.25f, 0.25f)}) {
        for (uint e = 0; e < cluster.cell_count(SM_TET); ++e) {
            glm::vec3 p[4];
            for (uint k = 0; k < 4; ++k) p[k] = cluster.points[cluster.cells[SM_TET][e * 4 + k]];
            glm::vec3 l = glm::inverse(glm::mat3(p[1] - p[0], p[2] - p[0], p[3] - p[0])) * (x - p[0]);
            if (glm::min(l.x, glm::min(l.y, l.z)) < -1e-6f || l.x + l.y + l.z > 1.0f + 1e-6f) continue;
            ++checked;
            glm::vec3 g = gradient_cpu(scene, 0, SM_TET, e, x, 0.3f);
            EXPECT_LE(glm::length(g - MIXED_SLOPE), 1e-4f) << "tet " << e << " at (" << x.x << ", " << x.y << ", " << x.z << "): ("
                                                           << g.x << ", " << g.y << ", " << g.z << ")";
        }
    }
    EXPECT_GT(checked, 20u);
}

TEST(Partitions, ARayThatMeetsAPartitionFaceJustInsideTheSurfaceKeepsItsSample) {
    // The bundled flange in 4 METIS clusters on one rank renders as the whole mesh does, in the
    // CLI's default view at 160x160. The ray through pixel (67, 48) enters the surface 2.6e-6
    // before it crosses a partition face: a sliver shorter than Δ (thesis 3.2), whose entry the
    // backward search skipped, and with it the sliver's one sample (opacity 0.44).
    Loaded whole = load(SHELLMARCH_DATA "/flange/flange.pvd", "T");
    LoadOptions four;
    four.partition = 4;
    Loaded part = load(SHELLMARCH_DATA "/flange/flange.pvd", "T", four);
    ASSERT_EQ(part.scene.clusters.size(), 4u);
    uint64_t cells = 0;
    for (const Cluster& c : whole.scene.clusters) cells += c.cell_count();
    FrameSettings s = default_settings(whole.scene.lo, whole.scene.hi, cells, whole.field.range[0], whole.field.range[1]);
    s.width = s.height = 160;
    std::vector<glm::vec4> a = composite(render_cpu(whole.scene, s)), b = composite(render_cpu(part.scene, s));
    Difference g = compare(a, b);
    EXPECT_GT(g.covered, 0.05);
    EXPECT_LE(g.max, 1.0 / 255) << "whole against 4 clusters: " << describe(g, a, b, s.width);
}

TEST(Shadow, ASlabBetweenTheLightAndAPointDimsExactlyThePointsBehindIt) {
    // Two clusters with air between them: hexahedra over x in [0, 1] and tets over x in [2, 4],
    // f = x, opacity 0.5 per unit up to f = 1 and none beyond, so the hexahedra are the slab
    // (sigma = ln 2) and the tets are clear. A point's transmittance is exp(-sigma L), L the
    // length of its path to the light inside the slab, within one sample of the discrete march;
    // a path that misses the slab lets all the light through. The paths leave and re-enter the
    // mesh, and one light lies inside the slab, where only what lies past it dims the point.
    Cluster slab = hex_grid(1, 2, 2);
    Cluster clear = tet_grid(2, 2, 2);
    for (glm::vec3& p : clear.points) p.x += 2.0f;
    std::vector<std::vector<float>> f(2);
    for (const glm::vec3& p : slab.points) f[0].push_back(p.x);
    for (const glm::vec3& p : clear.points) f[1].push_back(p.x);
    Scene scene = make_scene({slab, clear}, f);
    FrameSettings s;
    s.dt = 0.01f;
    s.unit_distance = 1.0f;
    TransferFunction tf = constant_tf({1.0f, 1.0f, 1.0f}, 0.5f, 0.0f, 4.0f);
    tf.opacity = {{0.0f, 0.5f}, {1.0f, 0.5f}, {1.01f, 0.0f}, {4.0f, 0.0f}};
    s.tf = tabulate(tf);
    s.shading.shadows = true;
    s.view.eye = {-3.0f, 0.93f, 1.07f};
    const double sigma = std::log(2.0);
    const glm::vec3 oblique = glm::normalize(glm::vec3(-1.0f, 0.0f, 1.0f));
    struct Case {
        const char* light;
        glm::vec3 at;        // directional: toward the light; point: the light; headlight: unused
        glm::vec3 x;
        double in_slab;      // L, world units; 0: the path misses the slab
    };
    const Case cases[] = {
        {"directional -x", {-1, 0, 0}, {2.5f, 0.93f, 1.07f}, 1.0},
        {"directional -x", {-1, 0, 0}, {0.5f, 0.93f, 1.07f}, 0.5},
        {"directional -x", {-1, 0, 0}, {3.7f, 0.31f, 1.63f}, 1.0},
        {"directional oblique", oblique, {2.5f, 0.93f, 0.2f}, 0.3 * std::sqrt(2.0)},    // into the slab, out of its top
        {"directional oblique", oblique, {2.5f, 0.93f, 1.0f}, 0.0},                     // over the slab
        {"directional oblique", oblique, {0.5f, 0.93f, 0.5f}, 0.5 * std::sqrt(2.0)},
        {"point inside the slab", {0.5f, 0.93f, 1.07f}, {3.0f, 0.93f, 1.07f}, 0.5},
        {"point inside the slab", {0.5f, 0.93f, 1.07f}, {0.25f, 0.93f, 1.07f}, 0.25},
        {"point inside the slab", {0.5f, 0.93f, 1.07f}, {3.0f, 0.93f, 1.87f}, 0.2 * std::sqrt(2.5 * 2.5 + 0.8 * 0.8)},
        {"point beyond the clear tets", {5.0f, 0.93f, 1.07f}, {3.0f, 0.93f, 1.07f}, 0.0},
        {"point beyond the clear tets", {5.0f, 0.93f, 1.07f}, {0.5f, 0.93f, 1.07f}, 0.5},
        {"headlight", {0, 0, 0}, {2.5f, 0.93f, 1.07f}, 1.0},
    };
    // --shadow-step 4: within one coarse sample, and sampled differently.
    std::vector<float> fine;
    size_t moved = 0;
    for (float step : {1.0f, 4.0f}) {
        s.shading.shadow_step = step;
        const double slack = std::exp(sigma * s.dt * step) - 1.0;
        for (const Case& c : cases) {
            const std::string kind = c.light;
            s.shading.point_light = kind.rfind("point", 0) == 0;
            s.shading.light = kind == "headlight" ? glm::vec3(0.0f) : c.at;
            const float got = shadow_cpu(scene, s, c.x);
            if (step == 1.0f) fine.push_back(got);
            else if (got != fine[size_t(&c - cases)]) ++moved;
            const std::string where = kind + " at (" + std::to_string(c.x.x) + ", " + std::to_string(c.x.y) + ", " +
                                      std::to_string(c.x.z) + "), shadow step " + std::to_string(step);
            if (c.in_slab == 0.0) {
                EXPECT_EQ(got, 1.0f) << where << ": the path misses the slab";
                continue;
            }
            const double expected = std::exp(-sigma * c.in_slab);
            EXPECT_NEAR(got, expected, expected * slack + 1e-5) << where << ": L = " << c.in_slab;
        }
    }
    EXPECT_GT(moved, 3u) << "a coarser shadow step samples the slab elsewhere";
}

TEST(Occlusion, IsNearOneByASmallBlobAndAnalyticInADenseRegionAndUnderItsFace) {
    // 4 x 4 x 4 unit cubes of tets, opacity 0.2 per unit at f = 1 falling to none at f = 0, seen
    // looking down (the hemisphere faces +z), 8 rays of 1.5. Inside a region where f = 1 every ray
    // crosses 1.5 units of it: exp(-sigma 1.5). Under the top face, at depth h, ray i of the
    // documented pattern (cos theta_i = 1 - (i + 1/2) / 8 from +z) crosses min(1.5, h / cos theta_i)
    // before it leaves the mesh. By a blob (f = 1 at one vertex, 0 at the others) little occludes.
    Cluster grid = tet_grid(4, 4, 4);
    FrameSettings s;
    s.dt = 0.01f;
    s.unit_distance = 1.0f;
    TransferFunction tf = constant_tf({1.0f, 1.0f, 1.0f}, 0.2f, 0.0f, 1.0f);
    tf.opacity = {{0.0f, 0.0f}, {1.0f, 0.2f}};
    s.tf = tabulate(tf);
    s.shading.ao_rays = 8;
    s.shading.ao_radius = 1.5f;
    const glm::vec3 down(0.0f, 0.0f, -1.0f);
    const double sigma = -std::log(0.8), one_sample = std::exp(sigma * s.dt) - 1.0;

    Scene dense = make_scene({grid}, {std::vector<float>(grid.points.size(), 1.0f)});
    const double inside = std::exp(-sigma * 1.5);
    const float deep = occlusion_cpu(dense, s, {2.1f, 1.9f, 2.05f}, down);
    EXPECT_NEAR(deep, inside, inside * one_sample + 1e-5) << "inside the dense region";
    const double h = 0.4;
    double under = 0.0;
    for (int i = 0; i < 8; ++i) under += std::exp(-sigma * std::min(1.5, h / (1.0 - (i + 0.5) / 8.0))) / 8.0;
    EXPECT_NEAR(occlusion_cpu(dense, s, {2.1f, 1.9f, float(4.0 - h)}, down), under, under * one_sample + 1e-5)
        << "0.4 under the top face";

    std::vector<float> blob(grid.points.size(), 0.0f);
    for (size_t p = 0; p < grid.points.size(); ++p)
        if (grid.points[p] == glm::vec3(2.0f)) blob[p] = 1.0f;
    Scene lone = make_scene({grid}, {blob});
    const float by_blob = occlusion_cpu(lone, s, {2.02f, 1.97f, 2.01f}, down);
    EXPECT_GT(by_blob, 0.85f) << "by a lone blob";
    std::printf("occlusion: %.4f inside, %.4f by the blob\n", deep, by_blob);
    EXPECT_LT(deep, by_blob - 0.1f) << "a dense region occludes more than a blob";
    s.shading.ao_rays = 0;
    EXPECT_EQ(occlusion_cpu(dense, s, {2.1f, 1.9f, 2.05f}, down), 1.0f) << "no rays: no occlusion";
}
