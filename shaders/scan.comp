#version 460
// Exclusive prefix sum in blocks of SM_BLOCK_SIZE * SM_SCAN_PER_INVOCATION counts per workgroup:
// each invocation sums its own run of counts, one invocation scans the runs' totals, and each
// run is written out with its offset. The host scans the block totals the same way and adds
// them back (SM_SCAN_ADD). Few barriers per count: on a CPU device barriers are what costs.
// Composes shared/abi.h only.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_scalar_block_layout : require

#include "shared/abi.h"

layout(local_size_x = SM_BLOCK_SIZE) in;
layout(push_constant, scalar) uniform Push { ScanParams p; };

shared uint run_offset[SM_BLOCK_SIZE];

void main() {
    uint block = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    uint l = gl_LocalInvocationID.x;
    uint first = (block * SM_BLOCK_SIZE + l) * SM_SCAN_PER_INVOCATION;
    if (p.phase == SM_SCAN_ADD) {
        uint add = p.totals.u[block];
        for (uint k = 0u; k < SM_SCAN_PER_INVOCATION && first + k < p.n; ++k) p.to.u[first + k] += add;
        return;
    }
    uint v[SM_SCAN_PER_INVOCATION];
    uint sum = 0u;
    for (uint k = 0u; k < SM_SCAN_PER_INVOCATION; ++k) {
        v[k] = first + k < p.n ? p.from.u[first + k] : 0u;
        sum += v[k];
    }
    run_offset[l] = sum;
    barrier();
    if (l == 0u) {
        uint at = 0u;
        for (uint i = 0u; i < SM_BLOCK_SIZE; ++i) {
            uint n = run_offset[i];
            run_offset[i] = at;
            at += n;
        }
        p.totals.u[block] = at;
    }
    barrier();
    uint at = run_offset[l];
    for (uint k = 0u; k < SM_SCAN_PER_INVOCATION && first + k < p.n; ++k) {
        p.to.u[first + k] = at;
        at += v[k];
    }
}
