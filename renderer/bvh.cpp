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

// Fills nodes[at] for items[begin, end), appending the nodes below it; returns the depth below.
uint build(std::vector<BvhNode>& nodes, uint at, std::vector<Item>& items, size_t begin, size_t end, size_t leaf_size,
           const MakeLeaf& make_leaf) {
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
    glm::vec3 extent = chi - clo;
    int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    size_t mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + long(begin), items.begin() + long(mid), items.begin() + long(end),
                     [axis](const Item& a, const Item& b) { return a.centre[axis] < b.centre[axis]; });
    uint first = uint(nodes.size());
    nodes.resize(nodes.size() + 2);
    nodes[at].first = first;
    nodes[at].count = SM_BVH_INNER;
    uint left = build(nodes, first, items, begin, mid, leaf_size, make_leaf);
    uint right = build(nodes, first + 1, items, mid, end, leaf_size, make_leaf);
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
