// The compute traversal's BVH (--traversal compute): the rank's shell triangles, per cluster, under
// a top level over the clusters, built on the host (renderer/bvh.cpp) and searched by
// shared/bvh_search.h on the device and in the CPU reference.
#ifndef SM_BVH_NODES_H
#define SM_BVH_NODES_H

#include "glsl_cpp.h"

SM_BEGIN

SM_CONST uint SM_BVH_INNER = 0xFFFFFFFEu;  // BvhNode::count of an inner node
SM_CONST uint SM_BVH_LINK = 0xFFFFFFFFu;   // BvhNode::count of a top-level leaf: `first` is its cluster's root
SM_CONST uint SM_BVH_STACK = 64u;          // nodes a search keeps; the builder keeps every path shorter
SM_CONST uint SM_BVH_LEAF = 4u;            // triangles per leaf, at most

struct BvhNode {
    vec3 lo;     // bounds, world units
    uint first;  // inner: the first of its two children (the second follows); leaf: its first triangle; link: a node
    vec3 hi;
    uint count;  // SM_BVH_INNER, SM_BVH_LINK, or the leaf's triangles (0 for a cluster without a shell)
};

// A shell triangle as ShellTriangle orders its vertices (its normal cross(b - a, c - a) points
// out of the cluster), with where it came from.
struct BvhTriangle {
    vec3 a;
    uint cluster;
    vec3 b;
    uint prim;  // its index in the cluster's shell
    vec3 c;
    uint pad;
};

// An element in the point-query sampler's BVH: its vertex ids (in its cluster's points, VTK
// order) start at FrameParams::element_ids[first].
struct BvhElement {
    uint cluster;
    uint type;   // SM_TET ... SM_HEX
    uint first;
};

SM_END

#endif
