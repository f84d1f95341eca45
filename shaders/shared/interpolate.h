// Interpolation inside pyramids, wedges and hexahedra as VTK does it (the rendering contract):
// VTK's shape functions (as one polynomial, IsoPoly), and the parametric coordinates of a point
// found by Newton's method as vtkCell::EvaluatePosition finds them. Shared by the marcher, the point-query sampler and the
// CPU reference; the tests hold it to VTK.
#ifndef SM_INTERPOLATE_H
#define SM_INTERPOLATE_H

#include "elements.h"

SM_BEGIN

// VTK's parametric centres: where Newton starts.
SM_INLINE vec3 sm_parametric_centre(uint type) {
    if (type == SM_HEX) return vec3(0.5f, 0.5f, 0.5f);
    if (type == SM_WED) return vec3(1.0f / 3.0f, 1.0f / 3.0f, 0.5f);
    return vec3(0.4f, 0.4f, 0.2f);
}

SM_CONST uint SM_NEWTON_ITERATIONS = 16u;

// Newton stops after a step shorter than this in every parametric coordinate. Convergence is
// quadratic, so what is left is near the square of that step times the element's curvature.
// Interpolation.NewtonFindsVtksValueInDistortedCells holds the value to VTK's EvaluatePosition
// within 2e-5 of the field's range (largest difference 1.1e-5; at 1e-3, VTK_HEX_CONVERGED before
// VTK 9, it was 6.8e-7, and at 1e-2 it is 3e-5), and the flange's bench frames are bit-identical
// to those at 1e-3: fewer samples need a last iteration to confirm convergence, a flange frame
// 3.6% faster, on any device.
SM_CONST float SM_NEWTON_CONVERGED = 5e-3f;

// VTK's shape functions as one polynomial in (r, s, t), for the points and the values at once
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

// The polynomial's derivatives along r, s and t at pc: xyz the point's (the Jacobian's columns),
// w the value's.
SM_INLINE void sm_poly_derivatives(IsoPoly m, vec3 pc, SM_OUT(vec4) dr, SM_OUT(vec4) ds, SM_OUT(vec4) dt) {
    float r = pc.x, s = pc.y, t = pc.z;
    dr = m.c[1] + s * m.c[4] + t * m.c[5] + (s * t) * m.c[7];
    ds = m.c[2] + r * m.c[4] + t * m.c[6] + (r * t) * m.c[7];
    dt = m.c[3] + r * m.c[5] + s * m.c[6] + (r * s) * m.c[7];
}

// Parametric coordinates of x in the element of m by Newton's method, as
// vtkCell::EvaluatePosition finds them; pc holds the starting point and the result.
SM_INLINE void sm_poly_newton(IsoPoly m, vec3 x, SM_INOUT(vec3) pc) {
    vec3 target = x - m.origin;
    for (uint it = 0u; it < SM_NEWTON_ITERATIONS; ++it) {
        vec4 dr, ds, dt;
        sm_poly_derivatives(m, pc, dr, ds, dt);
        // J delta = residual by Cramer's rule: three triple products, a third fewer products
        // than the inverse and its product with the residual.
        vec3 a = vec3(dr), b = vec3(ds), c = vec3(dt), residual = target - vec3(sm_poly_at(m, pc));
        vec3 bc = cross(b, c);
        float det = dot(a, bc);
        if (det == 0.0f) return;
        vec3 delta = vec3(dot(residual, bc), dot(a, cross(residual, c)), dot(a, cross(b, residual))) * (1.0f / det);
        pc += delta;
        if (max(abs(delta.x), max(abs(delta.y), abs(delta.z))) < SM_NEWTON_CONVERGED) return;
    }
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
    IsoPoly m = sm_iso_poly(type, p, f);
    vec3 pc = sm_parametric_centre(type);
    sm_poly_newton(m, x, pc);
    // Newton may stop short of x (no convergence, a singular Jacobian): the point at pc must land
    // on x, to a small part of the element's size.
    vec4 at = sm_poly_at(m, pc);
    vec3 lo = p[0], hi = p[0];
    for (uint k = 1u; k < n; ++k) {
        lo = min(lo, p[k]);
        hi = max(hi, p[k]);
    }
    if (!(length(vec3(at) - (x - m.origin)) <= 1e-3f * length(hi - lo))) return false;
    value = at.w;
    bool inside = min(pc.x, min(pc.y, pc.z)) >= -e && max(pc.x, max(pc.y, pc.z)) <= 1.0f + e;
    return inside && (type != SM_WED || pc.x + pc.y <= 1.0f + e);
}

SM_END

#endif
