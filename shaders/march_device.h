// What the marcher needs on the device, for every shader that runs it or its shell queries: the
// bindings, the buffer accessors and the two shell queries, then the marcher itself
// (shared/march.h). The queries are ray queries against the rank's TLAS (one instance per
// cluster, shell_queries_ray_query.h); with SM_TRAVERSAL_PIPELINE, traceRayEXT against it from a
// ray-generation shader (shell_queries_pipeline.h); with SM_TRAVERSAL_COMPUTE, a search of the
// rank's shell BVH (shared/bvh_search.h, through shell_queries_compute.h), which needs no
// ray-tracing extension. Included after the #extension lines.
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
#include "shell_queries_compute.h"
#elif defined(SM_TRAVERSAL_PIPELINE)
#include "shell_queries_pipeline.h"
#else
#include "shell_queries_ray_query.h"
#endif

#include "shared/march.h"

#endif
