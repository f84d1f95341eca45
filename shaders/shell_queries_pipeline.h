// The pipeline traversal's two shell queries (SM_TRAVERSAL_PIPELINE): traceRayEXT against the TLAS
// from the ray-generation shader, with shell_hit.h's payload. Needs march_device.h's bindings.
#ifndef SM_SHELL_QUERIES_PIPELINE_H
#define SM_SHELL_QUERIES_PIPELINE_H

#include "shell_hit.h"

layout(location = 0) rayPayloadEXT ShellHit hit;

// The queries of the ray-query path (shell_queries_ray_query.h), as traces: the same flags, and
// the cluster filter in the any-hit shader (shell_hit.rahit), which opaque rays skip.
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

#endif
