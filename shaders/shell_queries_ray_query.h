// The ray-query traversal's two shell queries (the default): rayQueryEXT against the rank's TLAS
// (one instance per cluster). Needs march_device.h's bindings.
#ifndef SM_SHELL_QUERIES_RAY_QUERY_H
#define SM_SHELL_QUERIES_RAY_QUERY_H

// The nearest shell triangle the ray leaves through: outward triangles the ray enters by face
// it, and front faces are culled, so the entry is left to the backward query.
bool sm_find_exit(uint scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim, out uint entry) {
    entry = SM_NO_ELEMENT;
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, gl_RayFlagsOpaqueEXT | gl_RayFlagsCullFrontFacingTrianglesEXT, 0xFFu, o, tmin, d, 1e30);
    while (rayQueryProceedEXT(q)) {}
    t = 0.0;
    cluster = 0u;
    prim = 0u;
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT) return false;
    t = rayQueryGetIntersectionTEXT(q, true);
    cluster = rayQueryGetIntersectionInstanceCustomIndexEXT(q, true);
    prim = rayQueryGetIntersectionPrimitiveIndexEXT(q, true);
    return true;
}

// The same for the backward ray, keeping only triangles of the exit's own cluster (thesis 3.2:
// another shell's face, or one closer than Δ, is no entry): each accepted candidate shortens the
// ray, so the last one accepted is the nearest. With one cluster every triangle is its own, and
// the opaque query finds the nearest without stopping at each candidate: on RT hardware that is
// a traversal without shader round trips, on lavapipe one without a loop back per candidate.
bool sm_find_entry(uint scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim) {
    rayQueryEXT q;
    const bool alone = frame.cluster_count == 1u;
    uint flags = (alone ? gl_RayFlagsOpaqueEXT : gl_RayFlagsNoOpaqueEXT) | gl_RayFlagsCullFrontFacingTrianglesEXT;
    rayQueryInitializeEXT(q, tlas, flags, 0xFFu, o, tmin, d, 1e30);
    while (rayQueryProceedEXT(q)) {
        if (rayQueryGetIntersectionInstanceCustomIndexEXT(q, false) == cluster) rayQueryConfirmIntersectionEXT(q);
    }
    prim = 0u;
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT) return false;
    prim = rayQueryGetIntersectionPrimitiveIndexEXT(q, true);
    return true;
}

#endif
