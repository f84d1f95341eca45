// The marcher's march through one segment (march.h): sm_element_step and sm_march_segment. Needs
// every header before it (lighting.h for lit frames) and the includer's sm_note_segment.
#ifndef SM_SEGMENT_MARCH_H
#define SM_SEGMENT_MARCH_H

SM_BEGIN

// One step through element e of a type the caller names as a constant (so that the arrays
// below are indexed by constants only), entered by face K (n ids) at t_in: finds its exit face,
// takes the samples k dt before min(exit, t_hi), and sets K and n to the face the next element is
// entered by. False when the march cannot go on (sm_element_exit).
SM_INLINE bool sm_element_step(SM_SCENE scene, FrameParams fp, ClusterRecord c, RayBasis ray, uint type, uint e,
                               SM_INOUT_ARRAY(uint, K, 4), SM_INOUT(uint) n, float t_in, float t_hi, SM_INOUT(int) k,
                               SM_INOUT(vec4) acc, SM_INOUT(uint) missed, SM_INOUT(uint) stalled, SM_OUT(uint) exit_face,
                               SM_OUT(bool) back, SM_OUT(float) t_out) {
    uint v[8];
    vec3 p[8];
    float f[8];
    ElementExit x;
    bool ok = sm_element_exit(c, ray, type, e, K, n, t_in, missed, stalled, v, p, f, x, t_out);
    exit_face = x.face;
    back = false;
    if (!ok) return false;
    back = x.back;
    mat3 to_bary = sm_tet_inverse(type, p);
    IsoPoly poly = sm_iso_poly(type, p, f);
    SampleTrack track = sm_sample_track(type);
    float t_end = min(t_out, t_hi);
    for (; float(k) * fp.dt < t_end; ++k) {
        SM_NOTE_LANES(SM_STAT_SAMPLES, SM_STAT_SIMD_SAMPLES);
        vec3 xk = ray.o + (float(k) * fp.dt) * ray.d;
        float value = sm_element_value(type, p, f, to_bary, poly, xk, track);
#if SM_LIGHTING != 0
        if (sm_lit(fp)) acc = sm_shade_lit(scene, fp, c, type, e, v, acc, value, xk, ray.d);
        else
#endif
            acc = sm_shade(fp, acc, value);
        if (acc.w >= fp.termination) break;
    }
    for (uint i = 0u; i < 4u; ++i) K[i] = x.K[i];
    n = x.n;
    return true;
}

// Integrates one segment from the element behind entry face K (n ids) at t_in until the shell
// or t_hi, whichever comes first: samples t_k = k dt in [max(t_in, t_lo), t_hi), each in the
// element that contains it. t_lo (the previous segment's exit) and t_hi (this segment's exit)
// keep segments from overlapping where folded or overlapping cells leave internal shell faces.
// A march that loses its way ends the segment there, and sm_note_segment hears of it.
SM_INLINE vec4 sm_march_segment(SM_SCENE scene, FrameParams fp, ClusterRecord c, RayBasis ray, uint code, SM_IN_ARRAY(uint, entry, 4),
                                uint n, float t_in, float t_lo, float t_hi) {
    vec4 acc = vec4(0.0f);
    uint K[4] = SM_ARRAY(uint, 4) entry[0], entry[1], entry[2], entry[3] SM_ARRAY_END;
    int k = max(int(ceil(max(t_in, t_lo) / fp.dt)), 0);
    uint previous = SM_NO_ELEMENT;
    uint missed = 0u;
    uint stalled = 0u;
    bool lost = true;
    uint step = 0u;
    // A tet entered from a tet: its entry face as the ray saw it there, and the value where the
    // ray crossed it.
    RayVertex rv[3];
    for (uint i = 0u; i < 3u; ++i) {
        rv[i].q = vec3(0.0f);
        rv[i].f = 0.0f;
    }
    bool carried = false;
    float f_in = 0.0f;
    bool lit = sm_lit(fp);
    for (; step < fp.max_steps && lost; ++step) {
        SM_NOTE_LANES(SM_STAT_ELEMENT_STEPS, SM_STAT_SIMD_STEPS);
        uint type = sm_element_type(code);
        uint index = sm_element_index(code);
        if (code == SM_NO_ELEMENT || index >= c.element_count[type]) break;
        float t_out = t_in;
        uint exit_face = SM_NO_ELEMENT;
        bool back = false;  // left by the entry face, back into the previous element
        bool fast = false;
        // Lit samples need the tet's vertices for their gradient probes: the general step.
        if (type == SM_TET && n == 3u && !lit) {
            if (!carried) {
                if (max(K[0], max(K[1], K[2])) >= c.point_count) break;
                for (uint i = 0u; i < 3u; ++i) rv[i] = sm_ray_vertex(c, ray, K[i]);
                f_in = sm_tet_entry_value(K, rv);
            }
            vec2 out_point;
            fast = sm_tet_step(c, ray, index, K, rv, exit_face, out_point);
            t_out = out_point.x;
            if (fast) {
                stalled = t_out > t_in ? 0u : stalled + 1u;
                if (stalled > SM_MAX_STALLED_STEPS) break;
                missed = 0u;
                t_out = max(t_out, t_in);
                float t_end = min(t_out, t_hi);
                float slope = t_out > t_in ? (out_point.y - f_in) / (t_out - t_in) : 0.0f;
                for (; float(k) * fp.dt < t_end; ++k) {
                    SM_NOTE_LANES(SM_STAT_SAMPLES, SM_STAT_SIMD_SAMPLES);
                    acc = sm_shade(fp, acc, f_in + slope * (float(k) * fp.dt - t_in));
                    if (acc.w >= fp.termination) break;
                }
                f_in = out_point.y;
            }
        }
        carried = fast;
        if (!fast) {
            // One call per type, each with a constant type (see sm_element_step); lit, one call
            // for all types, since the gradient probes it holds would be compiled four times.
            bool ok;
            if (lit)
                ok = sm_element_step(scene, fp, c, ray, type, index, K, n, t_in, t_hi, k, acc, missed, stalled, exit_face, back, t_out);
            else if (type == SM_HEX)
                ok = sm_element_step(scene, fp, c, ray, SM_HEX, index, K, n, t_in, t_hi, k, acc, missed, stalled, exit_face, back, t_out);
            else if (type == SM_WED)
                ok = sm_element_step(scene, fp, c, ray, SM_WED, index, K, n, t_in, t_hi, k, acc, missed, stalled, exit_face, back, t_out);
            else if (type == SM_PYR)
                ok = sm_element_step(scene, fp, c, ray, SM_PYR, index, K, n, t_in, t_hi, k, acc, missed, stalled, exit_face, back, t_out);
            else
                ok = sm_element_step(scene, fp, c, ray, SM_TET, index, K, n, t_in, t_hi, k, acc, missed, stalled, exit_face, back, t_out);
            if (!ok) break;
        }

        uint next = sm_neighbor(c, type, index * SM_FACE_COUNT[type] + exit_face);
        if (acc.w >= fp.termination || next == SM_NO_ELEMENT || t_out >= t_hi) {
            lost = false;
        } else if (next != previous || back) {  // going back to the element it came from is going round,
                                                // unless it is left by the other half of its entry quad
            previous = code;
            code = next;
            t_in = t_out;
        } else {
            break;
        }
    }
    sm_note_segment(fp, step, lost);
    return acc;
}

SM_END

#endif
