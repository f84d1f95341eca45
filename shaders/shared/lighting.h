// The marcher's lighting (march.h, thesis 3.4): Phong, gradient probes and, where SM_LIGHTING != 0,
// shadows, occlusion and sm_shade_lit. Needs the element steps, sampling and segment search.
#ifndef SM_LIGHTING_H
#define SM_LIGHTING_H

SM_BEGIN

// The unit direction from x toward the light, for a sample seen along the unit ray direction d.
SM_INLINE vec3 sm_toward_light(FrameParams f, vec3 x, vec3 d) {
    if (f.light_kind == SM_LIGHT_DIRECTIONAL) return f.light;
    vec3 to = (f.light_kind == SM_LIGHT_POINT ? f.light : f.camera.eye) - x;
    return length(to) > 0.0f ? normalize(to) : -d;
}

// Phong with the field's gradient g as the normal, two-sided (a gradient's sign says nothing
// about which side is lit), lit from the unit direction l through transmittance shadow and with
// the fraction ambient of the ambient light (1 and 1: no shadow, no occlusion), for a sample
// seen along the unit ray direction d. Where the field is flat there is no normal: the colour is
// left as it is, less what the shadow and the occlusion take from it. Clamped to 1: a sample's
// colour is a reflectance, as the table's colours are.
SM_INLINE vec3 sm_phong(FrameParams f, vec3 colour, vec3 g, vec3 l, vec3 d, float shadow, float ambient) {
    float len = length(g);
    if (!(len > 0.0f) || isinf(len)) return colour * (f.phong.x * ambient + (1.0f - f.phong.x) * shadow);
    vec3 n = g / len;
    vec3 h = normalize(l - d);
    float diffuse = abs(dot(n, l));
    float specular = pow(abs(dot(n, h)), f.phong.w);
    return min(colour * (ambient * f.phong.x + shadow * f.phong.y * diffuse) + vec3(shadow * f.phong.z * specular), vec3(1.0f));
}

// ---- gradients (thesis 3.4.1) -------------------------------------------------------------------

// The element's interpolated field at x and its derivative there: (value, d/dx, d/dy, d/dz).
SM_INLINE vec4 sm_element_gradient(uint type, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(float, f, 8), vec3 x) {
    if (type == SM_TET) {
        mat3 to_bary = sm_tet_inverse(type, p);
        vec3 df = vec3(f[1] - f[0], f[2] - f[0], f[3] - f[0]);
        return vec4(f[0] + dot(to_bary * (x - p[0]), df), transpose(to_bary) * df);
    }
    IsoPoly m = sm_iso_poly(type, p, f);
    vec3 pc = sm_parametric_centre(type);
    sm_poly_newton(m, x, pc);
    vec4 dr, ds, dt;
    sm_poly_derivatives(m, pc, dr, ds, dt);
    mat3 J = mat3(vec3(dr), vec3(ds), vec3(dt));  // columns: the point's derivatives along r, s, t
    vec3 g = determinant(J) != 0.0f ? inverse(transpose(J)) * vec3(dr.w, ds.w, dt.w) : vec3(0.0f);
    return vec4(sm_poly_at(m, pc).w, g);
}

// A probe crosses at most this many elements: a gradient step is a sample spacing, which few
// elements are shorter than.
SM_CONST uint SM_MAX_PROBE_STEPS = 16u;

// The field at x + h dir (dir a unit vector), less the value at v0[0], found by marching from element (type, e), whose ids
// in VTK order are v0 and which holds x, through the cluster's elements as a ray does; where the
// march leaves the cluster first, the field where it left. reached: how far the value is from x,
// h or less. A probe that loses its way (along an edge or through a vertex, where no exit face
// passes the left tests or the steps run out) extends the start element's own field at x by h
// along its derivative instead (sm_element_gradient): exact for a linear field, where a value
// extrapolated from an element that does not hold the point would not be. Values
// are taken relative to one of x's own so that the taps' difference does not cancel away the
// precision of a field far from zero (CPU and GPU then agree on the normal).
SM_INLINE float sm_probe(ClusterRecord c, uint type, uint e, SM_IN_ARRAY(uint, v0, 8), vec3 x, vec3 dir, float h,
                         SM_OUT(float) reached) {
    RayBasis ray = sm_ray_basis(x, dir);
    uint start_type = type;
    float offset = sm_vertex(c, v0[0]).w;
    uint v[8];
    for (uint i = 0u; i < 8u; ++i) v[i] = i < SM_VERTEX_COUNT[type] ? v0[i] : 0u;
    uint K[4] = SM_ARRAY(uint, 4) SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT SM_ARRAY_END;
    uint n = 0u;  // from inside the first element, no face is behind the probe
    vec3 p[8];
    vec2 q[8];
    float f[8];
    sm_load_element(c, type, v, offset, p, f);
    // Most taps lie in the sample's own element: then its field there, with no march.
    float here;
    if (sm_inside_value(type, p, f, x + h * dir, here)) {
        reached = h;
        return here;
    }
    float t = 0.0f;
    bool lost = false;
    for (uint step = 0u; step < SM_MAX_PROBE_STEPS && !lost; ++step) {
        for (uint i = 0u; i < 8u; ++i) q[i] = sm_project(ray, p[i]);
        ElementExit leave = sm_exit_face(type, p, q, v, K, n, ray);
        lost = leave.face == SM_NO_ELEMENT || !leave.crossed;
        uint next = SM_NO_ELEMENT;
        if (!lost) {
            t = clamp(leave.t, 0.0f, h);
            if (leave.t < h) next = sm_neighbor(c, type, e * SM_FACE_COUNT[type] + leave.face);
            if (leave.t >= h || next == SM_NO_ELEMENT) break;  // the tap, or the shell before it
        }
        uint next_type = sm_element_type(next), next_e = sm_element_index(next);
        uint w[8];
        for (uint i = 0u; i < 8u; ++i) w[i] = 0u;
        lost = lost || next_e >= c.element_count[next_type] || !sm_element_vertices(c, next_type, next_e, leave.K, leave.n, w) ||
               step + 1u == SM_MAX_PROBE_STEPS;
        type = next_type;
        e = next_e;
        for (uint i = 0u; i < 8u; ++i) v[i] = w[i];
        for (uint i = 0u; i < 4u; ++i) K[i] = leave.K[i];
        n = leave.n;
        if (!lost) sm_load_element(c, type, v, offset, p, f);
    }
    if (lost) {
        sm_load_element(c, start_type, v0, offset, p, f);
        vec4 at_x = sm_element_gradient(start_type, p, f, x);
        reached = h;
        return at_x.x + h * dot(vec3(at_x.y, at_x.z, at_x.w), dir);
    }
    reached = t;
    SampleTrack track = sm_sample_track(type);
    return sm_element_value(type, p, f, sm_tet_inverse(type, p), sm_iso_poly(type, p, f), x + t * dir, track);
}

// The gradient at x, in element (type, e) with ids v: central differences over fp.gradient_step
// along each axis, each tap marched to (sm_probe), so that taps in other elements are still
// right. At the shell the difference is one-sided.
SM_INLINE vec3 sm_gradient(FrameParams fp, ClusterRecord c, uint type, uint e, SM_IN_ARRAY(uint, v, 8), vec3 x) {
    // One probe call in a loop over the six taps, not six calls: each call is a copy of the march.
    vec3 rise = vec3(0.0f), run = vec3(0.0f);
    for (uint k = 0u; k < 6u; ++k) {
        uint a = k >> 1u;
        float sign = (k & 1u) == 0u ? 1.0f : -1.0f;
        vec3 axis = vec3(a == 0u ? 1.0f : 0.0f, a == 1u ? 1.0f : 0.0f, a == 2u ? 1.0f : 0.0f);
        float reached;
        float value = sm_probe(c, type, e, v, x, sign * axis, fp.gradient_step, reached);
        rise += (sign * value) * axis;
        run += reached * axis;
    }
    return vec3(run.x > 0.0f ? rise.x / run.x : 0.0f, run.y > 0.0f ? rise.y / run.y : 0.0f, run.z > 0.0f ? rise.z / run.z : 0.0f);
}

#if SM_LIGHTING != 0
// ---- volumetric shadows (thesis 3.4.2) ----------------------------------------------------------

// The fraction of light that one segment lets through on [max(t_in, t_lo), t_hi): the product of
// 1 - opacity over its samples t_k = (k + 1/2) s, s = shadow_step dt, each in the middle of the
// stretch it stands for (so that a coarse spacing neither skips nor doubles a part of the ray),
// each sample's opacity a over dt taken to the spacing, 1 - (1 - a)^shadow_step; marched as
// sm_march_segment marches (every type through the general step, since this runs inside a lit
// sample). From the element behind entry face K (n ids), or, where n = 0, from inside element
// `code` with ids `inside`. t_end: where the march stopped (the shell, t_hi or a lost way).
SM_INLINE float sm_segment_transmittance(FrameParams fp, ClusterRecord c, RayBasis ray, uint code, SM_IN_ARRAY(uint, entry, 4),
                                         uint n, SM_IN_ARRAY(uint, inside, 8), float t_in, float t_lo, float t_hi,
                                         SM_OUT(float) t_end) {
    float through = 1.0f;
    t_end = t_in;
    uint K[4] = SM_ARRAY(uint, 4) entry[0], entry[1], entry[2], entry[3] SM_ARRAY_END;
    float spacing = fp.shadow_step * fp.dt;
    int k = max(int(ceil(max(t_in, t_lo) / spacing - 0.5f)), 0);
    uint previous = SM_NO_ELEMENT;
    uint missed = 0u;
    uint stalled = 0u;
    for (uint step = 0u; step < fp.max_steps; ++step) {
        uint type = sm_element_type(code);
        uint index = sm_element_index(code);
        if (code == SM_NO_ELEMENT || index >= c.element_count[type]) break;
        uint v[8];
        for (uint i = 0u; i < 8u; ++i) v[i] = n == 0u ? inside[i] : 0u;
        if (n != 0u && !sm_element_vertices(c, type, index, K, n, v)) break;
        vec3 p[8];
        float f[8];
        ElementExit x;
        float t_out;
        if (!sm_exit_through(c, ray, type, v, K, n, t_in, missed, stalled, p, f, x, t_out)) break;
        t_end = t_out;
        mat3 to_bary = sm_tet_inverse(type, p);
        IsoPoly poly = sm_iso_poly(type, p, f);
        SampleTrack track = sm_sample_track(type);
        for (; (float(k) + 0.5f) * spacing < min(t_out, t_hi); ++k) {
            float value = sm_element_value(type, p, f, to_bary, poly, ray.o + ((float(k) + 0.5f) * spacing) * ray.d, track);
            if (isnan(value) || isinf(value)) continue;
            float clear = 1.0f - sm_tf_sample(fp, value).w;
            through *= fp.shadow_step == 1.0f ? clear : pow(clear, fp.shadow_step);
            if (1.0f - through >= fp.termination) return through;
        }
        for (uint i = 0u; i < 4u; ++i) K[i] = x.K[i];
        n = x.n;
        uint next = sm_neighbor(c, type, index * SM_FACE_COUNT[type] + x.face);
        if (next == SM_NO_ELEMENT || t_out >= t_hi || (next == previous && !x.back)) break;
        previous = code;
        code = next;
        t_in = t_out;
    }
    return through;
}

// The fraction of light that reaches o from o + reach d, over the samples t in [0, reach) of
// every segment of every cluster the ray crosses. The march starts at o, inside element `code`
// of cluster c with ids v, so a ray shorter than the way to the shell (an AO ray) marches only
// its reach, and none starts with a shell query. It goes from o toward the light, against the
// way the light travels, which the product of transmittances does not mind; a light inside the
// volume is dimmed only by what lies before it. From the shell on, each segment is found as a
// primary ray finds it. code = SM_NO_ELEMENT: o is in no element known, and every segment is
// found that way, from t = 0.
SM_INLINE float sm_transmittance(SM_SCENE scene, FrameParams fp, ClusterRecord c, uint code, SM_IN_ARRAY(uint, v, 8), vec3 o, vec3 d,
                                 float reach) {
    RayBasis ray = sm_ray_basis(o, d);
    float through = 1.0f;
    float t_from = 0.0f;
    float t_floor = 0.0f;
    bool inside = code != SM_NO_ELEMENT;
    bool last = false;
    for (uint s = 0u; s < fp.max_segments && 1.0f - through < fp.termination && !last; ++s) {
        float t_exit = reach, t_entry = 0.0f, t_lo = 0.0f;
        uint n = 0u;
        uint K[4] = SM_ARRAY(uint, 4) SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT, SM_NO_ELEMENT SM_ARRAY_END;
        ClusterRecord segment_cluster = c;
        if (!inside) {
            uint found = sm_next_segment(scene, fp, o, d, t_from, t_exit, segment_cluster, K, n, code, t_entry, last);
            if (found == SM_SEGMENT_NONE) break;
            t_lo = t_floor;
            t_floor = t_exit;
            t_from = t_exit + max(1e-6f * abs(t_exit), 1e-12f);
            if (found == SM_SEGMENT_SKIP) continue;
            if (t_entry >= reach) break;
        }
        float t_end;
        through *= sm_segment_transmittance(fp, segment_cluster, ray, code, K, n, v, t_entry, t_lo, min(t_exit, reach), t_end);
        if (inside) {
            inside = false;
            t_exit = t_end;
            t_floor = t_end;
            t_from = t_end + max(1e-6f * abs(t_end), 1e-12f);
        }
        if (t_exit >= reach) break;
    }
    return through;
}

// The light that reaches x, a sample inside element `code` of cluster c with ids v, seen along d,
// every ray through the one sm_transmittance call in the loop below (each call site is inlined,
// a copy of the march to compile):
// - shadow (thesis 3.4.2): the fraction of the light that the volume lets through to x, from the
//   light's position (the eye for a headlight), or from light_reach away toward a directional
//   light;
// - ambient (thesis 3.4.3): the mean transmittance to x from fp.ao_rays points at ao_radius
//   around it, as from point lights there, over the hemisphere toward the eye. The pattern is
//   fixed, the same for every sample, so images are reproducible: ray i of n leaves at
//   cos(theta) = 1 - (i + 1/2) / n from the way back to the eye (even in solid angle), turned i
//   golden angles about it.
// Each is 1 where the frame does not ask for it.
SM_INLINE void sm_light_reaching(SM_SCENE scene, FrameParams fp, ClusterRecord c, uint code, SM_IN_ARRAY(uint, v, 8), vec3 x, vec3 d,
                                 SM_OUT(float) shadow, SM_OUT(float) ambient) {
    shadow = 1.0f;
    ambient = 1.0f;
    RayBasis axes = sm_ray_basis(x, -d);
    uint n = min(fp.ao_rays, SM_MAX_AO_RAYS);
    float sum = 0.0f;
    for (uint r = fp.shadows != 0u ? 0u : 1u; r <= n; ++r) {  // ray 0: the shadow ray
        vec3 dir;
        float reach;
        if (r == 0u && fp.light_kind == SM_LIGHT_DIRECTIONAL) {
            reach = fp.light_reach;
            dir = fp.light;
        } else if (r == 0u) {
            vec3 to = (fp.light_kind == SM_LIGHT_POINT ? fp.light : fp.camera.eye) - x;
            reach = length(to);
            dir = reach > 0.0f ? to / reach : -d;
        } else {
            float cos_theta = 1.0f - (float(r) - 0.5f) / float(n);
            float sin_theta = sqrt(max(0.0f, 1.0f - cos_theta * cos_theta));
            float phi = 2.39996323f * float(r - 1u);
            dir = (sin_theta * cos(phi)) * axes.u + (sin_theta * sin(phi)) * axes.w + cos_theta * axes.d;
            reach = fp.ao_radius;
        }
        float through = reach > 0.0f ? sm_transmittance(scene, fp, c, code, v, x, dir, reach) : 1.0f;
        if (r == 0u)
            shadow = through;
        else
            sum += through;
    }
    if (n > 0u) ambient = sum / float(n);
}

// sm_shade for a lit frame: Phong with the gradient at x as the normal, the light that the
// volume lets through to x, and the ambient light that reaches it, each where the frame asks for
// it. A sample that shows nothing is left unlit, since it adds nothing: no gradient and no
// shadow or occlusion rays.
SM_INLINE vec4 sm_shade_lit(SM_SCENE scene, FrameParams fp, ClusterRecord c, uint type, uint e, SM_IN_ARRAY(uint, v, 8), vec4 acc,
                            float value, vec3 x, vec3 d) {
    if (isnan(value) || isinf(value)) return acc;
    vec4 s = sm_tf_sample(fp, value);
    if (!(s.w > 0.0f)) return acc;
    vec3 colour = vec3(s.x, s.y, s.z);
    float shadow, ambient;
    sm_light_reaching(scene, fp, c, sm_encode_element(type, e), v, x, d, shadow, ambient);
    if (fp.shading == SM_SHADING_PHONG)
        colour = sm_phong(fp, colour, sm_gradient(fp, c, type, e, v, x), sm_toward_light(fp, x, d), d, shadow, ambient);
    else
        colour *= shadow * ambient;
    return sm_blend(acc, colour, s.w);
}
#endif

SM_END

#endif
