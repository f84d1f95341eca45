#version 460
// Step 4 of the deep compositor: each pixel's fragments from every list, blended front to back
// in (depth, storage position) order. Selecting the next fragment each time needs no per-pixel
// storage, so any number of fragments fits; lists are short, so the quadratic cost is small.
// Composes shared/abi.h only.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_scalar_block_layout : require

#include "shared/abi.h"

layout(local_size_x = SM_BLOCK_SIZE) in;
layout(push_constant, scalar) uniform Push { CompositeParams p; };

const uint NONE = 0xffffffffu;

void main() {
    uint pixel = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * SM_BLOCK_SIZE + gl_LocalInvocationID.x;
    if (pixel >= p.pixels) return;
    vec4 acc = vec4(0.0);
    uint total = 0u;
    for (uint l = 0u; l < p.lists; ++l) total += p.counts.u[l * p.pixels + pixel];
    float last_depth = 0.0;
    uint last = NONE;
    for (uint step = 0u; step < total; ++step) {
        float best_depth = 0.0;
        uint best = NONE;
        for (uint l = 0u; l < p.lists; ++l) {
            uint at = p.offsets.u[l * p.pixels + pixel], n = p.counts.u[l * p.pixels + pixel];
            for (uint i = at; i < at + n; ++i) {
                float d = p.fragments.f[i].depth;
                bool after = last == NONE || d > last_depth || (d == last_depth && i > last);
                bool before = best == NONE || d < best_depth || (d == best_depth && i < best);
                if (after && before) {
                    best = i;
                    best_depth = d;
                }
            }
        }
        if (best == NONE || acc.w >= p.termination) break;  // only NaN depths left, or the ray stopped
        acc = sm_blend_under(acc, p.fragments.f[best].rgba);
        last = best;
        last_depth = best_depth;
    }
    p.image.v[pixel] = acc;
}
