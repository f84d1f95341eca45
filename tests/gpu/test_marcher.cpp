// The marcher's images: the CPU reference against VTK's own interpolation (tests/oracle), the GPU
// (lavapipe, validation on) against the CPU reference, a partitioned mesh against the whole one,
// and analytic cases.
#include "renderer/rank_renderer.h"
#include "tests/gpu/render_check.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace render_check;
namespace fs = std::filesystem;

namespace {

std::vector<glm::vec4> gpu_image(const Scene& scene, const FrameSettings& s) { return composite(gpu_lists(scene, s)); }

struct Case {
    const char* name;
    std::string path;
    const char* field;
};

class AgainstOracle : public testing::TestWithParam<int> {};

std::vector<Case> oracle_cases() {
    static std::string mixed = write_mixed_mesh(temp_dir());
    return {{"bluntfin_tet", shared + "/bluntfin_tet.vtu", "Density"},
            {"bluntfin_hex", shared + "/bluntfin_hex.vtu", "Density"},
            {"flange", shared + "/flange/flange_010.vtu", "T"},
            {"mixed_with_pyramids", mixed, "f"}};
}

}  // namespace

TEST_P(AgainstOracle, ReferenceMatchesVtkAndGpuMatchesReference) {
    Case c = oracle_cases()[size_t(GetParam())];
    Loaded l = load(c.path, c.field);
    FrameSettings s = settings_for(l.scene, l.field, 48);
    std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s));
    std::vector<glm::vec4> vtk = oracle_image(c.path, l.field, s);
    Difference d = compare(vtk, reference);
    EXPECT_GT(d.covered, 0.2) << c.name << ": the view misses the mesh";
    EXPECT_LE(d.mean, 1.0 / 255) << c.name << " reference vs VTK: " << describe(d, vtk, reference, s.width);
    EXPECT_LE(d.p99, 4.0 / 255) << c.name << " reference vs VTK: " << describe(d, vtk, reference, s.width);

    std::vector<glm::vec4> gpu = gpu_image(l.scene, s);
    Difference g = compare(reference, gpu);
    EXPECT_LE(g.max, 1.0 / 255) << c.name << " GPU vs reference: " << describe(g, reference, gpu, s.width);
}

INSTANTIATE_TEST_SUITE_P(Meshes, AgainstOracle, testing::Range(0, 4),
                         [](const testing::TestParamInfo<int>& i) { return std::string(oracle_cases()[size_t(i.param)].name); });

TEST(Marcher, PartitionedFlangeEqualsTheWholeOne) {
    // The first timestep of each series: the same solution, in one piece and in four. Most of the
    // flange then holds exactly the lowest value, which the transfer function makes transparent,
    // so what shows is the heated patch and its surroundings. (Later timesteps reach the early
    // termination opacity, which one segment stops at and four do not.)
    Loaded whole = load(shared + "/flange/flange.pvd", "T");
    Loaded parts = load(shared + "/flange/partitioned/flange_p4.pvd", "T");
    ASSERT_EQ(parts.scene.clusters.size(), 4u);
    for (glm::vec3 dir : {glm::vec3(1.0f, -0.8f, 0.6f), glm::vec3(-0.3f, 0.2f, -1.0f)}) {
        FrameSettings s = settings_for(whole.scene, whole.field, 48, dir);
        std::vector<glm::vec4> a = gpu_image(whole.scene, s), b = gpu_image(parts.scene, s);
        Difference d = compare(a, b);
        EXPECT_GT(d.covered, 0.05);
        EXPECT_LE(d.max, 1.0 / 255) << "4 clusters vs 1: " << describe(d, a, b, s.width);
    }
}

TEST(Marcher, RayStopsAfterAnOpaqueFragment) {
    // The partitioned flange, seen from outside, is crossed by many rays more than once, and at
    // a short unit distance many segments are opaque. Both samplers stop a ray after a fragment
    // that reaches the termination opacity (compositing leaves out what lies behind it) and take
    // every segment where there is none.
    Loaded l = load(shared + "/flange/partitioned/flange_p4.pvd", "T", {}, 30);
    FrameSettings s = settings_for(l.scene, l.field, 40);
    s.unit_distance /= 8.0f;
    for (Sampler sampler : {Sampler::March, Sampler::PointQuery}) {
        SCOPED_TRACE(sampler_name(sampler));
        FrameSettings all = s;
        all.termination = 1.0f;
        FragmentLists stopped = gpu_lists(l.scene, s, Traversal::Auto, sampler);
        FragmentLists every = gpu_lists(l.scene, all, Traversal::Auto, sampler);
        uint cut = 0;
        for (size_t p = 0; p < stopped.counts.size(); ++p) {
            ASSERT_LE(stopped.counts[p], every.counts[p]) << "pixel " << p;
            for (uint k = 0; k + 1 < stopped.counts[p]; ++k)
                EXPECT_LT(stopped.fragments[stopped.offsets[p] + k].rgba.w, s.termination) << "pixel " << p << ", fragment " << k;
            if (stopped.counts[p] == every.counts[p]) continue;
            cut += 1;
            EXPECT_GE(stopped.fragments[stopped.offsets[p] + stopped.counts[p] - 1].rgba.w, s.termination) << "pixel " << p;
        }
        EXPECT_GT(cut, 20u) << "rays that should have stopped behind an opaque fragment";
    }
}

TEST(Marcher, ConstantFieldInATetBoxGivesBeerLambert) {
    // A 2 x 2 x 1 box of Kuhn tets (cell size 0.5), f = 1, viewed straight down its 1-unit thickness.
    std::string dir = temp_dir();
    std::string path = write_tet_box(dir);
    Loaded l = load(path, "f");
    FrameSettings s = tet_box_view(15);
    s.list_mode = SM_LISTS_FIXED_MERGE;
    std::vector<glm::vec4> image = gpu_image(l.scene, s);
    std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s));
    for (uint y = 0; y < s.height; ++y)
        for (uint x = 0; x < s.width; ++x) {
            double one_sample;
            double expected = tet_box_alpha(s, x, y, one_sample);
            const glm::vec4& p = image[y * s.width + x];
            EXPECT_NEAR(p.w, expected, one_sample + 1e-5) << "pixel " << x << ", " << y;
            EXPECT_NEAR(p.x, p.w, 1e-5) << "pixel " << x << ", " << y;
            EXPECT_NEAR(p.y, 0.5 * p.w, 1e-5) << "pixel " << x << ", " << y;
            EXPECT_NEAR(reference[y * s.width + x].w, p.w, 1.0 / 255) << "pixel " << x << ", " << y;
        }
    fs::remove_all(dir);
}

TEST(Marcher, PhongOnALinearRampIsAnalyticAndTheReferenceAgrees) {
    // f = 1 + z through the tet box, so every sample's normal is +z, with a constant colour c and
    // opacity: each pixel is c' times its opacity, c' = min(c (ka + kd |n.l|) + ks |n.h|^shininess, 1),
    // h halfway between l and the way back along the pixel's ray (the contract's primary ray).
    std::string dir = temp_dir();
    Loaded l = load(write_tet_box(dir, true), "f");
    const glm::vec3 c(1.0f, 0.5f, 0.25f);
    const glm::vec3 lights[2] = {glm::vec3(0.0f), glm::vec3(std::sin(1.0f), 0.0f, std::cos(1.0f))};
    std::vector<FrameSettings> frames(2, tet_box_view(15));
    for (int i = 0; i < 2; ++i) {
        frames[size_t(i)].shading.model = SM_SHADING_PHONG;
        frames[size_t(i)].shading.light = lights[i];
    }
    std::vector<std::vector<glm::vec4>> images = gpu_images(l.scene, frames);
    for (int i = 0; i < 2; ++i) {
        const glm::vec3 light = lights[i];
        const FrameSettings& s = frames[size_t(i)];
        const std::vector<glm::vec4>& image = images[size_t(i)];
        std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s));
        const float h = std::tan(glm::radians(s.view.fovy_deg) / 2);
        for (uint y = 0; y < s.height; ++y)
            for (uint x = 0; x < s.width; ++x) {
                glm::vec3 d = glm::normalize(glm::vec3((2 * (x + 0.5f) / s.width - 1) * h, (1 - 2 * (y + 0.5f) / s.height) * h, -1.0f));
                glm::vec3 to_light = light == glm::vec3(0.0f) ? -d : light;
                float diffuse = std::abs(to_light.z), specular = std::pow(std::abs(glm::normalize(to_light - d).z), s.shading.shininess);
                glm::vec3 lit = glm::min(c * (s.shading.ambient + s.shading.diffuse * diffuse) + s.shading.specular * specular, glm::vec3(1.0f));
                const glm::vec4& p = image[y * s.width + x];
                std::string where = "pixel " + std::to_string(x) + ", " + std::to_string(y) + (light == glm::vec3(0.0f) ? ", headlight" : ", directional");
                ASSERT_GT(p.w, 0.5f) << where;
                EXPECT_NEAR(p.x, lit.x * p.w, 1e-4) << where;
                EXPECT_NEAR(p.y, lit.y * p.w, 1e-4) << where;
                EXPECT_NEAR(p.z, lit.z * p.w, 1e-4) << where;
                for (int k = 0; k < 4; ++k) EXPECT_NEAR(reference[y * s.width + x][k], p[k], 1.0 / 255) << where << " against the reference";
            }
    }
    fs::remove_all(dir);
}

TEST(Marcher, PhongOnRealMeshesMatchesTheReference) {
    // The lit marcher's CPU twin: the same shared source, within one level, on hexes and on mixed cells.
    static std::string mixed = write_mixed_mesh(temp_dir());
    for (const Case& c : {Case{"flange", shared + "/flange/flange_010.vtu", "T"}, Case{"mixed_with_pyramids", mixed, "f"}}) {
        Loaded l = load(c.path, c.field);
        FrameSettings s = settings_for(l.scene, l.field, 40);
        s.shading.model = SM_SHADING_PHONG;
        std::vector<glm::vec4> plain = gpu_image(l.scene, settings_for(l.scene, l.field, 40));
        std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s)), gpu = gpu_image(l.scene, s);
        Difference g = compare(reference, gpu);
        EXPECT_GT(g.covered, 0.2) << c.name;
        EXPECT_LE(g.max, 1.0 / 255) << c.name << " lit GPU vs reference: " << describe(g, reference, gpu, s.width);
        EXPECT_GT(compare(plain, gpu).max, 10.0 / 255) << c.name << ": lighting changed nothing";
        if (std::string(c.name) != "flange") continue;
        // Each traversal has its own lit variant of the marcher.
        for (Traversal t : {Traversal::Compute, Traversal::Pipeline}) {
            std::vector<glm::vec4> other = composite(gpu_lists(l.scene, s, t));
            Difference d = compare(reference, other);
            EXPECT_LE(d.max, 1.0 / 255) << c.name << " lit " << traversal_name(t) << " vs reference: " << describe(d, reference, other, s.width);
        }
    }
}

TEST(Marcher, ShadowsOfASlabOnARampAreAnalyticAndTheReferenceAgrees) {
    // f = 1 + z through the tet box, seen from above and lit from above (toward +z): the upper
    // half (f > 1.5) is black and absorbs (opacity 0.4 per 0.1), the lower half is coloured
    // (opacity 0.2 per 0.1). Each lower sample at height z gets the light that crosses the upper
    // half and its own half above z: T = exp(-sigma_up 0.5 - sigma_low (0.5 - z)). Every pixel is
    // the front-to-back sum of the contract's samples with that T, within a sample's worth.
    std::string dir = temp_dir();
    Loaded l = load(write_tet_box(dir, true), "f");
    const glm::vec3 c(1.0f, 0.5f, 0.25f);
    FrameSettings s = tet_box_view(9);
    TransferFunction tf = constant_tf(c, 0.2f, 1.0f, 2.0f);
    tf.rgb = {{1.0f, c.x, c.y, c.z}, {1.5f, c.x, c.y, c.z}, {1.5001f, 0, 0, 0}, {2.0f, 0, 0, 0}};
    tf.opacity = {{1.0f, 0.2f}, {1.5f, 0.2f}, {1.5001f, 0.4f}, {2.0f, 0.4f}};
    s.tf = tabulate(tf);
    s.shading.shadows = true;
    s.shading.light = {0.0f, 0.0f, 1.0f};
    FrameSettings unshadowed = s;
    unshadowed.shading.shadows = false;
    FrameSettings coarse = s;  // --shadow-step 3: the same T within a coarse sample
    coarse.shading.shadow_step = 3.0f;
    std::vector<std::vector<glm::vec4>> images = gpu_images(l.scene, {s, unshadowed, coarse});
    const std::vector<glm::vec4>&image = images[0], &plain = images[1], &coarse_image = images[2];
    std::vector<glm::vec4> reference = composite(render_cpu(l.scene, s)), coarse_reference = composite(render_cpu(l.scene, coarse));
    const double sigma_low = -std::log(0.8) / s.unit_distance, sigma_up = -std::log(0.6) / s.unit_distance;
    const double h = std::tan(glm::radians(double(s.view.fovy_deg)) / 2);
    for (uint y = 0; y < s.height; ++y)
        for (uint x = 0; x < s.width; ++x) {
            glm::dvec3 d = glm::normalize(glm::dvec3((2 * (x + 0.5) / s.width - 1) * h, (1 - 2 * (y + 0.5) / s.height) * h, -1.0));
            double rgb = 0, a = 0, slack = 0;  // the red channel; slack: a sample's worth
            for (int k = 0; 5.0 + k * s.dt * d.z >= 0.0; ++k) {
                double z = 5.0 + k * s.dt * d.z;
                if (z > 1.0) continue;
                bool low = z < 0.5;
                double alpha = 1.0 - std::pow(low ? 0.8 : 0.6, s.dt / s.unit_distance);
                double t = std::exp(-sigma_up * (1.0 - std::max(z, 0.5)) - sigma_low * std::max(0.5 - z, 0.0));
                double w = (1.0 - a) * alpha;
                rgb += low ? w * c.x * t : 0.0;
                slack = std::max(slack, w);
                a += w;
            }
            const double coarse_slack = slack + rgb * (std::exp((sigma_up + sigma_low) * 3.0 * s.dt) - 1.0);
            slack += rgb * (std::exp((sigma_up + sigma_low) * s.dt) - 1.0);
            const size_t i = y * s.width + x;
            const std::string where = "pixel " + std::to_string(x) + ", " + std::to_string(y);
            EXPECT_NEAR(image[i].x, rgb, slack + 1e-5) << where << ": shadowed red";
            EXPECT_NEAR(coarse_image[i].x, rgb, coarse_slack + 1e-5) << where << ": shadowed red, shadow step 3";
            EXPECT_LT(image[i].x, 0.9 * plain[i].x) << where << ": the slab shades the samples below it";
            EXPECT_NEAR(image[i].w, plain[i].w, 1e-4) << where << ": shadows change no opacity (the lit march has no tet shortcut)";
            for (int k = 0; k < 4; ++k) {
                EXPECT_NEAR(reference[i][k], image[i][k], 1.0 / 255) << where << " against the reference";
                EXPECT_NEAR(coarse_reference[i][k], coarse_image[i][k], 1.0 / 255) << where << " against the reference, shadow step 3";
            }
        }
    fs::remove_all(dir);
}

TEST(Marcher, ShadowsAndOcclusionOnRealMeshesMatchTheReference) {
    // The shadow and occlusion rays' CPU twin: a directional light, a point light inside the
    // volume, and ambient occlusion, on hexes and on mixed cells, with ray queries and, on the
    // flange, the compute traversal (which also lights the pipeline traversal's frames).
    static std::string mixed = write_mixed_mesh(temp_dir());
    for (const Case& c : {Case{"flange", shared + "/flange/flange_010.vtu", "T"}, Case{"mixed_with_pyramids", mixed, "f"}}) {
        Loaded l = load(c.path, c.field);
        std::vector<FrameSettings> frames(4, settings_for(l.scene, l.field, 24));
        const char* names[4] = {"plain", "directional shadows", "point light inside", "ambient occlusion"};
        for (int point = 0; point < 2; ++point) {
            FrameSettings& s = frames[size_t(1 + point)];
            s.shading.shadows = true;
            s.shading.point_light = point == 1;
            s.shading.light = point == 1 ? 0.5 * (l.scene.lo + l.scene.hi) : glm::dvec3(1.0, 2.0, 0.5);
        }
        frames[3].shading.ao_rays = 6;
        const bool flange = std::string(c.name) == "flange";
        std::vector<std::vector<glm::vec4>> gpu = gpu_images(l.scene, frames);
        std::vector<std::vector<glm::vec4>> compute = flange ? gpu_images(l.scene, {frames[1]}, Traversal::Compute) : gpu;
        for (size_t k = 1; k < frames.size(); ++k) {
            const std::string what = std::string(c.name) + ", " + names[k];
            const std::vector<glm::vec4>& image = gpu[k];
            std::vector<glm::vec4> reference = composite(render_cpu(l.scene, frames[k]));
            Difference g = compare(reference, image);
            EXPECT_GT(g.covered, 0.2) << what;
            EXPECT_LE(g.max, 1.0 / 255) << what << ": GPU vs reference: " << describe(g, reference, image, frames[k].width);
            EXPECT_GT(compare(gpu[0], image).max, 10.0 / 255) << what << ": changed nothing";
            if (!flange || k != 1) continue;
            Difference d = compare(reference, compute[0]);
            EXPECT_LE(d.max, 1.0 / 255) << what << ": compute vs reference: " << describe(d, reference, compute[0], frames[k].width);
        }
    }
}

TEST(Marcher, ShellFacingConventionOnOneTet) {
    // Outward shell triangles: the ray query culling front faces must find the face the ray
    // leaves by, and the backward query the face it entered by (docs/rendering-contract.md,
    // "Facing"). One tet, one ray through it: one fragment, whose depth is where the ray meets
    // the front face.
    Cluster c;
    c.name = "one tet";
    c.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    c.piece_points = {0, 1, 2, 3};
    c.cells[SM_TET] = {0, 1, 2, 3};
    canonicalize_cells(c);
    Scene scene = make_scene({c}, {{1.0f, 1.0f, 1.0f, 1.0f}});
    FrameSettings s;
    s.width = s.height = 1;
    s.view.eye = {0.2f, 0.2f, 3.0f};
    s.view.look = {0.2f, 0.2f, 0.0f};
    s.view.up = {0.0f, 1.0f, 0.0f};
    s.dt = 0.01f;
    s.list_mode = SM_LISTS_STORE;
    s.tf = tabulate(constant_tf({1.0f, 1.0f, 1.0f}, 0.5f));
    VulkanContext& ctx = vulkan();
    GpuMarcher m = create_gpu_marcher(ctx, scene);
    FragmentLists lists = render_gpu(m, scene, s);
    destroy_gpu_marcher(m);
    ASSERT_EQ(lists.counts[0], 1u) << "the ray through the tet should make one segment";
    // The front face is x + y + z = 1; straight down from z = 3 at (0.2, 0.2) it is met at z = 0.6.
    EXPECT_NEAR(lists.fragments[lists.offsets[0]].depth, 3.0 - 0.6, 1e-5);
    EXPECT_GT(lists.fragments[lists.offsets[0]].rgba.w, 0.0f);
}

TEST(Marcher, RayThroughFoldedCellsIsNotCutShort) {
    // On this ray motorBike's folded cells leave an entry and an exit face 3e-4 apart inside the
    // fluid; taking that entry cut the segment short (alpha 0.12 instead of 0.77).
    Loaded l = load(shared + "/motorBike_100.vtu", "p");
    FrameSettings s;
    s.width = s.height = 1;
    s.view.eye = {26.8748f, 12.7603f, 40.458f};
    s.view.look = {21.4555f, 10.2065f, 32.4512f};
    s.view.fovy_deg = 0.001f;
    s.dt = 0.046f;
    s.unit_distance = 0.26f;
    s.list_mode = SM_LISTS_STORE;
    TransferFunction tf = default_transfer_function(l.field.range[0], l.field.range[1]);
    tf.opacity = {{float(l.field.range[0]), 0.02f}, {float(l.field.range[1]), 0.02f}};
    s.tf = tabulate(tf);
    glm::vec4 reference = composite(render_cpu(l.scene, s))[0];
    glm::vec4 gpu = gpu_image(l.scene, s)[0];
    glm::vec4 vtk = oracle_image(shared + "/motorBike_100.vtu", "p", s, tf)[0];
    EXPECT_GT(vtk.w, 0.3f);
    EXPECT_NEAR(reference.w, vtk.w, 4.0 / 255) << "reference against VTK";
    EXPECT_NEAR(gpu.w, reference.w, 1.0 / 255) << "GPU against reference";
}

TEST(Marcher, RayThatCrossesABentQuadTwiceIsFollowed) {
    // On this ray (the bench's view of the flange at timestep 10, turned 54 degrees, pixel
    // (222, 208) of 512x512) a hexahedron's quad face is not planar: the ray enters the next
    // hexahedron by one of the quad's triangles and leaves it by the other, back into the first.
    // Where only faces other than the entry face were tried, the march took a near miss into a
    // wrong cell (alpha 0.48 against VTK's 0.93) or lost its way.
    const std::string file = shared + "/flange/flange_010.vtu";
    Loaded l = load(file, "T");
    FrameSettings s;
    s.width = s.height = 1;
    s.view.eye = {-0.0555304103f, 0.0400897264f, 0.119841792f};
    s.view.look = s.view.eye + glm::dvec3(glm::vec3(0.34747988f, -0.239394128f, -0.906613529f));
    s.view.fovy_deg = 0.001f;
    s.dt = 0.000153387643f;
    s.unit_distance = 0.00429039863f;
    s.list_mode = SM_LISTS_STORE;
    TransferFunction tf = default_transfer_function(273.0, 573.0);
    tf.opacity = {{273.0f, 0.0f}, {573.0f, 0.6f}};
    s.tf = tabulate(tf);
    FragmentLists reference_lists = render_cpu(l.scene, s);
    FragmentLists gpu_lists_ = gpu_lists(l.scene, s, Traversal::Compute);
    EXPECT_EQ(reference_lists.lost_segments, 0u);
    EXPECT_EQ(gpu_lists_.lost_segments, 0u);
    glm::vec4 reference = composite(reference_lists)[0];
    glm::vec4 gpu = composite(gpu_lists_)[0];
    glm::vec4 vtk = oracle_image(file, "T", s, tf)[0];
    EXPECT_GT(vtk.w, 0.8f);
    EXPECT_NEAR(reference.w, vtk.w, 4.0 / 255) << "reference against VTK";
    EXPECT_NEAR(gpu.w, reference.w, 1.0 / 255) << "GPU against reference";
}

// A session renders many frames with one marcher: its frame buffers are made at the first frame
// and grow only for a larger one, and every frame is the image a fresh marcher makes.
TEST(Marcher, FrameBuffersAreMadeOnceAndGrowOnlyForLargerFrames) {
    Loaded l = load(shared + "/flange/flange_010.vtu", "T");
    GpuMarcher m = create_gpu_marcher(vulkan(), l.scene);
    const FrameBuffers& t = m.targets;
    for (uint list_mode : {SM_LISTS_STORE, SM_LISTS_FIXED_MERGE}) {
        FrameSettings s = settings_for(l.scene, l.field, 48), small = settings_for(l.scene, l.field, 24);
        s.list_mode = small.list_mode = list_mode;
        render_gpu(m, l.scene, s);
        const VkBuffer counts = t.counts.buffer, fragments = t.fragments.buffer, packed = t.packed.buffer, frame = t.frame.buffer;
        for (const FrameSettings& again : {s, small, s}) {
            std::vector<glm::vec4> image = composite(render_gpu(m, l.scene, again));
            EXPECT_EQ(t.counts.buffer, counts);
            EXPECT_EQ(t.fragments.buffer, fragments);
            EXPECT_EQ(t.packed.buffer, packed);
            EXPECT_EQ(t.frame.buffer, frame);
            Difference d = compare(gpu_image(l.scene, again), image);
            EXPECT_EQ(d.max, 0.0) << again.width << "x" << again.height << ": " << describe(d, gpu_image(l.scene, again), image, again.width);
        }
        FrameSettings big = settings_for(l.scene, l.field, 96);
        big.list_mode = list_mode;
        Difference d = compare(gpu_image(l.scene, big), composite(render_gpu(m, l.scene, big)));
        EXPECT_EQ(d.max, 0.0) << "96x96 after 48x48";
        EXPECT_GE(t.counts.size, VkDeviceSize(96 * 96 * sizeof(uint)));
    }
    destroy_gpu_marcher(m);
}

// Read-ahead: values staged while frames render do not show until the swap, and then the frame
// is the one a marcher built on those values makes.
TEST(Marcher, StagedValuesShowOnlyAfterTheSwap) {
    Loaded last = load(shared + "/flange/flange.pvd", "T", {}, 10), first = load(shared + "/flange/flange.pvd", "T", {}, 0);
    FrameSettings s = settings_for(last.scene, last.field, 48);
    RankRenderer r;
    DeviceDescription device = pick_device(0, "");
    create_rank_renderer(r, last.scene, &device, Traversal::Auto, Sampler::March);
    FrameTimes times;
    std::vector<glm::vec4> before = composite(render_rank(r, last.scene, s, times));
    stage_values(r, first.scene.scalars);
    EXPECT_EQ(compare(before, composite(render_rank(r, last.scene, s, times))).max, 0.0) << "staged values must not show yet";
    swap_values(r, last.scene);
    std::vector<glm::vec4> after = composite(render_rank(r, last.scene, s, times)), expected = gpu_image(first.scene, s);
    Difference d = compare(expected, after);
    EXPECT_EQ(d.max, 0.0) << describe(d, expected, after, s.width);
    EXPECT_GT(compare(before, after).max, 10.0 / 255) << "timesteps 0 and 10 differ";
    destroy_rank_renderer(r);
}
