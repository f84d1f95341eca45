// The marcher (thesis 3.2-3.3) under the rendering contract of docs/rendering-contract.md,
// written once for the GPU (shaders/march.comp) and the CPU reference (renderer/reference/).
// Before including this file each side defines the buffer accessors (among them sm_vertex: a
// point's x, y, z and its value in w, read together) and the two shell queries:
//   bool sm_find_exit(SM_SCENE scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim,
//                     out uint entry)
//     the nearest shell triangle at t >= tmin that the ray leaves through (front faces culled);
//     entry: the triangle of the same cluster the ray last entered by before it, at t >= tmin,
//     where the search knows it, else SM_NO_ELEMENT;
//   bool sm_find_entry(SM_SCENE scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim)
//     the nearest triangle of that cluster at t >= tmin that the ray d leaves through, that is,
//     for the backward ray from an exit point, the face where the forward ray entered;
//   void sm_note_segment(FrameParams fp, uint steps, bool lost)
//     a segment marched that many elements, and lost its way (or used up fp.max_steps).
#ifndef SM_MARCH_H
#define SM_MARCH_H

#include "abi.h"
#include "interpolate.h"

// Which frames the marcher is compiled for: 0 unlit only, 1 lit only (fp.shading, thesis 3.4.1),
// 2 both, as fp.shading says. The GPU has a shader variant of each of the first two (march,
// march_lit, ...), so that unlit frames run, and compile, the marcher without the gradient probes
// in it; the CPU reference has both.
#ifndef SM_LIGHTING
#ifdef __cplusplus
#define SM_LIGHTING 2
#else
#define SM_LIGHTING 0
#endif
#endif

// A SIMD group's pass through a march loop: its lanes (added to stat simd) and those at work in
// it (stat lanes); counted by the benchmarks' variant only (SM_COUNT_STEPS), which defines it.
#ifndef SM_NOTE_LANES
#define SM_NOTE_LANES(lanes, simd)
#endif

SM_BEGIN

// ---- camera ------------------------------------------------------------------------------------

// The primary ray through the centre of pixel (i, j), row 0 at the top.
SM_INLINE vec3 sm_primary_ray(Camera c, uint i, uint j, uint width, uint height) {
    float sx = (2.0f * (float(i) + 0.5f) / float(width) - 1.0f) * c.tan_half_fovy * c.aspect;
    float sy = (1.0f - 2.0f * (float(j) + 0.5f) / float(height)) * c.tan_half_fovy;
    return normalize(c.forward + sx * c.right + sy * c.up);
}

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

// ---- exit faces: ray-centric 2D left tests ------------------------------------------------------

// Two axes across the ray; with the ray direction they form a right-handed frame, so a
// triangle in outward order that the ray leaves through projects counter-clockwise.
struct RayBasis {
    vec3 o;
    vec3 d;
    vec3 u;
    vec3 w;
};

SM_INLINE RayBasis sm_ray_basis(vec3 o, vec3 d) {
    RayBasis r;
    r.o = o;
    r.d = d;
    vec3 a = abs(d.x) < 0.9f ? vec3(1.0f, 0.0f, 0.0f) : vec3(0.0f, 1.0f, 0.0f);
    r.u = normalize(cross(a, d));
    r.w = cross(d, r.u);
    return r;
}

SM_INLINE vec2 sm_project(RayBasis r, vec3 p) {
    vec3 q = p - r.o;
    return vec2(dot(q, r.u), dot(q, r.w));
}

// Twice the signed area of (ray, a, b) across the ray: positive when the ray passes left of edge
// a->b. Computed from the edge taken in increasing id order and negated afterwards, so the two
// elements sharing the edge agree exactly.
SM_INLINE float sm_edge(vec2 qa, vec2 qb, uint ia, uint ib) {
    bool flip = ia > ib;
    vec2 p = flip ? qb : qa;
    vec2 q = flip ? qa : qb;
    float e = p.x * q.y - p.y * q.x;
    return flip ? -e : e;
}

// Whether the ray passes left of edge a->b, from its sm_edge value e; a ray exactly on the edge
// counts as left of its increasing-id direction only.
SM_INLINE bool sm_is_left(float e, uint ia, uint ib) { return ia > ib ? e > 0.0f : e >= 0.0f; }

SM_INLINE bool sm_left(vec2 qa, vec2 qb, uint ia, uint ib) { return sm_is_left(sm_edge(qa, qb, ia, ib), ia, ib); }

// How far left of edge a->b the ray passes (negative: right), for choosing among near misses.
SM_INLINE float sm_edge_value(vec2 qa, vec2 qb) {
    return (qa.x * qb.y - qa.y * qb.x) / max(length(qb - qa), 1e-30f);
}

// t where the ray meets the plane of triangle (a, b, c); false when it runs parallel to it.
SM_INLINE bool sm_plane_t(vec3 o, vec3 d, vec3 a, vec3 b, vec3 c, SM_OUT(float) t) {
    vec3 n = cross(b - a, c - a);
    float dn = dot(n, d);
    t = 0.0f;
    if (dn == 0.0f) return false;
    t = dot(n, a - o) / dn;
    return true;
}

// Whether the entry face K (n ids) holds id. K[3] is unused when n is 3.
SM_INLINE bool sm_in_entry(SM_IN_ARRAY(uint, K, 4), uint n, uint id) {
    return K[0] == id || K[1] == id || K[2] == id || (n == 4u && K[3] == id);
}

// Whether face f of the element is the one it was entered by (the same ids as K). A quad face is
// known by one diagonal: no other face of a pyramid, wedge or hexahedron holds both ends of it, so
// the face that holds K[0] and K[2] is K, in 8 comparisons where matching every id takes 16 (and
// each step tests every face). Where K is no face of the element, which only a broken mesh gives,
// this may name a face that the full match would not; the march's bounds hold either way.
SM_INLINE bool sm_is_entry(uint type, uint f, SM_IN_ARRAY(uint, v, 8), SM_IN_ARRAY(uint, K, 4), uint n) {
    if (sm_face_size(type, f) != n) return false;
    if (n == 4u) {
        bool a = false, c = false;
        for (uint k = 0u; k < 4u; ++k) {
            uint id = v[sm_face_vertex(type, f, k)];
            a = a || id == K[0];
            c = c || id == K[2];
        }
        return a && c;
    }
    bool all = true;
    for (uint k = 0u; k < 3u; ++k) all = all && sm_in_entry(K, n, v[sm_face_vertex(type, f, k)]);
    return all;
}

// The search for the face an element is left by: the face and where the ray meets its plane;
// while no face has passed the left tests, the nearest miss. K and n: the face as the neighbour
// behind it sees it, its entry face.
//
// A quad that is not planar can be crossed twice: where it bends away from the element, a ray
// near its diagonal enters by one triangle and leaves by the other, back into the element it came
// from. So the entry face is tried too, in the same pass: a triangle of it that passes all three
// left tests (the one the ray entered by cannot: the ray runs the other way through it) is kept
// in back_face and back_t, and taken only where no other face passes.
struct ElementExit {
    uint face;       // SM_NO_ELEMENT until a face passes or misses
    float t;         // world units along the ray
    float miss;      // how far left of its edges the nearest miss passed (negative)
    bool crossed;    // face passed all three left tests of one of its triangles
    bool back;       // face is the entry face, left by its other triangle: back into the element before
    uint back_face;  // the entry face where one of its triangles passed, else SM_NO_ELEMENT
    float back_t;
    uint back_K[4];  // back_face as the element before sees it
    uint back_n;
    uint K[4];
    uint n;
};

// The search's two passes over the faces: crossings, then, only where none passed, the nearest
// miss (which most steps never need), so that the misses' square roots and divisions are spared
// wherever no lane of a SIMD group (or a GPU's warp) needs them: a flange frame about 6% faster on
// lavapipe. A loop over the passes, kept a loop, so that the faces' code is compiled once: unrolled,
// it made lavapipe compile the marcher twice as long.
SM_CONST uint SM_PASS_CROSSINGS = 0u;
SM_CONST uint SM_PASS_MISSES = 1u;

// Tries triangle (a, b, c) of face f, in outward order, given by its points, projections and ids,
// in that pass; entry: f is the entry face.
SM_INLINE void sm_try_triangle(RayBasis ray, vec3 pa, vec3 pb, vec3 pc, vec2 qa, vec2 qb, vec2 qc, uint ia, uint ib, uint ic,
                               uint f, bool entry, uint pass, SM_INOUT(ElementExit) x) {
    // The three tests taken together, not one after another: a chain of && over calls compiles to
    // a chain of branches, which a SIMD driver runs under masks, testing at each whether any lane
    // is left (4% of a flange frame on lavapipe).
    bool ab = sm_left(qa, qb, ia, ib), bc = sm_left(qb, qc, ib, ic), ca = sm_left(qc, qa, ic, ia);
    if (pass == SM_PASS_CROSSINGS && ab && bc && ca) {
        float t;
        sm_plane_t(ray.o, ray.d, pa, pb, pc, t);
        if (!entry) {
            x.face = f;
            x.crossed = true;
            x.t = t;
        } else if (x.back_face == SM_NO_ELEMENT) {
            x.back_face = f;
            x.back_t = t;
        }
        return;
    }
    if (entry || pass == SM_PASS_CROSSINGS) return;
    float miss = min(sm_edge_value(qa, qb), min(sm_edge_value(qb, qc), sm_edge_value(qc, qa)));
    if (miss > x.miss) {
        x.miss = miss;
        x.face = f;
        sm_plane_t(ray.o, ray.d, pa, pb, pc, x.t);
    }
}

// Tries face f of the element in that pass unless a face has passed already. Called with constant
// f (and, unlit, type), so that every array index below is a constant: private arrays indexed at
// run time are spilled to memory (and gathered per lane on a SIMD CPU driver).
SM_INLINE void sm_try_face(uint type, uint f, uint pass, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(vec2, q, 8), SM_IN_ARRAY(uint, v, 8),
                           SM_IN_ARRAY(uint, K, 4), uint n, RayBasis ray, SM_INOUT(ElementExit) x) {
    if (x.crossed) return;
    bool entry = sm_is_entry(type, f, v, K, n);
    if (entry && pass == SM_PASS_MISSES) return;
    uint a = sm_face_vertex(type, f, 0u), b = sm_face_vertex(type, f, 1u), c = sm_face_vertex(type, f, 2u);
    if (sm_face_size(type, f) == 3u) {
        sm_try_triangle(ray, p[a], p[b], p[c], q[a], q[b], q[c], v[a], v[b], v[c], f, entry, pass, x);
    } else {
        uint d = sm_face_vertex(type, f, 3u);
        uint ia = v[a], ib = v[b], ic = v[c], id = v[d];
        uint g[4] = SM_ARRAY(uint, 4) ia, ib, ic, id SM_ARRAY_END;
        // Split along a-c, or else along b-d, which is the quad turned by one vertex: either way
        // the halves are (r0, r1, r2) and (r0, r2, r3), so each is tried once, where a branch per
        // split had a SIMD group (or a GPU's warp), whose lanes split faces both ways, try four.
        bool ac = sm_quad_split(g) % 2u == 0u;
        vec3 pa = p[a], pb = p[b], pc = p[c], pd = p[d];
        vec2 qa = q[a], qb = q[b], qc = q[c], qd = q[d];
        vec3 p0 = ac ? pa : pb, p1 = ac ? pb : pc, p2 = ac ? pc : pd, p3 = ac ? pd : pa;
        vec2 q0 = ac ? qa : qb, q1 = ac ? qb : qc, q2 = ac ? qc : qd, q3 = ac ? qd : qa;
        uint r0 = ac ? ia : ib, r1 = ac ? ib : ic, r2 = ac ? ic : id, r3 = ac ? id : ia;
        sm_try_triangle(ray, p0, p1, p2, q0, q1, q2, r0, r1, r2, f, entry, pass, x);
        if (!x.crossed) sm_try_triangle(ray, p0, p2, p3, q0, q2, q3, r0, r2, r3, f, entry, pass, x);
    }
    if (x.face == f) x.n = sm_entry_face(type, f, v, x.K);
    else if (entry && x.back_face == f) x.back_n = sm_entry_face(type, f, v, x.back_K);
}

// One pass over the element's faces.
SM_INLINE void sm_try_faces(uint type, uint pass, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(vec2, q, 8), SM_IN_ARRAY(uint, v, 8),
                            SM_IN_ARRAY(uint, K, 4), uint n, RayBasis ray, SM_INOUT(ElementExit) x) {
    sm_try_face(type, 0u, pass, p, q, v, K, n, ray, x);
    sm_try_face(type, 1u, pass, p, q, v, K, n, ray, x);
    sm_try_face(type, 2u, pass, p, q, v, K, n, ray, x);
    sm_try_face(type, 3u, pass, p, q, v, K, n, ray, x);
    if (SM_FACE_COUNT[type] > 4u) sm_try_face(type, 4u, pass, p, q, v, K, n, ray, x);
    if (SM_FACE_COUNT[type] > 5u) sm_try_face(type, 5u, pass, p, q, v, K, n, ray, x);
}

// The face the ray leaves the element by, and where: a face other than its entry face, or else
// the other half of an entry quad (back). When no face passes all three tests (crossed is then
// false), the ray does not cross the element by these tests: the shell query that chose the entry
// triangle decided an edge-on or through-an-edge hit the other way, or the march has lost its way
// in a broken mesh. Then the face the ray misses by the least is taken, which leads into the
// element the tests agree with.
// face is SM_NO_ELEMENT only for an element with no faces to leave by.
SM_INLINE ElementExit sm_exit_face(uint type, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(vec2, q, 8), SM_IN_ARRAY(uint, v, 8),
                                   SM_IN_ARRAY(uint, K, 4), uint n, RayBasis ray) {
    ElementExit x;
    x.face = SM_NO_ELEMENT;
    x.t = 0.0f;
    x.miss = -3.0e38f;
    x.crossed = false;
    x.back = false;
    x.back_face = SM_NO_ELEMENT;
    x.back_t = 0.0f;
    for (uint i = 0u; i < 4u; ++i) {
        x.K[i] = SM_NO_ELEMENT;
        x.back_K[i] = SM_NO_ELEMENT;
    }
    x.n = 0u;
    x.back_n = 0u;
    SM_DONT_UNROLL for (uint pass = SM_PASS_CROSSINGS; pass <= SM_PASS_MISSES; ++pass) {
        if (pass == SM_PASS_MISSES && (x.crossed || x.back_face != SM_NO_ELEMENT)) break;
        sm_try_faces(type, pass, p, q, v, K, n, ray, x);
    }
    if (!x.crossed && x.back_face != SM_NO_ELEMENT) {
        x.face = x.back_face;
        x.t = x.back_t;
        x.crossed = true;
        x.back = true;
        for (uint i = 0u; i < 4u; ++i) x.K[i] = x.back_K[i];
        x.n = x.back_n;
    }
    return x;
}

// ---- tetrahedra: one vertex per step -------------------------------------------------------------

// A vertex as the ray sees it: q = (u, w) across the ray and z, the t of its foot on the ray; f
// its value.
struct RayVertex {
    vec3 q;
    float f;
};

SM_INLINE RayVertex sm_ray_vertex(ClusterRecord c, RayBasis r, uint id) {
    vec4 pf = sm_vertex(c, id);
    vec3 x = vec3(pf) - r.o;
    RayVertex rv;
    rv.q = vec3(dot(x, r.u), dot(x, r.w), dot(x, r.d));
    rv.f = pf.w;
    return rv;
}

// Where the ray crosses triangle (a, b, c), counter-clockwise across the ray: t and the value
// there, from the 2D weights, which are clamped so that a ray on an edge stays on it.
SM_INLINE vec2 sm_triangle_point(RayVertex a, RayVertex b, RayVertex c, float wa, float wb, float wc) {
    wa = max(wa, 0.0f);
    wb = max(wb, 0.0f);
    wc = max(wc, 0.0f);
    float sum = wa + wb + wc;
    if (!(sum > 0.0f)) {
        wa = wb = wc = 1.0f;
        sum = 3.0f;
    }
    return vec2(wa * a.q.z + wb * b.q.z + wc * c.q.z, wa * a.f + wb * b.f + wc * c.f) / sum;
}

// The value where the ray enters a tet by face K (ids and their RayVertex e, outward order, so
// (K0, K2, K1) is counter-clockwise across the ray).
SM_INLINE float sm_tet_entry_value(SM_IN_ARRAY(uint, K, 4), SM_IN_ARRAY(RayVertex, e, 3)) {
    vec2 q0 = vec2(e[0].q.x, e[0].q.y), q1 = vec2(e[1].q.x, e[1].q.y), q2 = vec2(e[2].q.x, e[2].q.y);
    return sm_triangle_point(e[0], e[2], e[1], sm_edge(q2, q1, K[2], K[1]), sm_edge(q1, q0, K[1], K[0]),
                             sm_edge(q0, q2, K[0], K[2])).y;
}

// One step through tet e, entered by face K whose vertices the ray sees as e[]: only the fourth
// vertex is read. Inside a tet the field is linear, so the exit's value, found from the same 2D
// weights as the exit face, is all the samples need. The ray leaves by the face opposite entry
// vertex m, (K[m+2], K[m+1], apex) in outward order, where the left tests of the apex's edges to
// K[m+1] and K[m+2] differ. On return K and rv are the neighbour's entry face, out_point.x the
// exit's t and out_point.y its value. False, with nothing changed, when the apex's three tests agree: then the
// ray does not pass inside the entry face by these tests, and the general step decides.
SM_INLINE bool sm_tet_step(ClusterRecord c, RayBasis ray, uint e, SM_INOUT_ARRAY(uint, K, 4), SM_INOUT_ARRAY(RayVertex, rv, 3),
                           SM_OUT(uint) face, SM_OUT(vec2) out_point) {
    face = 0u;
    out_point = vec2(0.0f);
    TetRecord record = sm_tet(c, e);
    uint apex = record.vx ^ K[0] ^ K[1] ^ K[2];
    if (apex >= c.point_count) return false;
    RayVertex a = sm_ray_vertex(c, ray, apex);
    vec2 qa = vec2(a.q.x, a.q.y);
    float s0 = sm_edge(qa, vec2(rv[0].q.x, rv[0].q.y), apex, K[0]);
    float s1 = sm_edge(qa, vec2(rv[1].q.x, rv[1].q.y), apex, K[1]);
    float s2 = sm_edge(qa, vec2(rv[2].q.x, rv[2].q.y), apex, K[2]);
    bool l0 = sm_is_left(s0, apex, K[0]), l1 = sm_is_left(s1, apex, K[1]), l2 = sm_is_left(s2, apex, K[2]);
    uint m = l2 && !l1 ? 0u : (l0 && !l2 ? 1u : (l1 && !l0 ? 2u : 3u));
    if (m == 3u) return false;
    // Rotated so that the vertex opposite the exit comes first: the exit face is (x, y, apex).
    uint opposite = m == 0u ? K[0] : (m == 1u ? K[1] : K[2]);
    uint iy = m == 0u ? K[1] : (m == 1u ? K[2] : K[0]);
    uint ix = m == 0u ? K[2] : (m == 1u ? K[0] : K[1]);
    RayVertex y = m == 0u ? rv[1] : (m == 1u ? rv[2] : rv[0]);
    RayVertex x = m == 0u ? rv[2] : (m == 1u ? rv[0] : rv[1]);
    float sy = m == 0u ? s1 : (m == 1u ? s2 : s0);
    float sx = m == 0u ? s2 : (m == 1u ? s0 : s1);
    // Weights on (x, y, apex): each vertex's is the edge function of the edge facing it.
    out_point = sm_triangle_point(x, y, a, -sy, sx, sm_edge(vec2(x.q.x, x.q.y), vec2(y.q.x, y.q.y), ix, iy));
    // The neighbour table follows the stored vertex order, where VTK's face f is opposite vertex
    // 2, 0, 1, 3.
    uint v[8];
    sm_tet_vertices(record, K, 3u, v);
    face = v[0] == opposite ? 1u : (v[1] == opposite ? 2u : (v[2] == opposite ? 0u : 3u));
    K[0] = ix;
    K[1] = apex;
    K[2] = iy;
    rv[0] = x;
    rv[1] = a;
    rv[2] = y;
    return true;
}

// ---- one segment --------------------------------------------------------------------------------

// The element's ids in VTK order; false for an element or an id that does not exist, which only
// a broken mesh produces.
SM_INLINE bool sm_element_vertices(ClusterRecord c, uint type, uint e, SM_IN_ARRAY(uint, K, 4), uint n, SM_OUT_ARRAY(uint, v, 8)) {
    if (e >= c.element_count[type]) return false;
    bool ok = true;
    if (type == SM_TET) ok = sm_tet_vertices(sm_tet(c, e), K, n, v);
    else if (type == SM_PYR) ok = sm_pyr_vertices(sm_pyr(c, e), K, n, v);
    else if (type == SM_WED) ok = sm_wed_vertices(sm_wed(c, e), K, n, v);
    else sm_hex_vertices(sm_hex(c, e), v);
    for (uint i = 0u; i < SM_VERTEX_COUNT[type]; ++i) ok = ok && v[i] < c.point_count;
    return ok;
}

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

// A march has lost its way (a broken mesh: neighbours that do not share the face, records that
// do not fit) when, for this many steps in a row, no exit face passes the left tests or t does
// not advance. A ray through a vertex or along an edge of a sound mesh stalls for as many steps as
// it has cells around it, and misses no exit after its first element.
SM_CONST uint SM_MAX_MISSED_EXITS = 8u;
SM_CONST uint SM_MAX_STALLED_STEPS = 32u;

// Where the ray leaves the element of this type with ids v (VTK order), entered by face K (n ids)
// at t_in, or starting inside it at t_in where n = 0 (no face is then its entry face): its points
// p and values f in VTK order (zero past its vertex count), the exit x, and t_out, at least t_in
// and no further on than the element's bounding box allows. False when the march cannot go on:
// no face to leave by, or lost (missed, stalled: the counts of the steps in a row that found no
// crossing exit or did not advance).
SM_INLINE bool sm_exit_through(ClusterRecord c, RayBasis ray, uint type, SM_IN_ARRAY(uint, v, 8), SM_IN_ARRAY(uint, K, 4), uint n,
                               float t_in, SM_INOUT(uint) missed, SM_INOUT(uint) stalled, SM_OUT_ARRAY(vec3, p, 8),
                               SM_OUT_ARRAY(float, f, 8), SM_OUT(ElementExit) x, SM_OUT(float) t_out) {
    t_out = t_in;
    vec2 q[8];
    for (uint i = 0u; i < 8u; ++i) {
        p[i] = vec3(0.0f);
        q[i] = vec2(0.0f);
        f[i] = 0.0f;
    }
    x.face = SM_NO_ELEMENT;
    for (uint i = 0u; i < SM_VERTEX_COUNT[type]; ++i) {
        vec4 pf = sm_vertex(c, v[i]);
        p[i] = vec3(pf);
        f[i] = pf.w;
        q[i] = sm_project(ray, p[i]);
    }
    x = sm_exit_face(type, p, q, v, K, n, ray);
    if (x.face == SM_NO_ELEMENT) return false;
    t_out = x.t;
    missed = x.crossed ? 0u : missed + 1u;
    stalled = t_out > t_in ? 0u : stalled + 1u;
    if (missed > SM_MAX_MISSED_EXITS || stalled > SM_MAX_STALLED_STEPS) return false;
    // No element is longer than its bounding box's diagonal: this bounds the samples even when a
    // degenerate exit plane gives a far-off t.
    vec3 lo = p[0], hi = p[0];
    for (uint i = 1u; i < SM_VERTEX_COUNT[type]; ++i) {
        lo = min(lo, p[i]);
        hi = max(hi, p[i]);
    }
    t_out = clamp(t_out, t_in, t_in + length(hi - lo));
    return true;
}

// sm_exit_through for element e, entered by face K, which gives its ids v; false for a broken one.
SM_INLINE bool sm_element_exit(ClusterRecord c, RayBasis ray, uint type, uint e, SM_IN_ARRAY(uint, K, 4), uint n, float t_in,
                               SM_INOUT(uint) missed, SM_INOUT(uint) stalled, SM_OUT_ARRAY(uint, v, 8), SM_OUT_ARRAY(vec3, p, 8),
                               SM_OUT_ARRAY(float, f, 8), SM_OUT(ElementExit) x, SM_OUT(float) t_out) {
    for (uint i = 0u; i < 8u; ++i) v[i] = 0u;
    if (!sm_element_vertices(c, type, e, K, n, v)) {
        t_out = t_in;
        x.face = SM_NO_ELEMENT;
        return false;
    }
    return sm_exit_through(c, ray, type, v, K, n, t_in, missed, stalled, p, f, x, t_out);
}

// Whether shell triangle i of cluster c is on the hull of the rank's shells (renderer/hull.h): no
// shell triangle lies beyond its plane, so a ray that leaves through it meets none again.
SM_INLINE bool sm_on_hull(ClusterRecord c, uint i) { return i < c.shell_count && ((sm_hull_word(c, i >> 5u) >> (i & 31u)) & 1u) != 0u; }

// The next segment along the ray o + t d after t_from (thesis 3.2): the exit after t_from, then,
// backward from it, the entry face of the same cluster, K (n ids), with the element behind it,
// code, and its t; c: that cluster's record, read once a segment for the search and the march
// both. SM_SEGMENT_SKIP: an exit without a usable entry (none, or a broken shell).
// last: the exit is on the hull (sm_on_hull), so no segment follows it, and the search for one,
// which would visit every BVH node that the rest of the ray passes through, is not made. On the
// flange's bench view a frame is 2.5% faster; on a convex mesh every ray is spared it.
SM_CONST uint SM_SEGMENT_NONE = 0u;
SM_CONST uint SM_SEGMENT_SKIP = 1u;
SM_CONST uint SM_SEGMENT_FOUND = 2u;

SM_INLINE uint sm_next_segment(SM_SCENE scene, FrameParams fp, vec3 o, vec3 d, float t_from, SM_OUT(float) t_exit,
                               SM_OUT(ClusterRecord) c, SM_OUT_ARRAY(uint, K, 4), SM_OUT(uint) n, SM_OUT(uint) code,
                               SM_OUT(float) t_entry, SM_OUT(bool) last) {
    for (uint i = 0u; i < 4u; ++i) K[i] = SM_NO_ELEMENT;
    n = 3u;
    code = SM_NO_ELEMENT;
    t_entry = 0.0f;
    last = true;
    uint cluster, prim, forward_entry;
    if (!sm_find_exit(scene, o, d, t_from, t_exit, cluster, prim, forward_entry) || cluster >= fp.cluster_count) return SM_SEGMENT_NONE;
    c = sm_cluster(fp, cluster);
    last = sm_on_hull(c, prim);
    // Δ (min_segment, thesis 3.2) keeps the backward search from taking a face at the exit itself
    // for the entry. Where it skips the entry of a segment shorter than Δ, as where a ray meets a
    // partition face just inside the surface, the entry found lies before the search began, or
    // none is found: the search is then made again from a hundredth of Δ, so that the sliver and
    // its sample are not lost. An entry the exit search met on the way, after t_from and more than
    // Δ before the exit, is the one the backward search would find, and saves it.
    uint entry_prim = SM_NO_ELEMENT;
    for (uint attempt = 0u; attempt < 3u; ++attempt) {
        uint found = forward_entry;
        float t_hit;
        float skip = attempt == 1u ? c.min_segment : 0.01f * c.min_segment;
        if (attempt == 0u) {
            if (found == SM_NO_ELEMENT) continue;
        } else if (!sm_find_entry(scene, o + t_exit * d, -d, skip, cluster, found)) {
            continue;
        }
        if (found >= c.shell_count) continue;
        ShellTriangle hit = sm_shell(c, found);
        if (max(max(hit.v[0], hit.v[1]), hit.v[2]) >= c.point_count) continue;  // a broken shell
        if (!sm_plane_t(o, d, sm_point(c, hit.v[0]), sm_point(c, hit.v[1]), sm_point(c, hit.v[2]), t_hit)) continue;
        if (attempt == 0u && t_hit > t_exit - c.min_segment) continue;
        entry_prim = found;
        t_entry = t_hit;
        if (t_entry >= t_from - c.min_segment) break;
    }
    if (entry_prim == SM_NO_ELEMENT) return SM_SEGMENT_SKIP;
    ShellTriangle tri = sm_shell(c, entry_prim);
    for (uint i = 0u; i < 3u; ++i) K[i] = tri.v[i];
    if (entry_prim < c.shell_quad_triangles) {
        uint first = entry_prim - entry_prim % 2u;
        sm_shell_quad(sm_shell(c, first), sm_shell(c, first + 1u), K);
        n = 4u;
    }
    if (max(max(K[0], K[1]), max(K[2], n == 4u ? K[3] : 0u)) >= c.point_count) return SM_SEGMENT_SKIP;  // a broken shell
    code = tri.element;
    return SM_SEGMENT_FOUND;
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

// ---- fragment lists (thesis 4.2) ----------------------------------------------------------------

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

// ---- one pixel ----------------------------------------------------------------------------------

SM_INLINE void sm_render_pixel(SM_SCENE scene, FrameParams fp, uint px, uint py) {
    vec3 d = sm_primary_ray(fp.camera, px, py, fp.width, fp.height);
    RayBasis ray = sm_ray_basis(fp.camera.eye, d);
    uint pixel = py * fp.width + px;
    uint stored = 0u;
    uint limit = fp.list_mode == SM_LISTS_STORE ? sm_count(fp, pixel) : fp.capacity;
    float t_from = 0.0f;
    float t_floor = 0.0f;  // the previous segment's exit: no sample before it is taken again
    bool last = false;
    for (uint s = 0u; s < fp.max_segments && !last; ++s) {
        float t_exit, t_entry;
        uint code, n;
        uint K[4];
        ClusterRecord c;
        uint found = sm_next_segment(scene, fp, ray.o, d, t_from, t_exit, c, K, n, code, t_entry, last);
        if (found == SM_SEGMENT_NONE) break;
        t_from = t_exit + max(1e-6f * abs(t_exit), 1e-12f);
        float t_lo = t_floor;
        t_floor = t_exit;
        if (found == SM_SEGMENT_SKIP) continue;
        if (fp.list_mode == SM_LISTS_COUNT) {
            stored += 1u;
            continue;
        }
        Fragment fr;
        fr.rgba = sm_march_segment(scene, fp, c, ray, code, K, n, t_entry, t_lo, t_exit);
        fr.depth = t_entry;
        sm_keep_fragment(fp, pixel, stored, limit, fr);
        // What lies behind an opaque fragment, on this rank or any other, compositing leaves out
        // (composite_pixel stops there): the ray stops too.
        if (fr.rgba.w >= fp.termination) break;
    }
    sm_set_count(fp, pixel, stored);
    sm_composite_fixed_list(fp, pixel, stored);
}

SM_END

#endif
