#include "renderer/bvh.h"

#include <algorithm>
#include <functional>
#include <stdexcept>

namespace sm {
namespace {

struct Item {
    glm::vec3 lo, hi, centre;
    uint index;
};

using MakeLeaf = std::function<void(BvhNode& leaf, const Item* items, size_t count)>;

float half_area(glm::vec3 lo, glm::vec3 hi) {
    glm::vec3 d = glm::max(hi - lo, glm::vec3(0.0f));
    return d.x * d.y + d.y * d.z + d.z * d.x;
}

// Where items[begin, end) split: the binned surface area heuristic (Wald 2007), 16 planes per
// axis across the centres' extent [clo, chi], the one that minimises the sum over both sides of
// their box's area times their count, which is what a ray's expected visits cost. A median split
// where the centres coincide, and from depth MEDIAN_DEPTH on, so that the tree fits the search's stack.
constexpr int SAH_BINS = 16;
constexpr uint MEDIAN_DEPTH = 40;

size_t split(std::vector<Item>& items, size_t begin, size_t end, glm::vec3 clo, glm::vec3 chi, uint depth) {
    struct Bin {
        glm::vec3 lo{3.0e38f}, hi{-3.0e38f};
        size_t count = 0;
    };
    auto bin_of = [&](const Item& it, int axis) {
        float u = (it.centre[axis] - clo[axis]) / (chi[axis] - clo[axis]);
        return std::min(int(u * float(SAH_BINS)), SAH_BINS - 1);
    };
    float best = 3.0e38f;
    int best_axis = -1, best_bin = 0;
    for (int axis = 0; axis < 3 && depth < MEDIAN_DEPTH; ++axis) {
        if (!(chi[axis] > clo[axis])) continue;
        Bin bins[SAH_BINS];
        for (size_t i = begin; i < end; ++i) {
            Bin& b = bins[bin_of(items[i], axis)];
            b.lo = glm::min(b.lo, items[i].lo);
            b.hi = glm::max(b.hi, items[i].hi);
            ++b.count;
        }
        float right_cost[SAH_BINS] = {};
        Bin right;
        for (int k = SAH_BINS - 1; k > 0; --k) {
            right.lo = glm::min(right.lo, bins[k].lo);
            right.hi = glm::max(right.hi, bins[k].hi);
            right.count += bins[k].count;
            right_cost[k] = right.count ? half_area(right.lo, right.hi) * float(right.count) : 0.0f;
        }
        Bin left;
        for (int k = 1; k < SAH_BINS; ++k) {
            left.lo = glm::min(left.lo, bins[k - 1].lo);
            left.hi = glm::max(left.hi, bins[k - 1].hi);
            left.count += bins[k - 1].count;
            if (left.count == 0 || left.count == end - begin) continue;
            float cost = half_area(left.lo, left.hi) * float(left.count) + right_cost[k];
            if (cost < best) {
                best = cost;
                best_axis = axis;
                best_bin = k;
            }
        }
    }
    if (best_axis >= 0) {
        auto mid = std::partition(items.begin() + long(begin), items.begin() + long(end),
                                  [&](const Item& it) { return bin_of(it, best_axis) < best_bin; });
        return size_t(mid - items.begin());
    }
    glm::vec3 extent = chi - clo;
    int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    size_t mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + long(begin), items.begin() + long(mid), items.begin() + long(end),
                     [axis](const Item& a, const Item& b) { return a.centre[axis] < b.centre[axis]; });
    return mid;
}

// Fills nodes[at] for items[begin, end), at `depth`, appending the nodes below it; returns the
// depth below.
uint build(std::vector<BvhNode>& nodes, uint at, std::vector<Item>& items, size_t begin, size_t end, size_t leaf_size,
           const MakeLeaf& make_leaf, uint depth = 0) {
    glm::vec3 lo(3.0e38f), hi(-3.0e38f), clo(3.0e38f), chi(-3.0e38f);
    for (size_t i = begin; i < end; ++i) {
        lo = glm::min(lo, items[i].lo);
        hi = glm::max(hi, items[i].hi);
        clo = glm::min(clo, items[i].centre);
        chi = glm::max(chi, items[i].centre);
    }
    if (begin == end) lo = hi = glm::vec3(0.0f);  // a cluster without a shell: an empty leaf
    nodes[at].lo = lo;
    nodes[at].hi = hi;
    if (end - begin <= leaf_size) {
        make_leaf(nodes[at], items.data() + begin, end - begin);
        return 0;
    }
    size_t mid = split(items, begin, end, clo, chi, depth);
    uint first = uint(nodes.size());
    nodes.resize(nodes.size() + 2);
    nodes[at].first = first;
    nodes[at].count = SM_BVH_INNER;
    uint left = build(nodes, first, items, begin, mid, leaf_size, make_leaf, depth + 1);
    uint right = build(nodes, first + 1, items, mid, end, leaf_size, make_leaf, depth + 1);
    return 1 + std::max(left, right);
}

}  // namespace

ShellBvh build_shell_bvh(const Scene& scene) {
    ShellBvh bvh;
    bvh.nodes.resize(1);  // the top level's root, filled last
    uint deepest = 0;
    for (uint c = 0; c < scene.clusters.size(); ++c) {
        const std::vector<glm::vec3>& p = scene.clusters[c].points;
        const std::vector<ShellTriangle>& shell = scene.topology[c].shell;
        std::vector<Item> items(shell.size());
        for (uint i = 0; i < shell.size(); ++i) {
            glm::vec3 a = p.at(shell[i].v[0]), b = p.at(shell[i].v[1]), e = p.at(shell[i].v[2]);
            glm::vec3 lo = glm::min(a, glm::min(b, e)), hi = glm::max(a, glm::max(b, e));
            items[i] = {lo, hi, 0.5f * (lo + hi), i};
        }
        uint root = uint(bvh.nodes.size());
        bvh.cluster_roots.push_back(root);
        bvh.nodes.emplace_back();
        MakeLeaf leaf = [&](BvhNode& n, const Item* it, size_t count) {
            n.first = uint(bvh.triangles.size());
            n.count = uint(count);
            for (size_t k = 0; k < count; ++k) {
                const ShellTriangle& s = shell[it[k].index];
                bvh.triangles.push_back({p[s.v[0]], c, p[s.v[1]], it[k].index, p[s.v[2]], 0u});
            }
        };
        deepest = std::max(deepest, build(bvh.nodes, root, items, 0, items.size(), SM_BVH_LEAF, leaf));
    }
    std::vector<Item> clusters(scene.clusters.size());
    for (uint c = 0; c < clusters.size(); ++c) {
        const BvhNode& root = bvh.nodes[bvh.cluster_roots[c]];
        clusters[c] = {root.lo, root.hi, 0.5f * (root.lo + root.hi), c};
    }
    MakeLeaf link = [&](BvhNode& n, const Item* it, size_t count) {
        n.first = count == 1 ? bvh.cluster_roots[it[0].index] : 0u;
        n.count = count == 1 ? SM_BVH_LINK : 0u;
    };
    uint top = build(bvh.nodes, 0, clusters, 0, clusters.size(), 1, link);
    if (top + deepest + 2 > SM_BVH_STACK) throw std::length_error("the shell BVH is deeper than its search's stack");
    return bvh;
}

ElementBvh build_element_bvh(const Scene& scene) {
    ElementBvh bvh;
    struct Source {
        uint cluster, type, index;
    };
    std::vector<Source> sources;
    std::vector<Item> items;
    for (uint c = 0; c < scene.clusters.size(); ++c) {
        const Cluster& cl = scene.clusters[c];
        for (uint type = 0; type < SM_ELEMENT_TYPES; ++type)
            for (uint e = 0; e < cl.cell_count(type); ++e) {
                glm::vec3 lo(3.0e38f), hi(-3.0e38f);
                for (uint k = 0; k < SM_VERTEX_COUNT[type]; ++k) {
                    glm::vec3 p = cl.points.at(cl.cells[type][e * SM_VERTEX_COUNT[type] + k]);
                    lo = glm::min(lo, p);
                    hi = glm::max(hi, p);
                }
                items.push_back({lo, hi, 0.5f * (lo + hi), uint(sources.size())});
                sources.push_back({c, type, e});
            }
    }
    MakeLeaf leaf = [&](BvhNode& n, const Item* it, size_t count) {
        n.first = uint(bvh.elements.size());
        n.count = uint(count);
        for (size_t k = 0; k < count; ++k) {
            const Source& src = sources[it[k].index];
            const std::vector<uint>& cells = scene.clusters[src.cluster].cells[src.type];
            bvh.elements.push_back({src.cluster, src.type, uint(bvh.ids.size())});
            const size_t from = size_t(src.index) * SM_VERTEX_COUNT[src.type];
            bvh.ids.insert(bvh.ids.end(), cells.begin() + long(from), cells.begin() + long(from + SM_VERTEX_COUNT[src.type]));
        }
    };
    bvh.nodes.resize(1);
    if (build(bvh.nodes, 0, items, 0, items.size(), SM_BVH_LEAF, leaf) + 1 > SM_BVH_STACK)
        throw std::length_error("the element BVH is deeper than its search's stack");
    return bvh;
}

}  // namespace sm
