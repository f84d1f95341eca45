// Interpolation inside pyramids, wedges and hexahedra as VTK does it (the rendering contract):
// VTK's shape functions, and the parametric coordinates of a point found by Newton's method as
// vtkCell::EvaluatePosition finds them. Shared by the marcher, the point-query sampler and the
// CPU reference; the tests hold it to VTK.
#ifndef SM_INTERPOLATE_H
#define SM_INTERPOLATE_H

#include "elements.h"

SM_BEGIN

// Weights and their derivatives along r, s, t at parametric point r of a pyramid, wedge or hex.
SM_INLINE void sm_shape(uint type, vec3 pc, SM_OUT_ARRAY(float, w, 8), SM_OUT_ARRAY(vec3, dw, 8)) {
    float r = pc.x, s = pc.y, t = pc.z;
    float rm = 1.0f - r, sm_ = 1.0f - s, tm = 1.0f - t;
    if (type == SM_HEX) {
        w[0] = rm * sm_ * tm; dw[0] = vec3(-sm_ * tm, -rm * tm, -rm * sm_);
        w[1] = r * sm_ * tm;  dw[1] = vec3(sm_ * tm, -r * tm, -r * sm_);
        w[2] = r * s * tm;    dw[2] = vec3(s * tm, r * tm, -r * s);
        w[3] = rm * s * tm;   dw[3] = vec3(-s * tm, rm * tm, -rm * s);
        w[4] = rm * sm_ * t;  dw[4] = vec3(-sm_ * t, -rm * t, rm * sm_);
        w[5] = r * sm_ * t;   dw[5] = vec3(sm_ * t, -r * t, r * sm_);
        w[6] = r * s * t;     dw[6] = vec3(s * t, r * t, r * s);
        w[7] = rm * s * t;    dw[7] = vec3(-s * t, rm * t, rm * s);
    } else if (type == SM_WED) {
        float u = 1.0f - r - s;
        w[0] = u * tm; dw[0] = vec3(-tm, -tm, -u);
        w[1] = r * tm; dw[1] = vec3(tm, 0.0f, -r);
        w[2] = s * tm; dw[2] = vec3(0.0f, tm, -s);
        w[3] = u * t;  dw[3] = vec3(-t, -t, u);
        w[4] = r * t;  dw[4] = vec3(t, 0.0f, r);
        w[5] = s * t;  dw[5] = vec3(0.0f, t, s);
        w[6] = 0.0f; dw[6] = vec3(0.0f);
        w[7] = 0.0f; dw[7] = vec3(0.0f);
    } else {
        w[0] = rm * sm_ * tm; dw[0] = vec3(-sm_ * tm, -rm * tm, -rm * sm_);
        w[1] = r * sm_ * tm;  dw[1] = vec3(sm_ * tm, -r * tm, -r * sm_);
        w[2] = r * s * tm;    dw[2] = vec3(s * tm, r * tm, -r * s);
        w[3] = rm * s * tm;   dw[3] = vec3(-s * tm, rm * tm, -rm * s);
        w[4] = t;             dw[4] = vec3(0.0f, 0.0f, 1.0f);
        w[5] = 0.0f; dw[5] = vec3(0.0f);
        w[6] = 0.0f; dw[6] = vec3(0.0f);
        w[7] = 0.0f; dw[7] = vec3(0.0f);
    }
}

// VTK's parametric centres: where Newton starts.
SM_INLINE vec3 sm_parametric_centre(uint type) {
    if (type == SM_HEX) return vec3(0.5f, 0.5f, 0.5f);
    if (type == SM_WED) return vec3(1.0f / 3.0f, 1.0f / 3.0f, 0.5f);
    return vec3(0.4f, 0.4f, 0.2f);
}

SM_CONST uint SM_NEWTON_ITERATIONS = 16u;

// Newton stops after a step shorter than this in every parametric coordinate, as VTK's
// EvaluatePosition did before VTK 9 (VTK_HEX_CONVERGED). Convergence is quadratic, so what is left
// is near the square of that step, 1e-6, which is float's precision at coordinates near 1; a
// tighter bound costs one more iteration per sample for nothing that shows.
SM_CONST float SM_NEWTON_CONVERGED = 1e-3f;

// The same shape functions as one polynomial in (r, s, t), for the points and the values at once
// (xyz: the point less vertex 0's, w: the value): c[0] + c[1] r + c[2] s + c[3] t + c[4] rs +
// c[5] rt + c[6] st + c[7] rst, with c[0] = (0, f0). Made once per element, it gives the point and
// the Jacobian at a parametric point in about half the arithmetic of the eight weights, their
// derivatives and their sums, and it measures points from vertex 0, so that coordinates far from
// the origin lose no precision to the element's size.
struct IsoPoly {
    vec3 origin;  // vertex 0, world units
    vec4 c[8];
};

SM_INLINE IsoPoly sm_iso_poly(uint type, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(float, f, 8)) {
    vec4 q[8];
    for (uint k = 0u; k < 8u; ++k) q[k] = vec4(p[k] - p[0], f[k]);
    IsoPoly m;
    m.origin = p[0];
    m.c[0] = vec4(0.0f, 0.0f, 0.0f, f[0]);
    if (type == SM_WED) {  // (1 - t) times the bottom triangle's linear map plus t times the top's
        m.c[1] = q[1] - q[0];
        m.c[2] = q[2] - q[0];
        m.c[3] = q[3] - q[0];
        m.c[4] = vec4(0.0f);
        m.c[5] = q[4] - q[3] - m.c[1];
        m.c[6] = q[5] - q[3] - m.c[2];
        m.c[7] = vec4(0.0f);
        return m;
    }
    m.c[1] = q[1] - q[0];
    m.c[2] = q[3] - q[0];
    m.c[3] = q[4] - q[0];
    m.c[4] = q[0] - q[1] + q[2] - q[3];
    if (type == SM_HEX) {
        m.c[5] = q[0] - q[1] - q[4] + q[5];
        m.c[6] = q[0] - q[3] - q[4] + q[7];
        m.c[7] = q[1] - q[0] - q[2] + q[3] + q[4] - q[5] + q[6] - q[7];
    } else {  // a pyramid: (1 - t) times the base's bilinear map plus t times the apex
        m.c[5] = -m.c[1];
        m.c[6] = -m.c[2];
        m.c[7] = -m.c[4];
    }
    return m;
}

// The polynomial at pc: the point less vertex 0's, and the value.
SM_INLINE vec4 sm_poly_at(IsoPoly m, vec3 pc) {
    float r = pc.x, s = pc.y, t = pc.z;
    return m.c[0] + r * (m.c[1] + s * m.c[4] + t * m.c[5] + (s * t) * m.c[7]) + s * (m.c[2] + t * m.c[6]) + t * m.c[3];
}

// The point's derivatives along r, s and t: the columns of the Jacobian.
SM_INLINE mat3 sm_poly_jacobian(IsoPoly m, vec3 pc) {
    float r = pc.x, s = pc.y, t = pc.z;
    vec4 dr = m.c[1] + s * m.c[4] + t * m.c[5] + (s * t) * m.c[7];
    vec4 ds = m.c[2] + r * m.c[4] + t * m.c[6] + (r * t) * m.c[7];
    vec4 dt = m.c[3] + r * m.c[5] + s * m.c[6] + (r * s) * m.c[7];
    return mat3(vec3(dr), vec3(ds), vec3(dt));
}

// Parametric coordinates of x in the element of m by Newton's method, as
// vtkCell::EvaluatePosition finds them; pc holds the starting point and the result.
SM_INLINE void sm_poly_newton(IsoPoly m, vec3 x, SM_INOUT(vec3) pc) {
    vec3 target = x - m.origin;
    for (uint it = 0u; it < SM_NEWTON_ITERATIONS; ++it) {
        mat3 J = sm_poly_jacobian(m, pc);
        float det = determinant(J);
        if (det == 0.0f) return;
        vec3 delta = inverse(J) * (target - vec3(sm_poly_at(m, pc)));
        pc += delta;
        if (max(abs(delta.x), max(abs(delta.y), abs(delta.z))) < SM_NEWTON_CONVERGED) return;
    }
}

// The same for a pyramid, wedge or hex given by its points.
SM_INLINE void sm_newton(uint type, SM_IN_ARRAY(vec3, p, 8), vec3 x, SM_INOUT(vec3) pc) {
    float none[8] = SM_ARRAY(float, 8) 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f SM_ARRAY_END;
    sm_poly_newton(sm_iso_poly(type, p, none), x, pc);
}

SM_INLINE float sm_iso_value(uint type, SM_IN_ARRAY(float, f, 8), vec3 pc) {
    float w[8];
    vec3 dw[8];
    sm_shape(type, pc, w, dw);
    float value = 0.0f;
    for (uint k = 0u; k < SM_VERTEX_COUNT[type]; ++k) value += w[k] * f[k];
    return value;
}

SM_CONST float SM_INSIDE_SLACK = 1e-4f;  // parametric: a point this close outside still counts

// The field at x where the element of this type (p, f: its points and values in VTK order)
// contains it, as vtkCell::EvaluatePosition decides: barycentric weights in a tet, Newton's
// parametric coordinates in the others, within SM_INSIDE_SLACK of the element's parametric domain
// (the unit cube; for a wedge its triangle times [0, 1]). False outside.
SM_INLINE bool sm_inside_value(uint type, SM_IN_ARRAY(vec3, p, 8), SM_IN_ARRAY(float, f, 8), vec3 x, SM_OUT(float) value) {
    value = 0.0f;
    const uint n = SM_VERTEX_COUNT[type];
    const float e = SM_INSIDE_SLACK;
    if (type == SM_TET) {
        mat3 m = mat3(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
        if (determinant(m) == 0.0f) return false;
        vec3 l = inverse(m) * (x - p[0]);
        value = f[0] + l.x * (f[1] - f[0]) + l.y * (f[2] - f[0]) + l.z * (f[3] - f[0]);
        return min(l.x, min(l.y, l.z)) >= -e && l.x + l.y + l.z <= 1.0f + e;
    }
    vec3 pc = sm_parametric_centre(type);
    sm_newton(type, p, x, pc);
    // Newton may stop short of x (no convergence, a singular Jacobian): the shape functions at pc
    // must land on x, to a small part of the element's size.
    float w[8];
    vec3 dw[8];
    sm_shape(type, pc, w, dw);
    vec3 at = vec3(0.0f), lo = p[0], hi = p[0];
    for (uint k = 0u; k < n; ++k) {
        at += w[k] * p[k];
        lo = min(lo, p[k]);
        hi = max(hi, p[k]);
    }
    if (!(length(at - x) <= 1e-3f * length(hi - lo))) return false;
    value = sm_iso_value(type, f, pc);
    bool inside = min(pc.x, min(pc.y, pc.z)) >= -e && max(pc.x, max(pc.y, pc.z)) <= 1.0f + e;
    return inside && (type != SM_WED || pc.x + pc.y <= 1.0f + e);
}

SM_END

#endif
