#include "renderer/mesh/cells.h"

#include "renderer/mesh/topology.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace sm {

uint64_t Cluster::cell_count() const {
    uint64_t n = 0;
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) n += cell_count(t);
    return n;
}

double signed_volume(uint type, const uint* ids, const std::vector<glm::vec3>& points) {
    if (type == SM_TET) {  // the faces' sum below, in one determinant
        glm::dvec3 a(points[ids[0]]);
        return glm::dot(glm::dvec3(points[ids[1]]) - a, glm::cross(glm::dvec3(points[ids[2]]) - a, glm::dvec3(points[ids[3]]) - a)) / 6.0;
    }
    glm::dvec3 c(0.0);
    for (uint k = 0; k < SM_VERTEX_COUNT[type]; ++k) c += glm::dvec3(points[ids[k]]);
    c /= double(SM_VERTEX_COUNT[type]);
    auto p = [&](uint id) { return glm::dvec3(points[id]) - c; };
    auto tri = [&](uint a, uint b, uint d) { return glm::dot(p(a), glm::cross(p(b), p(d))); };
    double six_v = 0.0;
    for (uint f = 0; f < SM_FACE_COUNT[type]; ++f) {
        uint q[4];
        uint n = sm_face_size(type, f);
        for (uint k = 0; k < n; ++k) q[k] = ids[sm_face_vertex(type, f, k)];
        if (n == 3) {
            six_v += tri(q[0], q[1], q[2]);
        } else {
            uint r = sm_quad_split(q);
            six_v += tri(q[r], q[(r + 1) % 4], q[(r + 2) % 4]) + tri(q[r], q[(r + 2) % 4], q[(r + 3) % 4]);
        }
    }
    return six_v / 6.0;
}

double element_size(uint type, const uint* ids, const std::vector<glm::vec3>& points) {
    glm::vec3 lo = points[ids[0]], hi = lo;
    for (uint k = 1; k < SM_VERTEX_COUNT[type]; ++k) {
        lo = glm::min(lo, points[ids[k]]);
        hi = glm::max(hi, points[ids[k]]);
    }
    glm::vec3 d = hi - lo;
    return std::max({d.x, d.y, d.z});
}

void mirror(uint type, uint* ids) {
    // Swaps the parametric r and s axes.
    switch (type) {
        case SM_TET: std::swap(ids[1], ids[2]); break;
        case SM_PYR: std::swap(ids[1], ids[3]); break;
        case SM_WED: std::swap(ids[1], ids[2]); std::swap(ids[4], ids[5]); break;
        case SM_HEX: std::swap(ids[1], ids[3]); std::swap(ids[5], ids[7]); break;
    }
}

namespace {

// Whether a wedge's XOR record rebuilds exactly its ids from each of its faces, entered at any
// of the face's corners. Always so for six distinct ids; a wedge that repeats an id (an edge
// collapsed, as OpenFOAM's polyhedron decomposition writes them) rebuilds only in some orders.
bool wedge_rebuilds(const uint* ids) {
    uint v[8] = {ids[0], ids[1], ids[2], ids[3], ids[4], ids[5]};
    WedRecord r = wed_record(v);
    for (uint f = 0; f < SM_FACE_COUNT[SM_WED]; ++f) {
        uint n = sm_face_size(SM_WED, f);
        for (uint start = 0; start < n; ++start) {
            uint K[4] = {SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT}, out[8] = {};
            for (uint k = 0; k < n; ++k) K[k] = v[sm_face_vertex(SM_WED, f, (start + k) % n)];
            if (!sm_wed_vertices(r, K, n, out) || !std::equal(v, v + 6, out)) return false;
        }
    }
    return true;
}

bool repeats_an_id(const uint* ids, uint n) {
    for (uint i = 0; i < n; ++i)
        for (uint j = i + 1; j < n; ++j)
            if (ids[i] == ids[j]) return true;
    return false;
}

}  // namespace

void canonicalize(uint type, uint* ids) {
    if (type == SM_WED && repeats_an_id(ids, 6) && !wedge_rebuilds(ids)) {
        // The wedge's rotations: three turns of its triangles, each with or without the half
        // turn that swaps them.
        const uint turns[6][6] = {{0, 1, 2, 3, 4, 5}, {1, 2, 0, 4, 5, 3}, {2, 0, 1, 5, 3, 4},
                                  {3, 5, 4, 0, 2, 1}, {4, 3, 5, 1, 0, 2}, {5, 4, 3, 2, 1, 0}};
        uint v[6];
        std::copy(ids, ids + 6, v);
        for (const auto& turn : turns) {
            for (uint k = 0; k < 6; ++k) ids[k] = v[turn[k]];
            if (wedge_rebuilds(ids)) return;
        }
        std::copy(v, v + 6, ids);
    }
    if (type == SM_TET) {
        uint v[8] = {ids[0], ids[1], ids[2], ids[3]};
        sm_tet_canonical(v);
        std::copy(v, v + 4, ids);
    }
    if (type == SM_PYR && ids[0] > ids[2]) {
        std::swap(ids[0], ids[2]);
        std::swap(ids[1], ids[3]);
    }
}

void canonicalize_cells(Cluster& cluster) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (size_t i = 0; i < cluster.cells[t].size(); i += SM_VERTEX_COUNT[t]) canonicalize(t, &cluster.cells[t][i]);
    }
}

}  // namespace sm
