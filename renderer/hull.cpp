#include "renderer/hull.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace sm {
namespace {

constexpr uint LEAF_POINTS = 8;
constexpr size_t HULL_VISITS = 1024;  // per triangle: bounds the load's time on any mesh

// A k-d tree over points, each node with its points' bounds.
struct PointTree {
    struct Node {
        glm::dvec3 lo, hi;
        uint first, count;  // a leaf's points; count 0: inner, its children at first and first + 1
    };
    std::vector<glm::dvec3> points;
    std::vector<Node> nodes;
};

void build(PointTree& t, uint at, uint begin, uint end) {
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (uint i = begin; i < end; ++i) {
        lo = glm::min(lo, t.points[i]);
        hi = glm::max(hi, t.points[i]);
    }
    t.nodes[at] = {lo, hi, begin, end - begin};
    if (end - begin <= LEAF_POINTS) return;
    glm::dvec3 extent = hi - lo;
    int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
    uint mid = begin + (end - begin) / 2;
    std::nth_element(t.points.begin() + begin, t.points.begin() + mid, t.points.begin() + end,
                     [axis](const glm::dvec3& a, const glm::dvec3& b) { return a[axis] < b[axis]; });
    uint first = uint(t.nodes.size());
    t.nodes.resize(t.nodes.size() + 2);
    t.nodes[at].first = first;
    t.nodes[at].count = 0;
    build(t, first, begin, mid);
    build(t, first + 1, mid, end);
}

// Whether some point lies more than tol beyond the plane dot(n, x) = offset (n a unit vector), or
// the search needs more than HULL_VISITS nodes to tell.
bool any_beyond(const PointTree& t, glm::dvec3 n, double offset, double tol, std::vector<uint>& stack) {
    stack.assign(1, 0u);
    for (size_t visits = 0; !stack.empty(); ++visits) {
        if (visits == HULL_VISITS) return true;
        const PointTree::Node& node = t.nodes[stack.back()];
        stack.pop_back();
        glm::dvec3 centre = 0.5 * (node.lo + node.hi), half = 0.5 * (node.hi - node.lo);
        if (glm::dot(n, centre) + glm::dot(glm::abs(n), half) - offset <= tol) continue;
        if (node.count == 0) {
            stack.push_back(node.first);
            stack.push_back(node.first + 1);
            continue;
        }
        for (uint i = node.first; i < node.first + node.count; ++i)
            if (glm::dot(n, t.points[i]) - offset > tol) return true;
    }
    return false;
}

}  // namespace

std::vector<std::vector<uint>> hull_triangles(const std::vector<Cluster>& clusters, const std::vector<ClusterTopology>& topology) {
    PointTree tree;
    double largest = 0.0;
    for (size_t c = 0; c < clusters.size(); ++c) {
        std::vector<bool> seen(clusters[c].points.size());
        for (const ShellTriangle& s : topology[c].shell)
            for (uint v : s.v) {
                if (seen[v]) continue;
                seen[v] = true;
                tree.points.push_back(glm::dvec3(clusters[c].points[v]));
                largest = std::max(largest, double(glm::length(clusters[c].points[v])));
            }
    }
    std::vector<std::vector<uint>> hull(clusters.size());
    if (tree.points.empty()) return hull;
    tree.nodes.resize(1);
    build(tree, 0, 0, uint(tree.points.size()));
    // Float coordinates are rounded to 6e-8 of their size: a flat face's vertices lie that far
    // off its triangles' planes.
    const double tol = 1e-7 * (glm::length(tree.nodes[0].hi - tree.nodes[0].lo) + largest);
    std::vector<uint> stack;
    for (size_t c = 0; c < clusters.size(); ++c) {
        const std::vector<ShellTriangle>& shell = topology[c].shell;
        hull[c].assign((shell.size() + 31) / 32, 0u);
        for (size_t i = 0; i < shell.size(); ++i) {
            glm::dvec3 a(clusters[c].points[shell[i].v[0]]), b(clusters[c].points[shell[i].v[1]]), e(clusters[c].points[shell[i].v[2]]);
            glm::dvec3 n = glm::cross(b - a, e - a);
            double length = glm::length(n);
            if (!(length > 0.0)) continue;
            n /= length;
            if (!any_beyond(tree, n, glm::dot(n, a), tol, stack)) hull[c][i / 32] |= 1u << (i % 32);
        }
    }
    return hull;
}

}  // namespace sm
