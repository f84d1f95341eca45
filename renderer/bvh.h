// The BVHs of shaders/shared/bvh_nodes.h over a rank's scene, built on the host.
#pragma once

#include "renderer/frame.h"
#include "shaders/shared/bvh_nodes.h"

#include <vector>

namespace sm {

struct ShellBvh {
    std::vector<BvhNode> nodes;          // node 0: the top level's root
    std::vector<BvhTriangle> triangles;  // each cluster's, in its leaves' order
    std::vector<uint> cluster_roots;     // per cluster: its root node
    uint64_t bytes() const { return nodes.size() * sizeof(BvhNode) + triangles.size() * sizeof(BvhTriangle); }
};

// Binned SAH splits (bvh.cpp), median splits from depth 40 on, at most SM_BVH_LEAF triangles a
// leaf, so a search's stack of SM_BVH_STACK never overflows (a scene that would is refused with
// std::length_error).
ShellBvh build_shell_bvh(const Scene& scene);

// The point-query sampler's: one box per element, SM_BVH_LEAF elements a leaf, the elements' full
// vertex lists beside them (the XOR records cannot be read without an entry face).
struct ElementBvh {
    std::vector<BvhNode> nodes;        // node 0: the root
    std::vector<BvhElement> elements;  // in its leaves' order
    std::vector<uint> ids;             // each element's vertex ids, at BvhElement::first
    uint64_t bytes() const {
        return nodes.size() * sizeof(BvhNode) + elements.size() * sizeof(BvhElement) + ids.size() * sizeof(uint);
    }
};

ElementBvh build_element_bvh(const Scene& scene);

}  // namespace sm
