// The point-query sampler (--sampler point-query): the baseline of Morrical et al. (2019) and
// Wald et al. (2019) that the thesis measures its marcher against. Every sample t = k dt of the
// ray through the rank's bounds is located on its own in the BVH of element boxes (shared/bvh_nodes.h)
// and confirmed by its interpolation weights: no shells, no neighbours, no XOR records. The
// samples and their shading are the marcher's; consecutive samples in one cluster make one
// fragment, which the compositor takes as it takes the marcher's segments. Included after
// shared/march.h and shared/bvh_search.h (its box test), with accessors for the element BVH:
//   BvhNode sm_bvh_node(SM_SCENE scene, uint i)        uint sm_bvh_size(SM_SCENE scene)
//   BvhElement sm_bvh_element(SM_SCENE scene, uint i)  uint sm_element_id(SM_SCENE scene, uint i)
#ifndef SM_POINT_QUERY_H
#define SM_POINT_QUERY_H

SM_BEGIN

// The field at x where element el contains it (sm_inside_value).
SM_INLINE bool sm_element_value(SM_SCENE scene, FrameParams fp, BvhElement el, vec3 x, SM_OUT(float) value) {
    value = 0.0f;
    if (el.cluster >= fp.cluster_count || el.type > SM_HEX) return false;
    ClusterRecord c = sm_cluster(fp, el.cluster);
    const uint n = SM_VERTEX_COUNT[el.type];
    vec3 p[8];
    float f[8];
    for (uint i = 0u; i < 8u; ++i) {
        p[i] = vec3(0.0f);
        f[i] = 0.0f;
    }
    for (uint i = 0u; i < n; ++i) {
        uint id = sm_element_id(scene, el.first + i);
        if (id >= c.point_count) return false;
        vec4 pf = sm_vertex(c, id);
        p[i] = vec3(pf);
        f[i] = pf.w;
    }
    return sm_inside_value(el.type, p, f, x, value);
}

// The element that contains x, its cluster and the field there; false outside every element.
// Each node is visited at most once, so sm_bvh_size bounds the loop.
SM_INLINE bool sm_locate(SM_SCENE scene, FrameParams fp, vec3 x, SM_OUT(uint) cluster, SM_OUT(float) value) {
    cluster = 0u;
    value = 0.0f;
    uint stack[SM_BVH_STACK];
    uint depth = 0u;
    uint node = 0u;
    const uint bound = sm_bvh_size(scene);
    for (uint visited = 0u; visited <= bound; ++visited) {
        BvhNode n = sm_bvh_node(scene, node);
        bool inside = x.x >= n.lo.x && x.y >= n.lo.y && x.z >= n.lo.z && x.x <= n.hi.x && x.y <= n.hi.y && x.z <= n.hi.z;
        if (inside && n.count == SM_BVH_INNER) {
            if (depth < SM_BVH_STACK) stack[depth++] = n.first + 1u;
            node = n.first;
            continue;
        }
        if (inside) {
            for (uint i = n.first; i < n.first + min(n.count, SM_BVH_LEAF); ++i) {
                BvhElement el = sm_bvh_element(scene, i);
                if (sm_element_value(scene, fp, el, x, value)) {
                    cluster = el.cluster;
                    return true;
                }
            }
        }
        if (depth == 0u) return false;
        node = stack[--depth];
    }
    return false;
}

SM_INLINE void sm_point_query_pixel(SM_SCENE scene, FrameParams fp, uint px, uint py) {
    vec3 d = sm_primary_ray(fp.camera, px, py, fp.width, fp.height);
    vec3 o = fp.camera.eye;
    uint pixel = py * fp.width + px;
    uint stored = 0u;
    uint limit = fp.list_mode == SM_LISTS_STORE ? sm_count(fp, pixel) : fp.capacity;
    // The ray's stretch through the root's box.
    BvhNode root = sm_bvh_node(scene, 0u);
    float t_in, t_out;
    sm_box_span(root.lo, root.hi, o, sm_inverse_direction(d), t_in, t_out);
    t_in = max(t_in, 0.0f);
    Fragment fr;
    fr.rgba = vec4(0.0f);
    fr.depth = 0.0f;
    uint current = SM_NO_ELEMENT;  // the cluster of the fragment being gathered
    if (t_in <= t_out) {
        int k = max(int(ceil(t_in / fp.dt)), 0);
        for (uint i = 0u; i < SM_RAY_SAMPLES && float(k) * fp.dt <= t_out; ++i, ++k) {
            float t = float(k) * fp.dt;
            uint cluster;
            float value;
            bool found = sm_locate(scene, fp, o + t * d, cluster, value);
            if (!found || cluster != current) {
                if (current != SM_NO_ELEMENT) sm_keep_fragment(fp, pixel, stored, limit, fr);
                current = found ? cluster : SM_NO_ELEMENT;
                fr.rgba = vec4(0.0f);
                fr.depth = t;
            }
            if (found) fr.rgba = sm_shade(fp, fr.rgba, value);
            if (fr.rgba.w >= fp.termination) break;  // as sm_render_pixel stops
        }
    }
    if (current != SM_NO_ELEMENT) sm_keep_fragment(fp, pixel, stored, limit, fr);
    sm_set_count(fp, pixel, stored);
    sm_composite_fixed_list(fp, pixel, stored);
}

SM_END

#endif
