// The XOR round trip and the shell on every real mesh: walk every face of every element the way
// the marcher will, and check that the rebuilt ids are the stored ones.
#include "renderer/mesh/progress.h"
#include "tests/unit/shell_check.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace sm;

class RealMesh : public testing::TestWithParam<const char*> {};

TEST_P(RealMesh, EveryFaceRebuildsItsNeighbourAndTheShellIsClosed) {
    std::string path = std::string(SHELLMARCH_SHARED_DATA) + "/" + GetParam();
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    ASSERT_FALSE(ds.clusters.empty()) << path;
    for (Cluster& c : ds.clusters) {
        ClusterTopology topo = build_topology(c);
        uint64_t failures = 0;
        for (const std::string& line : walk_all_faces(c, topo, failures)) ADD_FAILURE() << path << ": " << line;
        EXPECT_EQ(failures, 0u) << path << ", cluster " << c.name;

        // Outward as a whole: closed and consistently oriented, enclosing the cells' volume. Real
        // cells are too warped, folded or degenerate for a per-triangle test against the cell's
        // centre (motorBike fails it on 8% of its shell), so that test runs on hand-built meshes.
        // A face shared by three elements leaves three copies on the shell, which cannot balance.
        if (topo.nonmanifold_faces == 0) {
            EXPECT_EQ(unbalanced_shell_edges(topo), 0u) << path << ", cluster " << c.name << ": shell not closed";
        }
        double volume = 0.0;
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
            for (size_t i = 0; i < c.cells[t].size(); i += SM_VERTEX_COUNT[t]) volume += signed_volume(t, &c.cells[t][i], c.points);
        EXPECT_GT(volume, 0.0) << path << ", cluster " << c.name;
        EXPECT_NEAR(shell_volume(c, topo), volume, 1e-4 * std::abs(volume)) << path << ", cluster " << c.name;
    }
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealMesh,
                         testing::Values("bluntfin_tet.vtu", "bluntfin_hex.vtu", "disk_out_ref.ex2", "mug.e", "spx.vtk",
                                         "flange/flange.pvd", "flange/partitioned/flange_p4.pvd", "motorBike_100.vtu"),
                         [](const testing::TestParamInfo<const char*>& info) {
                             std::string name = info.param;
                             for (char& ch : name)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return name;
                         });
