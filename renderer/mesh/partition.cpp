#include "renderer/mesh/partition.h"

#include <metis.h>

#include <algorithm>
#include <cstring>
#include <numeric>

namespace sm {
namespace {

// A float's bits as an unsigned key in the float's own order (-0 and +0 alike).
uint32_t order_key(float x) {
    uint32_t b;
    x += 0.0f;
    std::memcpy(&b, &x, sizeof b);
    return (b & 0x80000000u) ? ~b : (b | 0x80000000u);
}

// A point's position as keys in the order of its coordinates, and its id in the piece.
struct PositionKey {
    uint32_t k[3];
    uint id;
};

// Z-order of positions, then ids: a total order that depends on positions alone wherever they
// differ, and keeps points that are close in space close in memory.
bool z_less(const PositionKey& a, const PositionKey& b) {
    uint axis = 0;
    uint32_t top = a.k[0] ^ b.k[0];
    for (uint k = 1; k < 3; ++k) {
        uint32_t x = a.k[k] ^ b.k[k];
        if (top < x && top < (top ^ x)) {
            axis = k;
            top = x;
        }
    }
    return top != 0 ? a.k[axis] < b.k[axis] : a.id < b.id;
}

}  // namespace

std::vector<uint> metis_labels(const Cluster& whole, uint parts) {
    uint64_t ne = whole.cell_count();
    if (parts > ne)
        throw InputError(whole.name + ": cannot split " + std::to_string(ne) + " cells into " + std::to_string(parts) + " clusters");
    std::vector<idx_t> eptr{0}, eind;
    eind.reserve(whole.cells[0].size() + whole.cells[1].size() + whole.cells[2].size() + whole.cells[3].size());
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (uint id : whole.cells[t]) eind.push_back(idx_t(id));
        for (uint i = 0; i < whole.cell_count(t); ++i) eptr.push_back(eptr.back() + idx_t(SM_VERTEX_COUNT[t]));
    }
    idx_t n_elements = idx_t(ne), n_nodes = idx_t(whole.points.size()), ncommon = 3, nparts = idx_t(parts), objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_NUMBERING] = 0;
    std::vector<idx_t> epart(ne), npart(whole.points.size());
    int status = METIS_PartMeshDual(&n_elements, &n_nodes, eptr.data(), eind.data(), nullptr, nullptr, &ncommon,
                                    &nparts, nullptr, options, &objval, epart.data(), npart.data());
    if (status != METIS_OK)
        throw std::runtime_error(whole.name + ": METIS could not partition the mesh (status " + std::to_string(status) + ")");
    return std::vector<uint>(epart.begin(), epart.end());
}

std::vector<Cluster> split_cluster(const Cluster& whole, const std::vector<uint>& labels, uint parts) {
    if (labels.size() != whole.cell_count()) throw std::logic_error("split_cluster: one label per cell expected");
    // Cells of each part in their original order, by a counting sort on the label.
    std::vector<uint64_t> start(parts + 1, 0);
    for (uint l : labels) ++start[l + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<uint64_t> order(labels.size()), fill(start.begin(), start.end() - 1);
    for (uint64_t g = 0; g < labels.size(); ++g) order[fill[labels[g]]++] = g;
    std::array<uint64_t, SM_ELEMENT_TYPES + 1> type_start{};
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) type_start[t + 1] = type_start[t] + whole.cell_count(t);

    std::vector<Cluster> clusters;
    std::vector<uint> remap(whole.points.size(), SM_NO_ELEMENT);
    for (uint p = 0; p < parts; ++p) {
        if (start[p] == start[p + 1]) continue;
        Cluster c;
        c.name = parts == 1 ? whole.name : whole.name + " part " + std::to_string(p);
        c.piece = whole.piece;
        auto cell_ids = [&](uint64_t g, uint& t) {
            t = 0;
            while (g >= type_start[t + 1]) ++t;
            return &whole.cells[t][(g - type_start[t]) * SM_VERTEX_COUNT[t]];
        };
        // Local ids follow the points' positions, so that a quad shared with another cluster, of
        // this piece or of another piece or block, splits along the same diagonal on both sides
        // (sm_quad_split picks it by smallest id); equal positions go by the piece's ids.
        std::vector<uint> used;
        for (uint64_t k = start[p]; k < start[p + 1]; ++k) {
            uint t;
            const uint* ids = cell_ids(order[k], t);
            for (uint v = 0; v < SM_VERTEX_COUNT[t]; ++v) {
                if (remap[ids[v]] == SM_NO_ELEMENT) {
                    remap[ids[v]] = 0;
                    used.push_back(ids[v]);
                }
            }
        }
        std::vector<PositionKey> by_position;
        by_position.reserve(used.size());
        for (uint id : used) {
            const glm::vec3& x = whole.points[id];
            by_position.push_back({{order_key(x.x), order_key(x.y), order_key(x.z)}, id});
        }
        std::sort(by_position.begin(), by_position.end(), z_less);
        for (size_t i = 0; i < used.size(); ++i) used[i] = by_position[i].id;
        for (uint id : used) {
            remap[id] = uint(c.points.size());
            c.points.push_back(whole.points[id]);
            c.piece_points.push_back(whole.piece_points.empty() ? id : whole.piece_points[id]);
        }
        for (uint64_t k = start[p]; k < start[p + 1]; ++k) {
            uint t;
            const uint* ids = cell_ids(order[k], t);
            for (uint v = 0; v < SM_VERTEX_COUNT[t]; ++v) c.cells[t].push_back(remap[ids[v]]);
        }
        for (uint id : used) remap[id] = SM_NO_ELEMENT;
        clusters.push_back(std::move(c));
    }
    return clusters;
}

}  // namespace sm
