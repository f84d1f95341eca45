#version 460
// Exclusive prefix sum, one block of SM_BLOCK_SIZE per workgroup (Hillis-Steele in shared
// memory); the host scans the block totals the same way and adds them back (SM_SCAN_ADD).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_scalar_block_layout : require

#include "shared/frame.h"

layout(local_size_x = SM_BLOCK_SIZE) in;
layout(push_constant, scalar) uniform Push { ScanParams p; };

shared uint partial[SM_BLOCK_SIZE];

void main() {
    uint block = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    uint l = gl_LocalInvocationID.x, i = block * SM_BLOCK_SIZE + l;
    if (p.phase == SM_SCAN_ADD) {
        if (i < p.n) p.to.u[i] += p.totals.u[block];
        return;
    }
    uint v = i < p.n ? p.from.u[i] : 0u;
    partial[l] = v;
    barrier();
    for (uint d = 1u; d < SM_BLOCK_SIZE; d <<= 1u) {
        uint add = l >= d ? partial[l - d] : 0u;
        barrier();
        partial[l] += add;
        barrier();
    }
    if (i < p.n) p.to.u[i] = partial[l] - v;
    if (l == SM_BLOCK_SIZE - 1u) p.totals.u[block] = partial[l];
}
