// The marcher's sampling (march.h): the transfer function and blending, and the field inside one
// element (sm_sample_track, sm_element_value, sm_load_element). Needs abi.h and interpolate.h.
#ifndef SM_SAMPLING_H
#define SM_SAMPLING_H

SM_BEGIN

// ---- transfer function and blending -------------------------------------------------------------

SM_INLINE float sm_tf_position(FrameParams f, float x) {
    return clamp(x * f.tf_scale + f.tf_bias, 0.0f, 1.0f) * float(SM_TF_SIZE - 1u);
}

// Front to back, premultiplied: C += (1 - A) a c, A += (1 - A) a.
SM_INLINE vec4 sm_blend(vec4 acc, vec3 c, float a) {
    float w = (1.0f - acc.w) * a;
    return acc + vec4(w * c.x, w * c.y, w * c.z, w);
}

// Whether this frame's samples are lit.
SM_INLINE bool sm_lit(FrameParams fp) {
    return SM_LIGHTING == 1 || (SM_LIGHTING == 2 && (fp.shading != SM_SHADING_NONE || fp.shadows != 0u || fp.ao_rays != 0u));
}

// The table's colour and opacity for a finite value: its nearest entry, one fetch where blending
// the two entries around u took two (a flange frame 4% faster on lavapipe; on a GPU one texel
// fetch for two). With SM_TF_SIZE entries the entry's x is within half a spacing, 1/8190 of the
// table's range, of the value. The index from the float's bits: for 0 <= u < 2^22, u + 2^23
// holds u rounded to the nearest integer in its low mantissa bits. Two vector operations, where
// lavapipe converts a float to an int lane by lane (a saturating conversion, with a NaN and a
// range check per lane).
SM_INLINE vec4 sm_tf_sample(FrameParams f, float value) {
    return sm_tf_entry(f, floatBitsToUint(sm_tf_position(f, value) + 8388608.0f) - 0x4B000000u);
}

// One sample of value blended in behind acc. A NaN or infinite value (the data's, or one
// interpolated from it) is transparent.
SM_INLINE vec4 sm_shade(FrameParams f, vec4 acc, float value) {
    if (isnan(value) || isinf(value)) return acc;
    vec4 s = sm_tf_sample(f, value);
    return sm_blend(acc, vec3(s.x, s.y, s.z), s.w);
}

// ---- the field inside one element ---------------------------------------------------------------

// Where Newton starts for each sample of one element: the parabola through the three samples
// before, continued (3 p1 - 3 p2 + p3: where the previous sample's search ended, moved on by the
// last step and by how much that step grew), or the line through two where there are only two.
// The samples are evenly spaced on a straight line, so their parametric points lie on a smooth
// curve, and from the parabola's guess the first iteration already takes a step under
// SM_NEWTON_CONVERGED in most samples, where from the line's it did in a third of them. On the
// flange, 1.65 iterations a sample where the line took 1.97 (the first sample in an element,
// from the centre, takes three), on any device.
struct SampleTrack {
    vec3 pc;       // the previous sample's parametric point (VTK's centre before the first)
    vec3 step;     // from the sample before it to that point; zero until there are two
    vec3 bend;     // how much step grew from the one before; zero until there are three
    uint samples;  // samples taken in this element
};

SM_INLINE SampleTrack sm_sample_track(uint type) {
    SampleTrack s;
    s.pc = sm_parametric_centre(type);
    s.step = vec3(0.0f);
    s.bend = vec3(0.0f);
    s.samples = 0u;
    return s;
}

// The field at x inside an element of the type given (p, f: its points and values in VTK order):
// linear in a tet, from its inverse edge matrix to_bary (sm_tet_inverse); else VTK's shape
// functions, as the element's polynomial (sm_iso_poly), at the parametric point Newton finds,
// starting from the track's guess.
SM_INLINE float sm_element_value(uint type, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(float, f, 8), mat3 to_bary, IsoPoly poly, vec3 x,
                                 SM_INOUT(SampleTrack) track) {
    if (type == SM_TET) {
        vec3 l = to_bary * (x - p[0]);
        return f[0] + l.x * (f[1] - f[0]) + l.y * (f[2] - f[0]) + l.z * (f[3] - f[0]);
    }
    vec3 from = track.pc;
    track.pc += track.step + track.bend;
    sm_poly_newton(poly, x, track.pc);
    vec3 step = track.samples > 0u ? track.pc - from : vec3(0.0f);
    track.bend = track.samples > 1u ? step - track.step : vec3(0.0f);
    track.step = step;
    track.samples += 1u;
    return sm_poly_at(poly, track.pc).w;
}

// The tet's barycentric map for sm_element_value (identity for a flat tet, or another type).
SM_INLINE mat3 sm_tet_inverse(uint type, SM_IN_ARRAY(vec3, p, 8)) {
    if (type != SM_TET) return mat3(1.0f);
    mat3 m = mat3(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
    return determinant(m) != 0.0f ? inverse(m) : mat3(1.0f);
}

// The points and values (less offset) of an element of this type with ids v, zero past its
// vertex count.
SM_INLINE void sm_load_element(ClusterRecord c, uint type, SM_IN_ARRAY(uint, v, 8), float offset, SM_OUT_ARRAY(vec3, p, 8),
                               SM_OUT_ARRAY(float, f, 8)) {
    for (uint i = 0u; i < 8u; ++i) {
        bool used = i < SM_VERTEX_COUNT[type];
        vec4 pf = used ? sm_vertex(c, v[i]) : vec4(0.0f, 0.0f, 0.0f, offset);
        p[i] = vec3(pf);
        f[i] = pf.w - offset;
    }
}

SM_END

#endif
