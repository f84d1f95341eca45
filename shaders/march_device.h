// What the marcher needs on the device, for every shader that runs it or its shell queries: the
// bindings, the buffer accessors and the two shell queries, then the marcher itself
// (shared/march.h). The queries are ray queries against the rank's TLAS (one instance per
// cluster); with SM_TRAVERSAL_PIPELINE, traceRayEXT against it from a ray-generation shader;
// with SM_TRAVERSAL_COMPUTE, a search of the rank's shell BVH (shared/bvh_search.h), which
// needs no ray-tracing extension. Included after the #extension lines.
#ifndef SM_MARCH_DEVICE_H
#define SM_MARCH_DEVICE_H

#include "shared/abi.h"

#ifndef SM_TRAVERSAL_PIPELINE
layout(local_size_x = SM_LOCAL_SIZE, local_size_y = SM_LOCAL_SIZE) in;

// The pixel of this invocation: each run of 8 invocations (a SIMD row of lavapipe's 256-bit
// lanes, a quarter of a GPU's warp) takes a 4x2 block of its workgroup's 8x8 tile instead of a
// row of 8. Rays closer together cross more alike elements and segments, so fewer lanes wait
// while the others march.
uvec2 sm_invocation_pixel() {
    uint i = gl_LocalInvocationIndex;
    return gl_WorkGroupID.xy * SM_LOCAL_SIZE + uvec2(((i >> 3u) & 1u) * 4u + (i & 3u), (i >> 4u) * 2u + ((i >> 2u) & 1u));
}
#endif
#ifndef SM_TRAVERSAL_COMPUTE
layout(binding = SM_BINDING_TLAS) uniform accelerationStructureEXT tlas;
#endif
layout(binding = SM_BINDING_FRAME, scalar) readonly buffer Frame { FrameParams frame; };
// The transfer function, read at every sample, as texels: lavapipe fetches a texel for all lanes
// at once where it loads a buffer lane by lane (below), and a GPU reads it through its texture
// cache.
layout(binding = SM_BINDING_TF) uniform samplerBuffer tf_texels;

#define SM_SCENE uint

// Records of 16 bytes or more are read as 64-bit words: lavapipe gathers each component of a
// load lane by lane, with a branch per lane, so two 64-bit words take half the loads of four
// 32-bit ones (the shell queries alone run a third faster). A GPU issues the same wide loads for
// either, so it loses nothing. Every such record's address is a multiple of 8.
layout(buffer_reference, scalar, buffer_reference_align = 8) readonly buffer Word64Ref { uint64_t w[]; };

// The 16 bytes from word i on.
uvec4 sm_words(Word64Ref r, uint i) { return uvec4(unpackUint2x32(r.w[i]), unpackUint2x32(r.w[i + 1u])); }

// A point and its value share 16 bytes: one load where two buffers took two.
vec4 sm_vertex(ClusterRecord c, uint i) { return uintBitsToFloat(sm_words(Word64Ref(c.points), 2u * i)); }
vec3 sm_point(ClusterRecord c, uint i) { return vec3(sm_vertex(c, i)); }
TetRecord sm_tet(ClusterRecord c, uint i) { return c.tets.e[i]; }
PyrRecord sm_pyr(ClusterRecord c, uint i) {
    uvec4 a = sm_words(Word64Ref(c.pyramids), 2u * i);
    PyrRecord r;
    r.dx = a.x;
    r.diag = uint[2](a.y, a.z);
    r.top = a.w;
    return r;
}
WedRecord sm_wed(ClusterRecord c, uint i) {
    uvec4 a = sm_words(Word64Ref(c.wedges), 2u * i);
    WedRecord r;
    r.dx = uint[2](a.x, a.y);
    r.diag = uint[2](a.z, a.w);
    return r;
}
HexRecord sm_hex(ClusterRecord c, uint i) {
    Word64Ref r = Word64Ref(c.hexes);
    uvec4 a = sm_words(r, 4u * i), b = sm_words(r, 4u * i + 2u);
    HexRecord h;
    h.v = uint[8](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w);
    return h;
}
uint sm_neighbor(ClusterRecord c, uint type, uint slot) { return c.neighbors[type].u[slot]; }
ShellTriangle sm_shell(ClusterRecord c, uint i) {
    uvec4 a = sm_words(Word64Ref(c.shell), 2u * i);
    ShellTriangle t;
    t.v = uint[3](a.x, a.y, a.z);
    t.element = a.w;
    return t;
}
uint sm_hull_word(ClusterRecord c, uint i) { return c.hull.u[i]; }
ClusterRecord sm_cluster(FrameParams f, uint i) { return f.clusters.c[i]; }
vec4 sm_tf_entry(FrameParams f, uint i) { return texelFetch(tf_texels, int(i)); }
Fragment sm_fragment(FrameParams f, uint i) { return f.fragments.f[i]; }
void sm_set_fragment(FrameParams f, uint i, Fragment fr) { f.fragments.f[i] = fr; }
void sm_set_image(FrameParams f, uint pixel, vec4 rgba) { f.image.v[pixel] = rgba; }
uint sm_count(FrameParams f, uint pixel) { return f.counts.u[pixel]; }
void sm_set_count(FrameParams f, uint pixel, uint n) { f.counts.u[pixel] = n; }
uint sm_offset(FrameParams f, uint pixel) { return f.offsets.u[pixel]; }
// Only lost segments: atomics per step and sample would cost a real GPU dearly, so only the
// benchmarks' variant (SM_COUNT_STEPS) counts steps and samples, and how full its SIMD groups
// are while it takes them.
void sm_note_segment(FrameParams f, uint steps, bool lost) {
    if (lost) atomicAdd(f.march_stats.u[SM_STAT_LOST_SEGMENTS], 1u);
}
#ifdef SM_COUNT_STEPS
void sm_note_lanes(uint lanes, uint simd) {
    uint working = subgroupBallotBitCount(subgroupBallot(true));
    if (subgroupElect()) {
        atomicAdd(frame.march_stats.u[lanes], working);
        atomicAdd(frame.march_stats.u[simd], gl_SubgroupSize);
    }
}
#define SM_NOTE_LANES(lanes, simd) sm_note_lanes(lanes, simd)
#endif

#ifdef SM_TRAVERSAL_COMPUTE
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
#elif defined(SM_TRAVERSAL_PIPELINE)
#include "shell_hit.h"

layout(location = 0) rayPayloadEXT ShellHit hit;

// The queries of the ray-query path below, as traces: the same flags, and the cluster filter in
// the any-hit shader (shell_hit.rahit), which opaque rays skip.
bool sm_find_exit(uint scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim, out uint entry) {
    entry = SM_NO_ELEMENT;
    hit.found = 0u;
    traceRayEXT(tlas, gl_RayFlagsOpaqueEXT | gl_RayFlagsCullFrontFacingTrianglesEXT, 0xFFu, 0u, 0u, 0u, o, tmin, d, 1e30, 0);
    t = hit.found != 0u ? hit.t : 0.0;
    cluster = hit.found != 0u ? hit.cluster : 0u;
    prim = hit.found != 0u ? hit.prim : 0u;
    return hit.found != 0u;
}

bool sm_find_entry(uint scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim) {
    const bool alone = frame.cluster_count == 1u;
    hit.found = 0u;
    hit.only = cluster;
    uint flags = (alone ? gl_RayFlagsOpaqueEXT : gl_RayFlagsNoOpaqueEXT) | gl_RayFlagsCullFrontFacingTrianglesEXT;
    traceRayEXT(tlas, flags, 0xFFu, 0u, 0u, 0u, o, tmin, d, 1e30, 0);
    prim = hit.found != 0u ? hit.prim : 0u;
    return hit.found != 0u;
}
#else
// The nearest shell triangle the ray leaves through: outward triangles the ray enters by face
// it, and front faces are culled, so the entry is left to the backward query.
bool sm_find_exit(uint scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim, out uint entry) {
    entry = SM_NO_ELEMENT;
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, gl_RayFlagsOpaqueEXT | gl_RayFlagsCullFrontFacingTrianglesEXT, 0xFFu, o, tmin, d, 1e30);
    while (rayQueryProceedEXT(q)) {}
    t = 0.0;
    cluster = 0u;
    prim = 0u;
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT) return false;
    t = rayQueryGetIntersectionTEXT(q, true);
    cluster = rayQueryGetIntersectionInstanceCustomIndexEXT(q, true);
    prim = rayQueryGetIntersectionPrimitiveIndexEXT(q, true);
    return true;
}

// The same for the backward ray, keeping only triangles of the exit's own cluster (thesis 3.2:
// another shell's face, or one closer than Δ, is no entry): each accepted candidate shortens the
// ray, so the last one accepted is the nearest. With one cluster every triangle is its own, and
// the opaque query finds the nearest without stopping at each candidate: on RT hardware that is
// a traversal without shader round trips, on lavapipe one without a loop back per candidate.
bool sm_find_entry(uint scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim) {
    rayQueryEXT q;
    const bool alone = frame.cluster_count == 1u;
    uint flags = (alone ? gl_RayFlagsOpaqueEXT : gl_RayFlagsNoOpaqueEXT) | gl_RayFlagsCullFrontFacingTrianglesEXT;
    rayQueryInitializeEXT(q, tlas, flags, 0xFFu, o, tmin, d, 1e30);
    while (rayQueryProceedEXT(q)) {
        if (rayQueryGetIntersectionInstanceCustomIndexEXT(q, false) == cluster) rayQueryConfirmIntersectionEXT(q);
    }
    prim = 0u;
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT) return false;
    prim = rayQueryGetIntersectionPrimitiveIndexEXT(q, true);
    return true;
}
#endif

#include "shared/march.h"

#endif
