// The marcher's fragment lists (march.h, thesis 4.2): fixed-list insert, keep and composite. Needs
// abi.h and the includer's fragment, count and image accessors.
#ifndef SM_FRAGMENT_LISTS_H
#define SM_FRAGMENT_LISTS_H

SM_BEGIN

// Inserts into a depth-sorted fixed list at base holding count fragments; equal depths keep the
// order they came in. On overflow, drop keeps the nearest, merge folds the faintest fragment
// into the one in front of it first.
SM_INLINE void sm_insert_fixed(FrameParams fp, uint base, SM_INOUT(uint) count, Fragment fr) {
    if (count == fp.capacity) {
        if (fp.list_mode == SM_LISTS_FIXED_DROP) {
            if (fr.depth >= sm_fragment(fp, base + count - 1u).depth) return;
        } else if (count == 1u) {
            Fragment a = sm_fragment(fp, base);
            if (fr.depth < a.depth) {
                fr.rgba = fr.rgba + (1.0f - fr.rgba.w) * a.rgba;
            } else {
                a.rgba = a.rgba + (1.0f - a.rgba.w) * fr.rgba;
                fr = a;
            }
        } else {
            uint faint = 0u;
            for (uint i = 1u; i < count; ++i) {
                if (sm_fragment(fp, base + i).rgba.w < sm_fragment(fp, base + faint).rgba.w) faint = i;
            }
            uint front = faint == 0u ? 0u : faint - 1u;
            uint back = front + 1u;
            Fragment a = sm_fragment(fp, base + front);
            a.rgba = a.rgba + (1.0f - a.rgba.w) * sm_fragment(fp, base + back).rgba;
            sm_set_fragment(fp, base + front, a);
            for (uint i = back; i + 1u < count; ++i) sm_set_fragment(fp, base + i, sm_fragment(fp, base + i + 1u));
        }
        count -= 1u;
    }
    uint i = count;
    while (i > 0u && sm_fragment(fp, base + i - 1u).depth > fr.depth) {
        sm_set_fragment(fp, base + i, sm_fragment(fp, base + i - 1u));
        i -= 1u;
    }
    sm_set_fragment(fp, base + i, fr);
    count += 1u;
}

// Adds a fragment to the pixel's list as fp.list_mode says (stored: how many it holds; limit:
// the room a two-pass list has); one that shows nothing is not kept, nor one without a depth (a
// NaN, from coordinates near the loader's limit of 1e18), which has no place in depth order: so
// fixed lists stay sorted, as sm_composite_fixed_list needs.
SM_INLINE void sm_keep_fragment(FrameParams fp, uint pixel, SM_INOUT(uint) stored, uint limit, Fragment fr) {
    if (fr.rgba.w <= 0.0f || isnan(fr.depth)) return;
    if (fp.list_mode == SM_LISTS_COUNT) {
        stored += 1u;
    } else if (fp.list_mode == SM_LISTS_STORE) {
        if (stored < limit) sm_set_fragment(fp, sm_offset(fp, pixel) + stored, fr);
        stored = min(stored + 1u, limit);
    } else {
        sm_insert_fixed(fp, pixel * fp.capacity, stored, fr);
    }
}

// One rank's whole frame (fp.composite): the pixel's fixed list is its only one and in depth
// order, equal depths as they came (sm_insert_fixed), which is the order composite_pixel takes. So
// it is blended here, front to back up to termination as composite_pixel does, and the frame needs
// no compositing pass (3% of a flange frame on lavapipe: a dispatch, and a read of every list).
// Each sampler's pixel function ends with it: render_gpu_image composites fixed lists nowhere else.
SM_INLINE void sm_composite_fixed_list(FrameParams fp, uint pixel, uint stored) {
    if (fp.composite == 0u) return;
    vec4 acc = vec4(0.0f);
    for (uint i = 0u; i < stored && acc.w < fp.termination; ++i)
        acc = sm_blend_under(acc, sm_fragment(fp, pixel * fp.capacity + i).rgba);
    sm_set_image(fp, pixel, acc);
}

SM_END

#endif
