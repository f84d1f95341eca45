#version 460
// The marcher: one invocation per pixel. Shell-to-shell traversal with ray queries against the
// rank's TLAS (one instance per cluster), or with SM_TRAVERSAL_COMPUTE through the rank's shell
// BVH, then element marching (shared/march.h).
// Composes march_device.h (bindings, accessors) + shell_queries_ray_query.h, or
// shell_queries_compute.h with SM_TRAVERSAL_COMPUTE + shared/march.h (exit faces, element steps,
// sampling, segment search, lighting when SM_LIGHTING, segment march, fragment lists, pixel).
#extension GL_GOOGLE_include_directive : require
#ifndef SM_TRAVERSAL_COMPUTE
#extension GL_EXT_ray_query : require
#endif
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#ifdef SM_COUNT_STEPS
#extension GL_KHR_shader_subgroup_ballot : require
#endif

#include "march_device.h"

void main() {
    uvec2 px = sm_invocation_pixel();
    if (px.x >= frame.width || px.y >= frame.height) return;
    sm_render_pixel(0u, frame, px.x, px.y);
}
