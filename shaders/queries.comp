#version 460
// The traversal floor, for benchmarks: the marcher's shell queries of this frame (the same TLAS,
// or with SM_TRAVERSAL_COMPUTE the same shell BVH, rays, flags, Δ, cluster filter and hull) and no
// marching. Stores no fragments; adds each pixel's
// segments to march_stats[SM_STAT_ELEMENT_STEPS].
// Composes march_device.h (bindings, accessors) + shell_queries_ray_query.h, or
// shell_queries_compute.h with SM_TRAVERSAL_COMPUTE + shared/march.h, of which it runs the
// primary ray and the segment search (shared/segment_search.h) only.
#extension GL_GOOGLE_include_directive : require
#ifndef SM_TRAVERSAL_COMPUTE
#extension GL_EXT_ray_query : require
#endif
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "march_device.h"

void main() {
    uvec2 px = sm_invocation_pixel();
    if (px.x >= frame.width || px.y >= frame.height) return;
    vec3 d = sm_primary_ray(frame.camera, px.x, px.y, frame.width, frame.height);
    float t_from = 0.0;
    uint segments = 0u;
    for (uint s = 0u; s < frame.max_segments; ++s) {
        float t_exit;
        uint cluster, prim, entry;
        if (!sm_find_exit(0u, frame.camera.eye, d, t_from, t_exit, cluster, prim, entry) || cluster >= frame.cluster_count) break;
        t_from = t_exit + max(1e-6 * abs(t_exit), 1e-12);
        ClusterRecord c = sm_cluster(frame, cluster);
        if (entry != SM_NO_ELEMENT ||
            sm_find_entry(0u, frame.camera.eye + t_exit * d, -d, c.min_segment, cluster, entry))
            ++segments;
        if (sm_on_hull(c, prim)) break;  // as the marcher: nothing lies beyond
    }
    sm_set_count(frame, px.y * frame.width + px.x, 0u);
    atomicAdd(frame.march_stats.u[SM_STAT_ELEMENT_STEPS], segments);
}
