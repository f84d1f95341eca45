#include "renderer/mesh/cells.h"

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

void canonicalize(uint type, uint* ids) {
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

void orient_cells(Cluster& cluster, InputReport& report) {
    // Below this fraction of its size cubed an element has no volume to speak of.
    constexpr double degenerate_ratio = 1e-9;
    uint64_t inverted = 0, degenerate = 0, cells = cluster.cell_count();
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        uint nv = SM_VERTEX_COUNT[t];
        for (size_t i = 0; i < cluster.cells[t].size(); i += nv) {
            const uint* ids = &cluster.cells[t][i];
            double v = signed_volume(t, ids, cluster.points);
            double s = element_size(t, ids, cluster.points);
            if (std::abs(v) <= degenerate_ratio * s * s * s) ++degenerate;
            else if (v < 0.0) ++inverted;
        }
    }
    // A mesh written in the mirrored convention is inverted as a whole and is relabelled as a
    // whole. A few inverted cells in an otherwise positive mesh are folded, not mislabelled:
    // relabelling them alone would break the agreement between neighbours on shared faces.
    if (2 * inverted > cells) {
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
            for (size_t i = 0; i < cluster.cells[t].size(); i += SM_VERTEX_COUNT[t]) mirror(t, &cluster.cells[t][i]);
        inverted = cells - inverted - degenerate;
    }
    report.inverted_cells += inverted;
    report.degenerate_cells += degenerate;
}

void canonicalize_cells(Cluster& cluster) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (size_t i = 0; i < cluster.cells[t].size(); i += SM_VERTEX_COUNT[t]) canonicalize(t, &cluster.cells[t][i]);
    }
}

}  // namespace sm
