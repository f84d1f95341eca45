#version 460
// Step 1 of the deep compositor: lists with gaps into one contiguous buffer in pixel order, which
// is destination order, at the offsets scan.comp computed from the counts.
// Composes shared/abi.h only.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_scalar_block_layout : require

#include "shared/abi.h"

layout(local_size_x = SM_BLOCK_SIZE) in;
layout(push_constant, scalar) uniform Push { CompactParams p; };

void main() {
    uint pixel = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * SM_BLOCK_SIZE + gl_LocalInvocationID.x;
    if (pixel >= p.pixels) return;
    uint n = p.capacity > 0u ? min(p.counts.u[pixel], p.capacity) : p.counts.u[pixel];
    uint from = p.capacity > 0u ? pixel * p.capacity : p.from_offsets.u[pixel], to = p.to_offsets.u[pixel];
    for (uint k = 0u; k < n; ++k) p.to.f[to + k] = p.from.f[from + k];
}
