// Face matching, shells and XOR walks on hand-built meshes whose shells are counted on paper.
#include "renderer/mesh/topology.h"
#include "tests/unit/mesh_builder.h"
#include "tests/unit/shell_check.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace sm;

namespace {

// Everything that must hold for any well-formed cluster, with the context in the message.
void expect_sound(const Cluster& c, const ClusterTopology& topo, double volume) {
    EXPECT_EQ(unbalanced_shell_edges(topo), 0u) << c.name << ": the shell is not closed and consistently oriented";
    EXPECT_EQ(inward_shell_triangles(c, topo), 0u) << c.name;
    EXPECT_NEAR(shell_volume(c, topo), volume, 1e-9 * std::max(1.0, volume)) << c.name;
    EXPECT_EQ(topo.shell_quad_triangles % 2, 0u) << c.name;
    for (uint i = 0; i < topo.shell_quad_triangles; i += 2)
        EXPECT_EQ(topo.shell[i].element, topo.shell[i + 1].element) << c.name << ": quad pair " << i;
    uint64_t failures = 0;
    for (const std::string& line : walk_all_faces(c, topo, failures)) ADD_FAILURE() << line;
    EXPECT_EQ(failures, 0u);
    // Neighbours are mutual.
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
        for (uint e = 0; e < c.cell_count(t); ++e)
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                uint n = topo.neighbors[t][size_t(e) * SM_FACE_COUNT[t] + f];
                if (n == SM_NO_ELEMENT) continue;
                uint nt = sm_element_type(n), ne = sm_element_index(n);
                const uint* back = &topo.neighbors[nt][size_t(ne) * SM_FACE_COUNT[nt]];
                EXPECT_NE(std::find(back, back + SM_FACE_COUNT[nt], sm_encode_element(t, e)), back + SM_FACE_COUNT[nt])
                    << c.name << ": element " << e << " type " << t << " face " << f;
            }
}

uint64_t neighbor_slots(const ClusterTopology& topo) {
    uint64_t n = 0;
    for (const auto& ids : topo.neighbors)
        for (uint id : ids) n += id != SM_NO_ELEMENT;
    return n;
}

const std::vector<glm::vec3> unit_cube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

}  // namespace

TEST(Topology, SingleElementOfEachType) {
    struct Case {
        uint type;
        std::vector<glm::vec3> points;
        uint quad_halves, triangles;
        double volume;
    };
    std::vector<Case> cases = {
        {SM_TET, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 0, 4, 1.0 / 6.0},
        {SM_PYR, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}}, 2, 4, 1.0 / 3.0},
        // VTK's wedge: the base (0, 1, 2) faces away from (3, 4, 5).
        {SM_WED, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}}, 6, 2, 0.5},
        {SM_HEX, unit_cube, 12, 0, 1.0},
    };
    for (const Case& k : cases) {
        std::vector<uint> ids(SM_VERTEX_COUNT[k.type]);
        for (uint i = 0; i < ids.size(); ++i) ids[i] = i;
        Cluster c = make_cluster(k.points, {{k.type, ids}});
        c.name = "single type " + std::to_string(k.type);
        ClusterTopology topo = build_topology(c);
        EXPECT_EQ(topo.shell_quad_triangles, k.quad_halves) << c.name;
        EXPECT_EQ(topo.shell.size(), k.quad_halves + k.triangles) << c.name;
        EXPECT_EQ(neighbor_slots(topo), 0u) << c.name;
        expect_sound(c, topo, k.volume);
    }
}

TEST(Topology, TwoTetsShareOneFace) {
    Cluster c = make_cluster({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}}, {{SM_TET, {0, 1, 2, 3}}, {SM_TET, {0, 2, 1, 4}}});
    ClusterTopology topo = build_topology(c);
    EXPECT_EQ(topo.shell.size(), 6u);
    EXPECT_EQ(neighbor_slots(topo), 2u);
    expect_sound(c, topo, 2.0 / 6.0);
}

TEST(Topology, HexGrid) {
    Cluster c = hex_grid(3, 3, 3);
    ClusterTopology topo = build_topology(c);
    EXPECT_EQ(topo.shell_quad_triangles, 6u * 9u * 2u);
    EXPECT_EQ(topo.shell.size(), 6u * 9u * 2u);
    EXPECT_EQ(neighbor_slots(topo), 2u * 3u * (3u * 3u * 2u));  // 54 interior faces, two sides each
    expect_sound(c, topo, 27.0);
}

TEST(Topology, TetGrid) {
    Cluster c = tet_grid(3, 2, 2);
    ClusterTopology topo = build_topology(c);
    // Every boundary square is two triangles; interior faces: 6 per cube inside it plus the squares between cubes.
    uint boundary_squares = 2 * (3 * 2 + 3 * 2 + 2 * 2);
    EXPECT_EQ(topo.shell_quad_triangles, 0u);
    EXPECT_EQ(topo.shell.size(), 2u * boundary_squares);
    expect_sound(c, topo, 12.0);
}

TEST(Topology, CubeAsTwoWedges) {
    // Split along the plane through edges 1-5 and 3-7; each wedge's base faces away from its top.
    Cluster c = make_cluster(unit_cube, {{SM_WED, {0, 3, 1, 4, 7, 5}}, {SM_WED, {1, 3, 2, 5, 7, 6}}});
    ClusterTopology topo = build_topology(c);
    EXPECT_EQ(topo.shell_quad_triangles, 8u);             // four cube sides
    EXPECT_EQ(topo.shell.size() - topo.shell_quad_triangles, 4u);  // top and bottom, two triangles each
    EXPECT_EQ(neighbor_slots(topo), 2u);
    expect_sound(c, topo, 1.0);
}

TEST(Topology, MixedHexPyramidTetWedge) {
    // A cube; a pyramid on its top; a tet on one pyramid side; a wedge against the cube's x = 1 side.
    std::vector<glm::vec3> p = unit_cube;
    p.push_back({0.5f, 0.5f, 2.0f});   // 8: pyramid apex
    p.push_back({0.5f, -1.0f, 1.5f});  // 9: tet apex, beyond the pyramid's y = 0 side
    p.push_back({2, 0, 0});            // 10, 11: the wedge's far edge
    p.push_back({2, 0, 1});
    Cluster c = make_cluster(p, {{SM_HEX, {0, 1, 2, 3, 4, 5, 6, 7}},
                                 {SM_PYR, {4, 5, 6, 7, 8}},
                                 {SM_TET, {4, 5, 8, 9}},
                                 {SM_WED, {1, 2, 10, 5, 6, 11}}});
    ClusterTopology topo = build_topology(c);
    // Cube: 4 free sides. Wedge: 2 free quads, 2 triangles. Pyramid: 3 free sides. Tet: 3 free faces.
    EXPECT_EQ(topo.shell_quad_triangles, 2u * (4 + 2));
    EXPECT_EQ(topo.shell.size() - topo.shell_quad_triangles, 2u + 3u + 3u);
    EXPECT_EQ(neighbor_slots(topo), 2u * 3u);
    double tet = std::abs(signed_volume(SM_TET, c.cells[SM_TET].data(), c.points));
    expect_sound(c, topo, 1.0 + 1.0 / 3.0 + tet + 0.5);
}

TEST(Topology, FaceOfThreeTetsIsNonManifold) {
    Cluster c = make_cluster({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.2f, 0.2f, 2}},
                             {{SM_TET, {0, 1, 2, 3}}, {SM_TET, {0, 2, 1, 4}}, {SM_TET, {0, 1, 2, 5}}});
    ClusterTopology topo = build_topology(c);
    EXPECT_EQ(topo.nonmanifold_faces, 1u);
    EXPECT_EQ(neighbor_slots(topo), 0u);
    EXPECT_EQ(topo.shell.size(), 12u);
}

TEST(Memory, ReportCountsEveryBuffer) {
    Cluster c = make_cluster(unit_cube, {{SM_WED, {0, 3, 1, 4, 7, 5}}, {SM_WED, {1, 3, 2, 5, 7, 6}}});
    ClusterTopology topo = build_topology(c);
    MemoryReport m = memory_report(c, topo);
    EXPECT_EQ(m.vertices + m.scalars, 8u * SM_DEVICE_POINT_BYTES);  // a point and its value share 16 bytes
    EXPECT_EQ(m.scalars, 8u * 4u);
    EXPECT_EQ(m.connectivity, 2u * 5u * 4u);
    EXPECT_EQ(m.shell, topo.shell.size() * 16u);
    EXPECT_EQ(m.elements_compact, 2u * 16u);
    EXPECT_EQ(m.elements_uncompacted, 2u * 24u);
}
