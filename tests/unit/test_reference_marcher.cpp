// The CPU reference marcher alone, so that the shared marcher source also runs under ASan and
// UBSan: against the VTK oracle on a mixed mesh, and the analytic slab on a box of tets.
#include "tests/gpu/render_check.h"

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
    FrameSettings s;
    s.width = s.height = 7;  // the central ray runs along grid edges and through vertices
    s.view.eye = {1.0f, 1.0f, 5.0f};
    s.view.look = {1.0f, 1.0f, 0.0f};
    s.view.up = {0.0f, 1.0f, 0.0f};
    s.view.fovy_deg = 10.0f;
    s.dt = 0.001f;
    s.unit_distance = 0.1f;
    s.termination = 1.0f;
    TransferFunction tf;
    tf.rgb = {{0.0f, 1.0f, 0.5f, 0.25f}, {2.0f, 1.0f, 0.5f, 0.25f}};
    tf.opacity = {{0.0f, 0.2f}, {2.0f, 0.2f}};
    s.tf = tabulate(tf, SM_TF_SIZE);
    std::vector<glm::vec4> image = composite(render_cpu(l.scene, s));
    double sigma = -std::log(1.0 - 0.2) / 0.1, h = std::tan(glm::radians(5.0));
    for (uint y = 0; y < s.height; ++y)
        for (uint x = 0; x < s.width; ++x) {
            double sx = (2 * (x + 0.5) / s.width - 1) * h, sy = (1 - 2 * (y + 0.5) / s.height) * h;
            double thickness = std::sqrt(1 + sx * sx + sy * sy);
            double one_sample = std::exp(-sigma * thickness) * (std::exp(sigma * s.dt) - 1.0);
            EXPECT_NEAR(image[y * s.width + x].w, 1.0 - std::exp(-sigma * thickness), one_sample + 1e-5) << "pixel " << x << ", " << y;
        }
    std::filesystem::remove_all(dir);
}
