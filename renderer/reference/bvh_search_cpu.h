// The compute traversal's BVH search (shaders/shared/bvh_search.h) on the host, over a ShellBvh:
// the CPU reference's shell queries, and what the tests hold the search to.
#pragma once

#include "renderer/bvh.h"

namespace sm {
inline BvhNode sm_bvh_node(const ShellBvh* b, uint i) { return b->nodes[i]; }
inline BvhTriangle sm_bvh_triangle(const ShellBvh* b, uint i) { return b->triangles[i]; }
inline uint sm_bvh_size(const ShellBvh* b) { return uint(b->nodes.size()); }
inline uint sm_bvh_root(const ShellBvh* b, uint c) { return b->cluster_roots[c]; }
}  // namespace sm

#define SM_SCENE const ShellBvh*
#include "shaders/shared/bvh_search.h"
