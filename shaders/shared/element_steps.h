// The marcher's element steps (march.h): the tet step, an element's vertices, and its exit with the
// march's bounds (sm_element_exit). Needs exit_faces.h and the includer's element accessors.
#ifndef SM_ELEMENT_STEPS_H
#define SM_ELEMENT_STEPS_H

SM_BEGIN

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

// ---- any element: its vertices and its exit -----------------------------------------------------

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

SM_END

#endif
