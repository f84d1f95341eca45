#include "renderer/mesh/topology.h"

#include "renderer/mesh/cells.h"
#include "renderer/mesh/progress.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace sm {
namespace {

struct FaceKey {
    uint ids[4];  // sorted vertex ids; a triangle ends in SM_NO_ELEMENT
    uint element;  // encoded
    uint face;
    bool operator<(const FaceKey& o) const { return std::lexicographical_compare(ids, ids + 4, o.ids, o.ids + 4); }
    bool same_face(const FaceKey& o) const { return std::equal(ids, ids + 4, o.ids); }
};

const uint* cell_ids(const Cluster& c, uint code) {
    uint t = sm_element_type(code);
    return &c.cells[t][size_t(sm_element_index(code)) * SM_VERTEX_COUNT[t]];
}

uint outward_face(const uint* v, uint type, uint face, uint (&q)[4]) {
    uint n = sm_face_size(type, face);
    q[3] = SM_NO_ELEMENT;
    for (uint k = 0; k < n; ++k) q[k] = v[sm_face_vertex(type, face, k)];
    return n;
}

void sorted_face(const uint* v, uint type, uint face, uint (&q)[4]) {
    uint n = outward_face(v, type, face, q);
    std::sort(q, q + n);
}

// Whether two cells list their shared face in the same direction. Cells wound alike list it in
// opposite directions, so one of the two is wound the other way round.
bool same_direction(const Cluster& c, const FaceKey& a, const FaceKey& b) {
    uint qa[4], qb[4];
    uint n = outward_face(cell_ids(c, a.element), sm_element_type(a.element), a.face, qa);
    outward_face(cell_ids(c, b.element), sm_element_type(b.element), b.face, qb);
    uint k = sm_find(qb, n, qa[0]);
    return qb[(k + 1) % n] == qa[1];
}

// Calls visit(smallest vertex id, element, face) for every face of every cell.
template <class Visit>
void for_each_face(const Cluster& cluster, Visit visit) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (uint e = 0; e < cluster.cell_count(t); ++e) {
            const uint* v = &cluster.cells[t][size_t(e) * SM_VERTEX_COUNT[t]];
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                uint least = v[sm_face_vertex(t, f, 0)];
                for (uint k = 1; k < sm_face_size(t, f); ++k) least = std::min(least, v[sm_face_vertex(t, f, k)]);
                visit(least, sm_encode_element(t, e), f);
            }
        }
    }
}

// Per neighbour slot (as ClusterTopology::neighbors): how the neighbour across that face lists it.
enum Direction : uint8_t { opposite, same, unknown };
using SlotFlags = std::array<std::vector<uint8_t>, SM_ELEMENT_TYPES>;

// A face that repeats a vertex (a collapsed edge, as in a wedge written with two equal ids) has
// no direction to agree on.
bool collapsed(const FaceKey& key) {
    return key.ids[0] == key.ids[1] || key.ids[1] == key.ids[2] || (key.ids[3] != SM_NO_ELEMENT && key.ids[2] == key.ids[3]);
}

// Faces by their smallest vertex id, as (element, face) pairs: what match_faces walks.
struct FaceRef {
    uint element, face;
};
struct FaceBuckets {
    std::vector<size_t> start;          // per vertex id, and one past the last
    std::unique_ptr<FaceRef[]> faces;   // left unfilled until written: zeroing them cost as much as the rest
};

FaceBuckets face_buckets(const Cluster& cluster) {
    FaceBuckets b;
    b.start.assign(cluster.points.size() + 1, 0);
    for_each_face(cluster, [&](uint least, uint, uint) {
        if (least + size_t(1) >= b.start.size()) b.start.resize(least + size_t(2), 0);  // a test's cell past its points
        ++b.start[least + 1];
    });
    for (size_t i = 1; i < b.start.size(); ++i) b.start[i] += b.start[i - 1];
    b.faces.reset(new FaceRef[b.start.back()]);
    std::vector<size_t> next(b.start.begin(), b.start.end() - 1);
    for_each_face(cluster, [&](uint least, uint element, uint face) { b.faces[next[least]++] = {element, face}; });
    return b;
}

// Links every face that two cells share. Shared faces are found bucket by bucket, among the few
// faces whose smallest vertex is the same: sorting every cell's faces at once took a quarter of
// info's time on millions of cells, most of it the first touch of their keys' memory
// (docs/notes/2026-12-22-info-profile.md).
void match_faces(const Cluster& cluster, ClusterTopology& topo, SlotFlags& direction) {
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        topo.neighbors[t].assign(size_t(cluster.cell_count(t)) * SM_FACE_COUNT[t], SM_NO_ELEMENT);
        direction[t].assign(topo.neighbors[t].size(), unknown);
    }
    auto slot = [&](const FaceKey& key) {
        return size_t(sm_element_index(key.element)) * SM_FACE_COUNT[sm_element_type(key.element)] + key.face;
    };
    const FaceBuckets buckets = face_buckets(cluster);
    std::vector<FaceKey> keys;
    for (size_t v = 0; v + 1 < buckets.start.size(); ++v) {
        keys.clear();
        for (size_t k = buckets.start[v]; k < buckets.start[v + 1]; ++k) {
            const FaceRef f = buckets.faces[k];
            FaceKey key{{}, f.element, f.face};
            sorted_face(cell_ids(cluster, f.element), sm_element_type(f.element), f.face, key.ids);
            keys.push_back(key);
        }
        std::sort(keys.begin(), keys.end());
        for (size_t i = 0; i < keys.size();) {
            size_t j = i + 1;
            while (j < keys.size() && keys[j].same_face(keys[i])) ++j;
            if (j - i == 2 && keys[i].element != keys[i + 1].element) {
                const FaceKey &a = keys[i], &b = keys[i + 1];
                uint ta = sm_element_type(a.element), tb = sm_element_type(b.element);
                topo.neighbors[ta][slot(a)] = b.element;
                topo.neighbors[tb][slot(b)] = a.element;
                if (!collapsed(a)) direction[ta][slot(a)] = direction[tb][slot(b)] = same_direction(cluster, a, b) ? same : opposite;
            } else if (j - i > 2) {
                ++topo.nonmanifold_faces;
            }
            i = j;
        }
    }
}

// Unlinks the face element `code` shares with `other` through its face f, on both sides: no
// winding makes the two agree, so each sees the face as part of its shell.
void unlink(const Cluster& c, ClusterTopology& topo, uint code, uint f, uint other) {
    uint t = sm_element_type(code), to = sm_element_type(other);
    uint q[4], r[4];
    sorted_face(cell_ids(c, code), t, f, q);
    topo.neighbors[t][size_t(sm_element_index(code)) * SM_FACE_COUNT[t] + f] = SM_NO_ELEMENT;
    for (uint g = 0; g < SM_FACE_COUNT[to]; ++g) {
        uint& back = topo.neighbors[to][size_t(sm_element_index(other)) * SM_FACE_COUNT[to] + g];
        sorted_face(cell_ids(c, other), to, g, r);
        if (back == code && std::equal(q, q + 4, r)) back = SM_NO_ELEMENT;
    }
}

// Reverses a cell's winding by its mirror relabelling, which VTK interpolates identically, and
// moves its neighbour slots to the faces' new numbers.
void rewind(Cluster& c, ClusterTopology& topo, uint code) {
    uint t = sm_element_type(code), e = sm_element_index(code);
    uint* ids = &c.cells[t][size_t(e) * SM_VERTEX_COUNT[t]];
    uint old[8];
    std::copy(ids, ids + SM_VERTEX_COUNT[t], old);
    mirror(t, ids);
    canonicalize(t, ids);
    uint* slots = &topo.neighbors[t][size_t(e) * SM_FACE_COUNT[t]];
    uint old_slots[SM_MAX_FACES];
    std::copy(slots, slots + SM_FACE_COUNT[t], old_slots);
    for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
        uint q[4], r[4];
        sorted_face(ids, t, f, q);
        for (uint g = 0; g < SM_FACE_COUNT[t]; ++g) {
            sorted_face(old, t, g, r);
            if (std::equal(q, q + 4, r)) slots[f] = old_slots[g];
        }
    }
}

// Orientation from topology (docs/rendering-contract.md, "Orientation"): over each
// face-connected component, one winding propagated breadth first, so that neighbours list shared
// faces in opposite directions; then the component's signed volume chooses its sign. Folded cells
// agree with their neighbours and keep their winding.
void orient(Cluster& c, ClusterTopology& topo, const SlotFlags& direction) {
    // Below this fraction of its size cubed a cell has no volume to speak of.
    constexpr double degenerate_ratio = 1e-9;
    std::array<size_t, SM_ELEMENT_TYPES + 1> start{};
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) start[t + 1] = start[t] + c.cell_count(t);
    auto global = [&](uint code) { return start[sm_element_type(code)] + sm_element_index(code); };
    enum : uint8_t { unseen, keep, flip };
    std::vector<uint8_t> state(start.back(), unseen), unorientable(start.back(), 0);
    std::vector<int8_t> sign(start.back());  // of each cell's volume as read; 0 when degenerate
    std::vector<uint> queue;
    queue.reserve(start.back());
    for (uint t0 = 0; t0 < SM_ELEMENT_TYPES; ++t0) {
        for (uint e0 = 0; e0 < c.cell_count(t0); ++e0) {
            uint seed = sm_encode_element(t0, e0);
            if (state[global(seed)] != unseen) continue;
            size_t begin = queue.size();
            state[global(seed)] = keep;
            queue.push_back(seed);
            double sum = 0.0, size = 0.0;
            size_t flips = 0;
            for (size_t h = begin; h < queue.size(); ++h) {
                uint code = queue[h], t = sm_element_type(code);
                size_t g = global(code), base = size_t(sm_element_index(code)) * SM_FACE_COUNT[t];
                bool flipped = state[g] == flip;
                const uint* ids = cell_ids(c, code);
                double v = signed_volume(t, ids, c.points), s = element_size(t, ids, c.points);
                if (std::abs(v) <= degenerate_ratio * s * s * s) {
                    v = 0.0;
                    ++topo.degenerate_cells;
                }
                sign[g] = int8_t((v > 0.0) - (v < 0.0));
                sum += flipped ? -v : v;
                size += std::abs(v);
                flips += flipped;
                for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                    uint other = topo.neighbors[t][base + f];
                    if (other == SM_NO_ELEMENT || direction[t][base + f] == unknown) continue;
                    size_t go = global(other);
                    uint8_t want = (flipped != (direction[t][base + f] == same)) ? flip : keep;
                    if (state[go] == unseen) {
                        state[go] = want;
                        queue.push_back(other);
                    } else if (state[go] != want) {
                        unlink(c, topo, code, f, other);
                        unorientable[g] = unorientable[go] = 1;
                    }
                }
            }
            // A component whose volume cancels out (flat or folded onto itself) has no sign to
            // take from geometry: it keeps the winding most of its cells were written with.
            bool turn = std::abs(sum) > 1e-6 * size ? sum < 0.0 : 2 * flips > queue.size() - begin;
            for (size_t h = begin; h < queue.size(); ++h) {
                size_t g = global(queue[h]);
                if (turn) state[g] = state[g] == flip ? keep : flip;
                if ((state[g] == flip ? -sign[g] : sign[g]) < 0) ++topo.inverted_cells;
            }
        }
    }
    for (uint code : queue) {
        if (state[global(code)] != flip) continue;
        rewind(c, topo, code);
        ++topo.rewound[sm_element_type(code)];
    }
    for (uint8_t u : unorientable) topo.unorientable_cells += u;
}

void add_shell(const Cluster& c, uint code, uint face, std::vector<ShellTriangle>& quads, std::vector<ShellTriangle>& triangles) {
    uint q[4];
    uint n = outward_face(cell_ids(c, code), sm_element_type(code), face, q);
    if (n == 3) {
        triangles.push_back({{q[0], q[1], q[2]}, code});
    } else {
        uint r = sm_quad_split(q);
        quads.push_back({{q[r], q[(r + 1) % 4], q[(r + 2) % 4]}, code});
        quads.push_back({{q[r], q[(r + 2) % 4], q[(r + 3) % 4]}, code});
    }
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

ClusterTopology build_topology(Cluster& cluster) {
    ClusterTopology topo;
    {
        SlotFlags direction;
        match_faces(cluster, topo, direction);
        orient(cluster, topo, direction);
    }
    if (topo.unorientable_cells > 0)
        Progress::warn(cluster.name + ": " + std::to_string(topo.unorientable_cells) +
                       " cells share faces that no winding makes agree; those faces are drawn as the cluster's boundary");

    // The shell: every face without a neighbour, including the faces of three or more cells.
    std::vector<ShellTriangle> quads, triangles;
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        for (uint e = 0; e < cluster.cell_count(t); ++e) {
            for (uint f = 0; f < SM_FACE_COUNT[t]; ++f) {
                if (topo.neighbors[t][size_t(e) * SM_FACE_COUNT[t] + f] == SM_NO_ELEMENT)
                    add_shell(cluster, sm_encode_element(t, e), f, quads, triangles);
            }
        }
    }
    topo.shell_quad_triangles = uint(quads.size());
    topo.shell = std::move(quads);
    topo.shell.insert(topo.shell.end(), triangles.begin(), triangles.end());

    const auto& c = cluster.cells;
    topo.tets.reserve(cluster.cell_count(SM_TET));
    topo.pyramids.reserve(cluster.cell_count(SM_PYR));
    topo.wedges.reserve(cluster.cell_count(SM_WED));
    topo.hexes.reserve(cluster.cell_count(SM_HEX));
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
    traversal += o.traversal;
    return *this;
}

MemoryReport memory_report(const Cluster& cluster, const ClusterTopology& topo) {
    MemoryReport m;
    m.scalars = cluster.points.size() * sizeof(float);  // in the points' fourth words
    m.vertices = cluster.points.size() * SM_DEVICE_POINT_BYTES - m.scalars;
    for (const auto& n : topo.neighbors) m.connectivity += n.size() * sizeof(uint);
    m.shell = topo.shell.size() * sizeof(ShellTriangle);
    m.elements_compact = topo.tets.size() * sizeof(TetRecord) + topo.pyramids.size() * sizeof(PyrRecord) +
                         topo.wedges.size() * sizeof(WedRecord) + topo.hexes.size() * sizeof(HexRecord);
    for (const auto& ids : cluster.cells) m.elements_uncompacted += ids.size() * sizeof(uint);
    return m;
}

}  // namespace sm
