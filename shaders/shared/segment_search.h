// The marcher's search for the next segment (march.h, thesis 3.2): sm_next_segment, from the
// includer's two shell queries. Needs exit_faces.h (sm_plane_t).
#ifndef SM_SEGMENT_SEARCH_H
#define SM_SEGMENT_SEARCH_H

SM_BEGIN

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

SM_END

#endif
