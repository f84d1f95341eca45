// Splitting pieces into clusters: METIS on a real mesh, and labels on a hand-built one.
#include "renderer/mesh/partition.h"
#include "renderer/mesh/progress.h"
#include "tests/unit/mesh_builder.h"
#include "tests/unit/shell_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>

using namespace sm;

namespace {

// Every cell as its sorted piece point ids, so cells can be compared across clusters.
std::vector<std::vector<uint>> cells_in_piece_ids(const std::vector<Cluster>& clusters) {
    std::vector<std::vector<uint>> cells;
    for (const Cluster& c : clusters)
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
            for (size_t i = 0; i < c.cells[t].size(); i += SM_VERTEX_COUNT[t]) {
                std::vector<uint> ids;
                for (uint k = 0; k < SM_VERTEX_COUNT[t]; ++k) ids.push_back(c.piece_points[c.cells[t][i + k]]);
                std::sort(ids.begin(), ids.end());
                cells.push_back(ids);
            }
    std::sort(cells.begin(), cells.end());
    return cells;
}

uint64_t shell_total(std::vector<Cluster> clusters) {
    uint64_t n = 0;
    for (Cluster& c : clusters) n += build_topology(c).shell.size();
    return n;
}

}  // namespace

TEST(Partition, MetisSplitsBluntfinIntoEightNonConvexClusters) {
    std::string path = std::string(SHELLMARCH_SHARED_DATA) + "/bluntfin_tet.vtu";
    Progress quiet(false);
    Dataset whole = load_dataset(path, {}, quiet);
    LoadOptions split;
    split.partition = 8;
    Dataset parts = load_dataset(path, split, quiet);
    ASSERT_EQ(whole.clusters.size(), 1u);
    ASSERT_EQ(parts.clusters.size(), 8u) << path;

    const Cluster& all = whole.clusters[0];
    std::vector<uint> local_of_piece_point(*std::max_element(all.piece_points.begin(), all.piece_points.end()) + 1);
    for (uint k = 0; k < all.piece_points.size(); ++k) local_of_piece_point.at(all.piece_points[k]) = k;
    uint64_t cells = 0;
    for (Cluster& c : parts.clusters) {
        EXPECT_GT(c.cell_count(), 0u) << c.name;
        cells += c.cell_count();
        // Points keep their positions through the renumbering.
        for (size_t k = 0; k < c.points.size(); k += 97)
            ASSERT_EQ(c.points[k], all.points[local_of_piece_point.at(c.piece_points[k])]) << c.name << " point " << k;
        ClusterTopology topo = build_topology(c);
        uint64_t failures = 0;
        for (const std::string& line : walk_all_faces(c, topo, failures)) ADD_FAILURE() << line;
        EXPECT_EQ(unbalanced_shell_edges(topo), 0u) << c.name;
    }
    EXPECT_EQ(cells, all.cell_count());
    EXPECT_EQ(cells_in_piece_ids(parts.clusters), cells_in_piece_ids(whole.clusters)) << "every cell in exactly one cluster";

    // Interfaces add each shared face to the shells of both clusters that meet there.
    uint64_t interface_triangles = shell_total(parts.clusters) - shell_total(whole.clusters);
    EXPECT_GT(interface_triangles, 0u);
    EXPECT_EQ(interface_triangles % 2, 0u);

    Dataset again = load_dataset(path, split, quiet);
    EXPECT_EQ(cells_in_piece_ids({again.clusters[3]}), cells_in_piece_ids({parts.clusters[3]})) << "METIS is deterministic";
}

TEST(Partition, InterfaceQuadsSplitAlikeOnBothSides) {
    // Shell triangles by piece ids: the whole mesh's shell, plus every interface triangle twice.
    std::string path = std::string(SHELLMARCH_SHARED_DATA) + "/bluntfin_hex.vtu";
    Progress quiet(false);
    LoadOptions split;
    split.partition = 4;
    auto triangles = [](Dataset ds) {
        std::map<std::array<uint, 3>, int> count;
        for (Cluster& c : ds.clusters)
            for (const ShellTriangle& t : build_topology(c).shell) {
                std::array<uint, 3> ids = {c.piece_points[t.v[0]], c.piece_points[t.v[1]], c.piece_points[t.v[2]]};
                std::sort(ids.begin(), ids.end());
                ++count[ids];
            }
        return count;
    };
    auto whole = triangles(load_dataset(path, {}, quiet));
    auto parts = triangles(load_dataset(path, split, quiet));
    uint64_t interface = 0;
    for (const auto& [ids, n] : parts) {
        if (whole.count(ids)) {
            EXPECT_EQ(n, 1) << "boundary triangle " << ids[0] << " " << ids[1] << " " << ids[2];
        } else {
            EXPECT_EQ(n, 2) << "interface triangle " << ids[0] << " " << ids[1] << " " << ids[2] << " is not shared";
            ++interface;
        }
    }
    EXPECT_GT(interface, 0u);
}

TEST(Partition, LabelsSplitAHexGrid) {
    Cluster whole = hex_grid(4, 2, 1);
    std::vector<uint> labels = {0, 0, 1, 1, 0, 0, 1, 1};  // x < 2 and x >= 2
    std::vector<Cluster> parts = split_cluster(whole, labels, 3);  // label 2 is empty: no cluster
    ASSERT_EQ(parts.size(), 2u);
    for (Cluster& c : parts) {
        EXPECT_EQ(c.cell_count(SM_HEX), 4u) << c.name;
        EXPECT_EQ(c.points.size(), 3u * 3u * 2u) << c.name;
        for (size_t k = 0; k < c.points.size(); ++k) EXPECT_EQ(c.points[k], whole.points[c.piece_points[k]]) << c.name;
        ClusterTopology topo = build_topology(c);
        EXPECT_EQ(topo.shell.size(), 2u * (2 * 4 + 2 * 2 + 2 * 2)) << c.name;  // a closed 2x2x1 box
        EXPECT_EQ(inward_shell_triangles(c, topo), 0u) << c.name;
    }
}

TEST(Partition, MoreClustersThanCellsIsAnError) {
    Cluster whole = hex_grid(2, 1, 1);
    EXPECT_THROW(metis_labels(whole, 3), InputError);
}
