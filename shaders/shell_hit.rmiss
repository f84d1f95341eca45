#version 460
// The pipeline traversal's miss: no shell face the ray leaves through.
// Composes shell_hit.h (the payload of shell_queries_pipeline.h).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_tracing : require

#include "shell_hit.h"

layout(location = 0) rayPayloadInEXT ShellHit hit;

void main() { hit.found = 0u; }
