// The compute traversal's two shell queries (SM_TRAVERSAL_COMPUTE): the BVH accessors and the
// search of shared/bvh_search.h, which needs no ray-tracing extension. Needs march_device.h's
// bindings.
#ifndef SM_SHELL_QUERIES_COMPUTE_H
#define SM_SHELL_QUERIES_COMPUTE_H

BvhNode sm_bvh_node(uint scene, uint i) {
    Word64Ref r = Word64Ref(frame.bvh_nodes);
    uvec4 a = sm_words(r, 4u * i), b = sm_words(r, 4u * i + 2u);
    BvhNode n;
    n.lo = uintBitsToFloat(a.xyz);
    n.first = a.w;
    n.hi = uintBitsToFloat(b.xyz);
    n.count = b.w;
    return n;
}
BvhTriangle sm_bvh_triangle(uint scene, uint i) {
    Word64Ref r = Word64Ref(frame.bvh_triangles);
    uvec4 a = sm_words(r, 6u * i), b = sm_words(r, 6u * i + 2u), c = sm_words(r, 6u * i + 4u);
    BvhTriangle t;
    t.a = uintBitsToFloat(a.xyz);
    t.cluster = a.w;
    t.b = uintBitsToFloat(b.xyz);
    t.prim = b.w;
    t.c = uintBitsToFloat(c.xyz);
    t.pad = c.w;
    return t;
}
uint sm_bvh_size(uint scene) { return frame.bvh_node_count; }
uint sm_bvh_root(uint scene, uint c) { return frame.clusters.c[c].bvh_root; }

#include "shared/bvh_search.h"

bool sm_find_exit(uint scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim, out uint entry) {
    return sm_bvh_find_exit(scene, o, d, tmin, t, cluster, prim, entry);
}

bool sm_find_entry(uint scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim) {
    return sm_bvh_find_entry(scene, o, d, tmin, cluster, prim);
}

#endif
