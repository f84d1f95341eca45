#version 460
// The pipeline traversal's closest hit: where the ray leaves (front faces are culled), which
// cluster and triangle.
// Composes shell_hit.h (the payload of shell_queries_pipeline.h).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_tracing : require

#include "shell_hit.h"

layout(location = 0) rayPayloadInEXT ShellHit hit;

void main() {
    hit.t = gl_HitTEXT;
    hit.cluster = gl_InstanceCustomIndexEXT;
    hit.prim = gl_PrimitiveID;
    hit.found = 1u;
}
