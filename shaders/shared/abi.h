// The marcher's ABI: every struct, binding and constant that crosses between C++ and GLSL.
// Scalar block layout on both sides (VK_EXT_scalar_block_layout): no std430 padding rules.
#ifndef SM_ABI_H
#define SM_ABI_H

#include "bvh_nodes.h"
#include "elements.h"

#ifndef __cplusplus
// Cluster buffers are reached through device addresses, so one descriptor set serves any number
// of clusters.
layout(buffer_reference, scalar) readonly buffer PointRef { vec4 p[]; };  // SM_DEVICE_POINT_BYTES each
layout(buffer_reference, scalar) readonly buffer ScalarRef { float f[]; };  // the CPU reference's values only
layout(buffer_reference, scalar) readonly buffer TetRef { TetRecord e[]; };
layout(buffer_reference, scalar) readonly buffer PyrRef { PyrRecord e[]; };
layout(buffer_reference, scalar) readonly buffer WedRef { WedRecord e[]; };
layout(buffer_reference, scalar) readonly buffer HexRef { HexRecord e[]; };
layout(buffer_reference, scalar) readonly buffer UintRef { uint u[]; };
layout(buffer_reference, scalar) readonly buffer ShellRef { ShellTriangle t[]; };
layout(buffer_reference, scalar) readonly buffer Vec4Ref { vec4 v[]; };
layout(buffer_reference, scalar) buffer CountRef { uint u[]; };
layout(buffer_reference, scalar) readonly buffer BvhNodeRef { BvhNode n[]; };
layout(buffer_reference, scalar) readonly buffer BvhTriangleRef { BvhTriangle t[]; };
layout(buffer_reference, scalar) readonly buffer ElementRef { BvhElement e[]; };
layout(buffer_reference, scalar) writeonly buffer ImageRef { vec4 v[]; };
layout(buffer_reference) buffer ClusterRef;
layout(buffer_reference) buffer FragmentRef;
#endif

SM_BEGIN

SM_CONST uint SM_BINDING_TLAS = 0u;       // accelerationStructureEXT: one instance per cluster; ray-query traversal only
SM_CONST uint SM_BINDING_FRAME = 1u;      // FrameParams; every other buffer hangs off it
SM_CONST uint SM_BINDING_TF = 2u;         // samplerBuffer, RGBA32F: FrameParams::tf's table as texels (march_device.h)

SM_CONST uint SM_LOCAL_SIZE = 8u;         // workgroups are SM_LOCAL_SIZE^2 pixels (sm_invocation_pixel: 8)
SM_CONST uint SM_BLOCK_SIZE = 256u;       // list passes (scan, compact, composite): invocations per workgroup
SM_CONST uint SM_SCAN_PER_INVOCATION = 8u;  // scan.comp: consecutive counts each invocation sums alone
SM_CONST uint SM_TF_SIZE = 4096u;         // transfer function table entries over its range, read nearest (sm_tf_sample)

// Fragment list modes (thesis 4.2).
SM_CONST uint SM_LISTS_COUNT = 0u;        // two-pass, first pass: count segments only
SM_CONST uint SM_LISTS_STORE = 1u;        // two-pass, second pass: store at offsets[pixel]
SM_CONST uint SM_LISTS_FIXED_DROP = 2u;   // single pass, capacity per pixel, drop the farthest
SM_CONST uint SM_LISTS_FIXED_MERGE = 3u;  // single pass, capacity per pixel, merge the faintest

struct Camera {
    vec3 eye;             // world units
    float tan_half_fovy;
    vec3 forward;         // unit vectors
    float aspect;         // width / height
    vec3 right;
    float pad0;
    vec3 up;
    float pad1;
};

// One cluster's buffers (device addresses on the GPU, host pointers in the CPU reference).
struct ClusterRecord {
    SM_REF(PointRef) points;       // GPU: x, y, z and the current field's value at its timestep (SM_DEVICE_POINT_BYTES)
    SM_REF(ScalarRef) scalars;     // CPU reference: the current field's values at its timestep (the GPU's are in points)
    SM_REF(TetRef) tets;
    SM_REF(PyrRef) pyramids;
    SM_REF(WedRef) wedges;
    SM_REF(HexRef) hexes;
    SM_REF(UintRef) neighbors[4];  // per type: SM_FACE_COUNT[type] encoded ids per element
    SM_REF(ShellRef) shell;        // quad halves first, in pairs
    SM_REF(UintRef) hull;          // bit i % 32 of word i / 32: shell triangle i is on the hull of the rank's shells
    uint shell_quad_triangles;
    float min_segment;             // Δ of thesis 3.2, world units, scaled to the cluster's size
    // Sizes, so that a broken mesh reads nothing out of bounds.
    uint point_count;
    uint shell_count;
    uint element_count[4];
    uint bvh_root;                 // compute traversal: the cluster's root in FrameParams::bvh_nodes
    uint pad;
};

// One ray segment through one cluster: its integrated colour and where it began.
struct Fragment {
    vec4 rgba;    // premultiplied
    float depth;  // t of the entry, world units from the eye
};

// One premultiplied fragment blended behind acc, front to back: the one blend that composite_pixel,
// composite.comp and the marcher's own compositing (sm_composite_fixed_list) share.
SM_INLINE vec4 sm_blend_under(vec4 acc, vec4 rgba) { return acc + (1.0f - acc.w) * rgba; }

SM_END

#ifndef __cplusplus
layout(buffer_reference, scalar) readonly buffer ClusterRef { ClusterRecord c[]; };
layout(buffer_reference, scalar) buffer FragmentRef { Fragment f[]; };
#endif

SM_BEGIN

struct FrameParams {
    Camera camera;
    uint width;           // pixels
    uint height;
    float dt;             // sample spacing, world units
    uint composite;       // 1: the marcher composites each pixel's fixed list into image itself (one rank's whole
                          // frame, render_gpu_image); where it stands, it keeps the references 8-byte aligned
    float tf_scale;       // a value as the scene stores it (ValueMap), times tf_scale plus tf_bias: its
    float tf_bias;        // fraction of the way from the table's first entry to its last
    float termination;    // early ray termination above this opacity
    uint list_mode;       // SM_LISTS_*
    uint capacity;        // fixed modes: fragments per pixel
    uint max_segments;    // per pixel; bounds the shell traversal
    uint max_steps;       // per segment; bounds the element march
    uint cluster_count;
    SM_REF(ClusterRef) clusters;    // ClusterRecord[cluster_count], by instance custom index
    SM_REF(Vec4Ref) tf;             // CPU reference: SM_TF_SIZE entries, r, g, b, opacity of one sample (sample_table);
                                    // the GPU reads the same table as texels (SM_BINDING_TF)
    SM_REF(CountRef) counts;        // per pixel: fragments stored (or, counting, segments)
    SM_REF(CountRef) offsets;       // per pixel, two-pass: where its list starts
    SM_REF(FragmentRef) fragments;  // two-pass: at offsets; fixed: capacity per pixel, sorted
    SM_REF(CountRef) march_stats;   // SM_STAT_*: counters for the frame, zeroed before it
    SM_REF(ImageRef) image;         // where composite is 1: premultiplied RGBA per pixel
    // Compute traversal (shared/bvh_nodes.h): the rank's shell BVH, node 0 its top level's root.
    // Point-query sampler: bvh_nodes is the element BVH, over bvh_elements and element_ids.
    SM_REF(BvhNodeRef) bvh_nodes;
    SM_REF(BvhTriangleRef) bvh_triangles;
    SM_REF(ElementRef) bvh_elements;
    SM_REF(UintRef) element_ids;
    uint bvh_node_count;
    // Shading (thesis 3.4.1): SM_SHADING_*; Phong's ambient, diffuse and specular weights and
    // shininess; the gradient's central-difference step, world units.
    uint shading;
    vec4 phong;
    // The light, SM_LIGHT_*: for a directional light the unit direction toward it, for a point
    // light its position, world space (a headlight is a point light at the eye).
    vec3 light;
    float gradient_step;
    uint light_kind;
    // Volumetric shadows (thesis 3.4.2): 1 where each lit sample gets only the light that the
    // volume lets through on its way from the light; light_reach, world units, is how far toward
    // a directional light its shadow rays reach, beyond the bounds.
    uint shadows;
    float light_reach;
    // Ambient occlusion (thesis 3.4.3): each lit sample's ambient light is the mean transmittance
    // of ao_rays rays (0: none, at most SM_MAX_AO_RAYS) of ao_radius world units over the
    // hemisphere toward the eye.
    uint ao_rays;
    float ao_radius;
    // Shadow and occlusion rays sample every shadow_step dt (1 or more), each sample with the
    // opacity of that spacing: fewer samples per ray, coarser transmittance.
    float shadow_step;
};

SM_CONST uint SM_SHADING_NONE = 0u;   // emission and absorption only
SM_CONST uint SM_SHADING_PHONG = 1u;  // each sample lit, its gradient the normal

SM_CONST uint SM_LIGHT_HEADLIGHT = 0u;
SM_CONST uint SM_LIGHT_DIRECTIONAL = 1u;
SM_CONST uint SM_LIGHT_POINT = 2u;

SM_CONST uint SM_MAX_AO_RAYS = 64u;
SM_CONST float SM_MAX_SHADOW_STEP = 64.0f;  // shadow_step's largest value

SM_CONST uint SM_RAY_SAMPLES = 100000u;  // samples a ray may take through the bounds (renderer/frame.h)

SM_CONST uint SM_STAT_LOST_SEGMENTS = 0u;  // segments cut short where the march lost its way
SM_CONST uint SM_STAT_ELEMENT_STEPS = 1u;  // elements marched; counted by the CPU reference and the benchmarks' variant
// Only in the benchmarks' variant of the marcher (SM_COUNT_STEPS):
SM_CONST uint SM_STAT_SIMD_STEPS = 2u;    // lanes of the SIMD groups that ran element steps, idle or not
SM_CONST uint SM_STAT_SAMPLES = 3u;       // samples taken
SM_CONST uint SM_STAT_SIMD_SAMPLES = 4u;  // lanes of the SIMD groups that took samples, idle or not
SM_CONST uint SM_STAT_COUNT = 5u;

// The list passes of the deep compositor on the device, one shader each, their parameters in
// push constants. Work items are numbered across a 2D grid of workgroups, row by row.

// scan.comp: scan each block of SM_BLOCK_SIZE * SM_SCAN_PER_INVOCATION, write its total
SM_CONST uint SM_SCAN_BLOCKS = 0u;
SM_CONST uint SM_SCAN_ADD = 1u;     // scan.comp: add the scanned totals of the blocks before

// Exclusive prefix sum of n uints from `from` into `to` (which may be the same buffer).
struct ScanParams {
    SM_REF(CountRef) from;
    SM_REF(CountRef) to;
    SM_REF(CountRef) totals;  // one per block of SM_BLOCK_SIZE * SM_SCAN_PER_INVOCATION
    uint n;
    uint phase;               // SM_SCAN_*
};

// Lists with gaps into one contiguous buffer: pixel p's counts[p] fragments from
// from[p * capacity] (fixed lists), or with capacity 0 from from[from_offsets[p]] (two-pass lists,
// which may keep fewer than they counted), to to[to_offsets[p]].
struct CompactParams {
    SM_REF(FragmentRef) from;
    SM_REF(FragmentRef) to;
    SM_REF(CountRef) counts;
    SM_REF(CountRef) from_offsets;
    SM_REF(CountRef) to_offsets;
    uint pixels;
    uint capacity;
};

// Each pixel's fragments from `lists` lists (a rank's own two-pass lists, or those every rank sent
// a region's owner), composited front to back in depth order, ties in the order they are stored:
// list l's fragments for pixel p are counts[l * pixels + p] at offsets[l * pixels + p].
struct CompositeParams {
    SM_REF(CountRef) counts;
    SM_REF(CountRef) offsets;
    SM_REF(FragmentRef) fragments;
    SM_REF(ImageRef) image;  // premultiplied RGBA per pixel
    uint pixels;
    uint lists;
    float termination;  // the opacity compositing stops at (composite_pixel)
    uint pad;
};

SM_END

#endif
