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
