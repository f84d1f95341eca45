#include "renderer/mesh/topology.h"

#include <algorithm>

namespace sm {
namespace {

struct FaceKey {
    uint ids[4];  // sorted vertex ids; a triangle ends in SM_NO_ELEMENT
    uint element;  // encoded
    uint face;
    bool operator<(const FaceKey& o) const { return std::lexicographical_compare(ids, ids + 4, o.ids, o.ids + 4); }
    bool same_face(const FaceKey& o) const { return std::equal(ids, ids + 4, o.ids); }
};

void outward_face(const uint* v, uint type, uint face, uint (&q)[4], uint& n) {
    n = sm_face_size(type, face);
    for (uint k = 0; k < n; ++k) q[k] = v[sm_face_vertex(type, face, k)];
}

}  // namespace

TetRecord tet_record(const uint* v) { return {v[0] ^ v[1] ^ v[2] ^ v[3]}; }
PyrRecord pyr_record(const uint* v) { return {v[0] ^ v[2], {v[1], v[3]}, v[4]}; }
WedRecord wed_record(const uint* v) { return {{v[2] ^ v[3], v[1] ^ v[5]}, {v[0], v[4]}}; }
HexRecord hex_record(const uint* v) {
    HexRecord h;
    std::copy(v, v + 8, h.v);
    return h;
}

ClusterTopology build_topology(const Cluster& cluster) {
    ClusterTopology topo;
    std::vector<FaceKey> keys;
    size_t nfaces = 0;
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) nfaces += size_t(cluster.cell_count(t)) * SM_FACE_COUNT[t];
    keys.reserve(nfaces);
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        topo.neighbors[t].assign(size_t(cluster.cell_count(t)) * SM_FACE_COUNT[t], SM_NO_ELEMENT);
        for (uint e = 0; e < cluster.cell_count(t); ++e) {
            const uint* v = &cluster.cells[t][size_t(e) * SM_VERTEX_COUNT[t]];
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                FaceKey key{{SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT}, sm_encode_element(t, e), f};
                uint n;
                outward_face(v, t, f, key.ids, n);
                std::sort(key.ids, key.ids + n);
                keys.push_back(key);
            }
        }
    }
    std::sort(keys.begin(), keys.end());

    std::vector<ShellTriangle> quads, triangles;
    auto add_shell = [&](const FaceKey& key) {
        uint t = sm_element_type(key.element), e = sm_element_index(key.element);
        const uint* v = &cluster.cells[t][size_t(e) * SM_VERTEX_COUNT[t]];
        uint q[4], n;
        outward_face(v, t, key.face, q, n);
        if (n == 3) {
            triangles.push_back({{q[0], q[1], q[2]}, key.element});
        } else {
            uint r = sm_quad_split(q);
            quads.push_back({{q[r], q[(r + 1) % 4], q[(r + 2) % 4]}, key.element});
            quads.push_back({{q[r], q[(r + 2) % 4], q[(r + 3) % 4]}, key.element});
        }
    };
    auto neighbor_slot = [&](const FaceKey& key) -> uint& {
        uint t = sm_element_type(key.element);
        return topo.neighbors[t][size_t(sm_element_index(key.element)) * SM_FACE_COUNT[t] + key.face];
    };
    for (size_t i = 0; i < keys.size();) {
        size_t j = i + 1;
        while (j < keys.size() && keys[j].same_face(keys[i])) ++j;
        if (j - i == 2 && keys[i].element != keys[i + 1].element) {
            neighbor_slot(keys[i]) = keys[i + 1].element;
            neighbor_slot(keys[i + 1]) = keys[i].element;
        } else {
            if (j - i > 2) ++topo.nonmanifold_faces;
            for (size_t k = i; k < j; ++k) add_shell(keys[k]);
        }
        i = j;
    }
    topo.shell_quad_triangles = uint(quads.size());
    topo.shell = std::move(quads);
    topo.shell.insert(topo.shell.end(), triangles.begin(), triangles.end());

    const auto& c = cluster.cells;
    for (size_t i = 0; i < c[SM_TET].size(); i += 4) topo.tets.push_back(tet_record(&c[SM_TET][i]));
    for (size_t i = 0; i < c[SM_PYR].size(); i += 5) topo.pyramids.push_back(pyr_record(&c[SM_PYR][i]));
    for (size_t i = 0; i < c[SM_WED].size(); i += 6) topo.wedges.push_back(wed_record(&c[SM_WED][i]));
    for (size_t i = 0; i < c[SM_HEX].size(); i += 8) topo.hexes.push_back(hex_record(&c[SM_HEX][i]));
    return topo;
}

MemoryReport& MemoryReport::operator+=(const MemoryReport& o) {
    vertices += o.vertices;
    scalars += o.scalars;
    connectivity += o.connectivity;
    shell += o.shell;
    elements_compact += o.elements_compact;
    elements_uncompacted += o.elements_uncompacted;
    return *this;
}

MemoryReport memory_report(const Cluster& cluster, const ClusterTopology& topo) {
    MemoryReport m;
    m.vertices = cluster.points.size() * sizeof(glm::vec3);
    m.scalars = cluster.points.size() * sizeof(float);
    for (const auto& n : topo.neighbors) m.connectivity += n.size() * sizeof(uint);
    m.shell = topo.shell.size() * sizeof(ShellTriangle);
    m.elements_compact = topo.tets.size() * sizeof(TetRecord) + topo.pyramids.size() * sizeof(PyrRecord) +
                         topo.wedges.size() * sizeof(WedRecord) + topo.hexes.size() * sizeof(HexRecord);
    for (const auto& ids : cluster.cells) m.elements_uncompacted += ids.size() * sizeof(uint);
    return m;
}

}  // namespace sm
