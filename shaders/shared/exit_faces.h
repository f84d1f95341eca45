// The marcher's exit faces (march.h): ray-centric 2D left tests, and the search for the face a ray
// leaves an element by (sm_exit_face). Needs abi.h and elements.h's face tables, included first.
#ifndef SM_EXIT_FACES_H
#define SM_EXIT_FACES_H

SM_BEGIN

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

SM_END

#endif
