// The two shell queries of shared/march.h answered from the BVH of shared/bvh_nodes.h, with the rules a
// ray query culling front faces follows: a triangle counts only where the ray leaves through it
// (its normal along the ray), at tmin <= t, the nearest first; a ray through an edge or vertex
// hits every triangle there (the watertight test of Woop, Benthin and Wald 2013, which also decides
// the facing). Before including it each side defines
//   BvhNode sm_bvh_node(SM_SCENE scene, uint i)
//   BvhTriangle sm_bvh_triangle(SM_SCENE scene, uint i)
//   uint sm_bvh_size(SM_SCENE scene)           nodes in the BVH: bounds every search
//   uint sm_bvh_root(SM_SCENE scene, uint c)   cluster c's root node
#ifndef SM_BVH_SEARCH_H
#define SM_BVH_SEARCH_H

#include "bvh_nodes.h"
#include "elements.h"

SM_BEGIN

// The ray in the frame where it runs along +z from the origin: axes kx, ky, kz and the shear.
struct RayShear {
    uint kx, ky, kz;
    float sx, sy, sz;
};

SM_INLINE RayShear sm_ray_shear(vec3 d) {
    RayShear s;
    vec3 a = abs(d);
    s.kz = a.x > a.y ? (a.x > a.z ? 0u : 2u) : (a.y > a.z ? 1u : 2u);
    s.kx = (s.kz + 1u) % 3u;
    s.ky = (s.kx + 1u) % 3u;
    if (d[s.kz] < 0.0f) {  // keeps the winding, so that the sign of det gives the facing
        uint k = s.kx;
        s.kx = s.ky;
        s.ky = k;
    }
    s.sx = d[s.kx] / d[s.kz];
    s.sy = d[s.ky] / d[s.kz];
    s.sz = 1.0f / d[s.kz];
    return s;
}

SM_CONST uint SM_HIT_NONE = 0u;
SM_CONST uint SM_HIT_LEAVING = 1u;   // the ray leaves through the triangle: its normal along the ray
SM_CONST uint SM_HIT_ENTERING = 2u;  // the ray enters by it

// Whether and which way the ray o + t d crosses triangle (a, b, c), and t there.
// det = -(the sheared normal's z), which has the sign of dot(normal, d): leaving means det < 0,
// with U, V, W all <= 0, entering det > 0 with all >= 0; zero on an edge.
SM_INLINE uint sm_triangle_hit(RayShear s, vec3 o, vec3 a, vec3 b, vec3 c, SM_OUT(float) t) {
    vec3 A = a - o, B = b - o, C = c - o;
    float ax = A[s.kx] - s.sx * A[s.kz], ay = A[s.ky] - s.sy * A[s.kz];
    float bx = B[s.kx] - s.sx * B[s.kz], by = B[s.ky] - s.sy * B[s.kz];
    float cx = C[s.kx] - s.sx * C[s.kz], cy = C[s.ky] - s.sy * C[s.kz];
    float U = cx * by - cy * bx, V = ax * cy - ay * cx, W = bx * ay - by * ax;
    t = 0.0f;
    float det = U + V + W;
    bool leaving = U <= 0.0f && V <= 0.0f && W <= 0.0f && det < 0.0f;
    bool entering = U >= 0.0f && V >= 0.0f && W >= 0.0f && det > 0.0f;
    if (!leaving && !entering) return SM_HIT_NONE;
    t = (U * s.sz * A[s.kz] + V * s.sz * B[s.kz] + W * s.sz * C[s.kz]) / det;
    return leaving ? SM_HIT_LEAVING : SM_HIT_ENTERING;
}

// t where the ray leaves through triangle (a, b, c); false if it misses or enters by it.
SM_INLINE bool sm_leaving_hit(RayShear s, vec3 o, vec3 a, vec3 b, vec3 c, SM_OUT(float) t) {
    return sm_triangle_hit(s, o, a, b, c, t) == SM_HIT_LEAVING;
}

// 1 / d for the slab tests, 1e-30 standing in for a zero component: (lo - o) * inf would be NaN
// where lo == o.
SM_INLINE vec3 sm_inverse_direction(vec3 d) {
    return vec3(1.0f) / vec3(abs(d.x) > 1e-30f ? d.x : 1e-30f, abs(d.y) > 1e-30f ? d.y : 1e-30f, abs(d.z) > 1e-30f ? d.z : 1e-30f);
}

// min and max for values that are never NaN. lavapipe gives GLSL's min and max a NaN check and
// a blend each, a GPU's compiler makes one instruction of either form; the slabs' distances have
// no NaN, since inv is finite and never zero. On lavapipe the flange's frames are 2.6% faster.
SM_INLINE float sm_lesser(float a, float b) { return a < b ? a : b; }
SM_INLINE float sm_greater(float a, float b) { return a > b ? a : b; }

// Where the ray's line enters and leaves a box, through the slabs (inv: sm_inverse_direction).
SM_INLINE void sm_box_span(vec3 lo, vec3 hi, vec3 o, vec3 inv, SM_OUT(float) t_near, SM_OUT(float) t_far) {
    vec3 t0 = (lo - o) * inv, t1 = (hi - o) * inv;
    t_near = sm_greater(sm_greater(sm_lesser(t0.x, t1.x), sm_lesser(t0.y, t1.y)), sm_lesser(t0.z, t1.z));
    t_far = sm_lesser(sm_lesser(sm_greater(t0.x, t1.x), sm_greater(t0.y, t1.y)), sm_greater(t0.z, t1.z));
}

// Whether the ray meets a box within [tmin, tmax]; the far side widened by 3 ulps (Ize 2013) so
// that rounding never loses a triangle on the box's face.
SM_INLINE bool sm_box_hit(vec3 lo, vec3 hi, vec3 o, vec3 inv, float tmin, float tmax, SM_OUT(float) t_near) {
    float t_far;
    sm_box_span(lo, hi, o, inv, t_near, t_far);
    t_near = sm_greater(t_near, tmin);
    return t_near <= sm_lesser(t_far * 1.0000004f, tmax);
}

// The nearest triangle at t in [tmin, best) under node `root` that the ray leaves through:
// best, cluster and prim are updated when one is found. With `entries` (a constant at each call),
// also the farthest triangle the ray enters by at t in [tmin, best) when it was met, in
// entry_t, entry_cluster and entry_prim: every triangle nearer than the final best is met, so
// where entry_t is below it, that is the last entry before the exit. Each node is visited at
// most once, so sm_bvh_size bounds the loop.
SM_INLINE bool sm_bvh_nearest(SM_SCENE scene, uint root, vec3 o, vec3 d, float tmin, bool entries, SM_INOUT(float) best,
                              SM_INOUT(uint) cluster, SM_INOUT(uint) prim, SM_INOUT(float) entry_t, SM_INOUT(uint) entry_cluster,
                              SM_INOUT(uint) entry_prim) {
    RayShear s = sm_ray_shear(d);
    vec3 inv = sm_inverse_direction(d);
    uint stack[SM_BVH_STACK];
    uint depth = 0u;
    bool found = false;
    float t_near;
    BvhNode n = sm_bvh_node(scene, root);
    if (!sm_box_hit(n.lo, n.hi, o, inv, tmin, best, t_near)) return false;
    const uint bound = sm_bvh_size(scene);
    uint visited = 0u;
    bool tested = false;  // n is a leaf whose triangles are tested: take the next node from the stack
    while (visited <= bound) {
        // Down through inner nodes and links to a leaf: a lane that has reached one waits there
        // while the others of its SIMD group (or a GPU's warp) go on, so that their leaves'
        // triangles are tested together (Aila and Laine 2009, "while-while").
        for (; visited <= bound; ++visited) {
            if (n.count < SM_BVH_INNER && !tested) break;
            bool next = tested;
            tested = false;
            if (!next && n.count == SM_BVH_LINK) {
                n = sm_bvh_node(scene, n.first);
                next = !sm_box_hit(n.lo, n.hi, o, inv, tmin, best, t_near);
            } else if (!next) {
                BvhNode l = sm_bvh_node(scene, n.first), r = sm_bvh_node(scene, n.first + 1u);
                float tl, tr;
                bool hl = sm_box_hit(l.lo, l.hi, o, inv, tmin, best, tl), hr = sm_box_hit(r.lo, r.hi, o, inv, tmin, best, tr);
                bool left_first = hl && (!hr || tl <= tr);
                if (hl && hr && depth < SM_BVH_STACK) stack[depth++] = left_first ? n.first + 1u : n.first;
                n = left_first ? l : r;
                next = !hl && !hr;
            }
            if (!next) continue;
            // A node pushed before `best` shrank may now be beyond it.
            do {
                if (depth == 0u) return found;
                n = sm_bvh_node(scene, stack[--depth]);
            } while (!sm_box_hit(n.lo, n.hi, o, inv, tmin, best, t_near));
        }
        if (visited > bound) break;
        for (uint i = n.first; i < n.first + min(n.count, SM_BVH_LEAF); ++i) {
            BvhTriangle tri = sm_bvh_triangle(scene, i);
            float t;
            uint hit = sm_triangle_hit(s, o, tri.a, tri.b, tri.c, t);
            if (hit == SM_HIT_NONE || t < tmin || t >= best) continue;
            if (hit == SM_HIT_LEAVING) {
                best = t;
                cluster = tri.cluster;
                prim = tri.prim;
                found = true;
            } else if (entries && !(t < entry_t)) {
                entry_t = t;
                entry_cluster = tri.cluster;
                entry_prim = tri.prim;
            }
        }
        tested = true;
    }
    return found;
}

// The exit, and in entry the triangle of the exit's cluster that the ray last entered by before
// it, at tmin or after, where the search met it on the way (SM_NO_ELEMENT where it did not: the
// backward entry search then finds it).
SM_INLINE bool sm_bvh_find_exit(SM_SCENE scene, vec3 o, vec3 d, float tmin, SM_OUT(float) t, SM_OUT(uint) cluster, SM_OUT(uint) prim,
                                SM_OUT(uint) entry) {
    float best = 3.0e38f;
    cluster = 0u;
    prim = 0u;
    float entry_t = -3.0e38f;
    uint entry_cluster = SM_NO_ELEMENT;
    entry = SM_NO_ELEMENT;
    bool found = sm_bvh_nearest(scene, 0u, o, d, tmin, true, best, cluster, prim, entry_t, entry_cluster, entry);
    if (!found || entry_cluster != cluster || !(entry_t < best)) entry = SM_NO_ELEMENT;
    t = best;
    return found;
}

SM_INLINE bool sm_bvh_find_entry(SM_SCENE scene, vec3 o, vec3 d, float tmin, uint cluster, SM_OUT(uint) prim) {
    float best = 3.0e38f;
    uint c = cluster;
    prim = 0u;
    float unused_t = 0.0f;
    uint unused_cluster = 0u, unused_prim = 0u;
    return sm_bvh_nearest(scene, sm_bvh_root(scene, cluster), o, d, tmin, false, best, c, prim, unused_t, unused_cluster, unused_prim);
}

SM_END

#endif
