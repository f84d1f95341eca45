#version 460
// The point-query sampler (shared/point_query.h): one invocation per pixel, each sample located
// on its own in the BVH of element boxes. No ray-tracing extension.
// Composes march_device.h (bindings, accessors) + shell_queries_compute.h (the BVH accessors, and
// bvh_search.h for its box test) + shared/march.h + shared/point_query.h.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

// The compute traversal's bindings and accessors: bvh_nodes holds the element BVH here.
#define SM_TRAVERSAL_COMPUTE
#include "march_device.h"

BvhElement sm_bvh_element(uint scene, uint i) { return frame.bvh_elements.e[i]; }
uint sm_element_id(uint scene, uint i) { return frame.element_ids.u[i]; }

#include "shared/point_query.h"

void main() {
    uvec2 px = sm_invocation_pixel();
    if (px.x >= frame.width || px.y >= frame.height) return;
    sm_point_query_pixel(0u, frame, px.x, px.y);
}
