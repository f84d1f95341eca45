// Checks of a cluster's shell and neighbours that do not trust the code that built them.
#pragma once

#include "renderer/mesh/cells.h"
#include "renderer/mesh/topology.h"
#include "tests/unit/xor_check.h"

#include <glm/geometric.hpp>

#include <map>
#include <utility>
#include <vector>

namespace sm {

// Directed shell edges a->b whose count differs from that of b->a. Zero for a closed, consistently
// oriented surface, whatever its genus and however many clusters touch it.
inline uint64_t unbalanced_shell_edges(const ClusterTopology& topo) {
    std::map<std::pair<uint, uint>, int> balance;
    for (const ShellTriangle& t : topo.shell) {
        for (uint k = 0; k < 3; ++k) {
            uint a = t.v[k], b = t.v[(k + 1) % 3];
            if (a < b) ++balance[{a, b}];
            else --balance[{b, a}];
        }
    }
    uint64_t bad = 0;
    for (const auto& [edge, count] : balance) bad += count != 0;
    return bad;
}

// Shell triangles whose normal does not point away from the centre of the element behind them.
inline uint64_t inward_shell_triangles(const Cluster& c, const ClusterTopology& topo) {
    uint64_t inward = 0;
    for (const ShellTriangle& t : topo.shell) {
        uint type = sm_element_type(t.element), e = sm_element_index(t.element);
        const uint* v = &c.cells[type][size_t(e) * SM_VERTEX_COUNT[type]];
        glm::dvec3 centre(0.0);
        for (uint k = 0; k < SM_VERTEX_COUNT[type]; ++k) centre += glm::dvec3(c.points[v[k]]) / double(SM_VERTEX_COUNT[type]);
        glm::dvec3 a(c.points[t.v[0]]), b(c.points[t.v[1]]), d(c.points[t.v[2]]);
        glm::dvec3 tri_centre = (a + b + d) / 3.0;
        inward += glm::dot(glm::cross(b - a, d - a), tri_centre - centre) <= 0.0;
    }
    return inward;
}

// The volume the shell encloses, by the divergence theorem.
inline double shell_volume(const Cluster& c, const ClusterTopology& topo) {
    double six_v = 0.0;
    for (const ShellTriangle& t : topo.shell) {
        glm::dvec3 a(c.points[t.v[0]]), b(c.points[t.v[1]]), d(c.points[t.v[2]]);
        six_v += glm::dot(a, glm::cross(b, d));
    }
    return six_v / 6.0;
}

// Walks every face the way the marcher does: across each interior face from the element's stored
// ids to the neighbour rebuilt from its record, and from each shell triangle (or quad pair) into
// the element behind it. Returns one line per failure, at most `limit`, and counts all of them.
inline std::vector<std::string> walk_all_faces(const Cluster& c, const ClusterTopology& topo, uint64_t& failures,
                                               size_t limit = 10) {
    std::vector<std::string> lines;
    failures = 0;
    auto fail = [&](const std::string& what) {
        ++failures;
        if (lines.size() < limit) lines.push_back(c.name + ": " + what);
    };
    auto ids_of = [&](uint code) { return &c.cells[sm_element_type(code)][size_t(sm_element_index(code)) * SM_VERTEX_COUNT[sm_element_type(code)]]; };
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (uint e = 0; e < c.cell_count(t); ++e) {
            uint v[8] = {};
            std::copy(ids_of(sm_encode_element(t, e)), ids_of(sm_encode_element(t, e)) + SM_VERTEX_COUNT[t], v);
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                uint next = topo.neighbors[t][size_t(e) * SM_FACE_COUNT[t] + f];
                if (next == SM_NO_ELEMENT) continue;
                uint K[4], out[8] = {};
                uint n = sm_entry_face(t, f, v, K);
                uint nt = sm_element_type(next), ne = sm_element_index(next);
                std::string where = "from element " + std::to_string(e) + " (type " + std::to_string(t) + ") face " +
                                    std::to_string(f) + " into element " + std::to_string(ne) + " (type " + std::to_string(nt) + ")";
                if (!rebuild(topo, nt, ne, K, n, out)) {
                    fail(where + ": the record rejected face " + ids_text(K, n));
                    continue;
                }
                std::string why = compare_ids(nt, ids_of(next), out);
                if (!why.empty()) fail(where + ": " + why);
            }
        }
    }
    for (size_t i = 0; i < topo.shell.size(); ++i) {
        uint K[4] = {SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT}, n = 3, out[8] = {};
        const ShellTriangle& tri = topo.shell[i];
        if (i < topo.shell_quad_triangles) {
            size_t first = i & ~size_t(1);
            sm_shell_quad(topo.shell[first], topo.shell[first + 1], K);
            n = 4;
        } else {
            std::copy(tri.v, tri.v + 3, K);
        }
        uint type = sm_element_type(tri.element), e = sm_element_index(tri.element);
        std::string where = "shell triangle " + std::to_string(i) + " into element " + std::to_string(e) + " (type " + std::to_string(type) + ")";
        if (!rebuild(topo, type, e, K, n, out)) {
            fail(where + ": the record rejected face " + ids_text(K, n));
            continue;
        }
        std::string why = compare_ids(type, ids_of(tri.element), out);
        if (!why.empty()) fail(where + ": " + why);
    }
    return lines;
}

}  // namespace sm
