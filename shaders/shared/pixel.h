// The marcher's pixel (march.h): the primary ray and sm_render_pixel. Needs the headers before it
// (sm_ray_basis, sm_next_segment, sm_march_segment, sm_keep_fragment).
#ifndef SM_PIXEL_H
#define SM_PIXEL_H

SM_BEGIN

// The primary ray through the centre of pixel (i, j), row 0 at the top.
SM_INLINE vec3 sm_primary_ray(Camera c, uint i, uint j, uint width, uint height) {
    float sx = (2.0f * (float(i) + 0.5f) / float(width) - 1.0f) * c.tan_half_fovy * c.aspect;
    float sy = (1.0f - 2.0f * (float(j) + 0.5f) / float(height)) * c.tan_half_fovy;
    return normalize(c.forward + sx * c.right + sy * c.up);
}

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
