#include "renderer/reference/cpu_marcher.h"

#include <cmath>
#include <thread>

namespace sm {

struct CpuScene {
    const Scene* scene;
    std::vector<glm::vec3> lo, hi;  // per cluster bounds
};

#define SM_SCENE const CpuScene*

template <class T>
const T* host(uint64_t address) {
    return reinterpret_cast<const T*>(address);
}

inline vec3 sm_point(ClusterGpu c, uint i) { return host<vec3>(c.points)[i]; }
inline float sm_scalar(ClusterGpu c, uint i) { return host<float>(c.scalars)[i]; }
inline TetRecord sm_tet(ClusterGpu c, uint i) { return host<TetRecord>(c.tets)[i]; }
inline PyrRecord sm_pyr(ClusterGpu c, uint i) { return host<PyrRecord>(c.pyramids)[i]; }
inline WedRecord sm_wed(ClusterGpu c, uint i) { return host<WedRecord>(c.wedges)[i]; }
inline HexRecord sm_hex(ClusterGpu c, uint i) { return host<HexRecord>(c.hexes)[i]; }
inline uint sm_neighbor(ClusterGpu c, uint type, uint slot) { return host<uint>(c.neighbors[type])[slot]; }
inline ShellTriangle sm_shell(ClusterGpu c, uint i) { return host<ShellTriangle>(c.shell)[i]; }
inline ClusterGpu sm_cluster(FrameParams f, uint i) { return host<ClusterGpu>(f.clusters)[i]; }
inline vec4 sm_tf_entry(FrameParams f, uint i) { return host<vec4>(f.tf)[i]; }
inline Fragment sm_fragment(FrameParams f, uint i) { return host<Fragment>(f.fragments)[i]; }
inline void sm_set_fragment(FrameParams f, uint i, Fragment fr) { reinterpret_cast<Fragment*>(f.fragments)[i] = fr; }
inline uint sm_count(FrameParams f, uint pixel) { return host<uint>(f.counts)[pixel]; }
inline void sm_set_count(FrameParams f, uint pixel, uint n) { reinterpret_cast<uint*>(f.counts)[pixel] = n; }
inline uint sm_offset(FrameParams f, uint pixel) { return host<uint>(f.offsets)[pixel]; }
inline void sm_note_segment(FrameParams f, uint steps, bool lost) {
    uint* stats = reinterpret_cast<uint*>(f.march_stats);
    __atomic_fetch_add(&stats[SM_STAT_ELEMENT_STEPS], steps, __ATOMIC_RELAXED);
    if (lost) __atomic_fetch_add(&stats[SM_STAT_LOST_SEGMENTS], 1u, __ATOMIC_RELAXED);
}

namespace {

bool hits_box(glm::dvec3 o, glm::dvec3 d, glm::vec3 lo, glm::vec3 hi, double tmin) {
    double t0 = tmin, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        double inv = 1.0 / d[a];
        double n = (double(lo[a]) - o[a]) * inv, f = (double(hi[a]) - o[a]) * inv;
        if (n > f) std::swap(n, f);
        t0 = std::max(t0, n);
        t1 = std::min(t1, f * (1.0 + 1e-9));
        if (t0 > t1) return false;
    }
    return true;
}

// The nearest triangle of cluster c at t >= tmin that the ray leaves through (its right-hand
// normal along the ray), as a ray query culling front faces reports it.
bool nearest_back_face(const Scene& s, uint c, glm::dvec3 o, glm::dvec3 d, double tmin, double& best, uint& prim) {
    const ClusterTopology& topo = s.topology[c];
    const std::vector<glm::vec3>& p = s.clusters[c].points;
    bool found = false;
    for (size_t i = 0; i < topo.shell.size(); ++i) {
        const ShellTriangle& tri = topo.shell[i];
        glm::dvec3 a(p[tri.v[0]]), b(p[tri.v[1]]), e(p[tri.v[2]]);
        glm::dvec3 e1 = b - a, e2 = e - a;
        if (glm::dot(glm::cross(e1, e2), d) <= 0.0) continue;
        glm::dvec3 h = glm::cross(d, e2);
        double det = glm::dot(e1, h);
        if (det == 0.0) continue;
        double inv = 1.0 / det;
        glm::dvec3 sv = o - a;
        double u = glm::dot(sv, h) * inv;
        if (u < 0.0 || u > 1.0) continue;
        glm::dvec3 q = glm::cross(sv, e1);
        double v = glm::dot(d, q) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        double t = glm::dot(e2, q) * inv;
        if (t < tmin || t >= best) continue;
        best = t;
        prim = uint(i);
        found = true;
    }
    return found;
}

}  // namespace

bool sm_find_exit(SM_SCENE scene, vec3 o, vec3 d, float tmin, float& t, uint& cluster, uint& prim) {
    double best = INFINITY;
    bool found = false;
    for (uint c = 0; c < scene->scene->clusters.size(); ++c) {
        if (!hits_box(o, d, scene->lo[c], scene->hi[c], tmin)) continue;
        uint p;
        if (nearest_back_face(*scene->scene, c, o, d, tmin, best, p)) {
            cluster = c;
            prim = p;
            found = true;
        }
    }
    t = float(best);
    return found;
}

bool sm_find_entry(SM_SCENE scene, vec3 o, vec3 d, float tmin, uint cluster, uint& prim) {
    double best = INFINITY;
    return nearest_back_face(*scene->scene, cluster, o, d, tmin, best, prim);
}

}  // namespace sm

#include "shaders/shared/march.h"

namespace sm {

FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings) {
    CpuScene cpu{&scene, {}, {}};
    std::vector<ClusterGpu> table;
    for (size_t i = 0; i < scene.clusters.size(); ++i) {
        const Cluster& c = scene.clusters[i];
        const ClusterTopology& t = scene.topology[i];
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (const glm::vec3& p : c.points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        cpu.lo.push_back(lo);
        cpu.hi.push_back(hi);
        ClusterGpu g = cluster_gpu(c, t);
        auto addr = [](const auto& v) { return uint64_t(reinterpret_cast<uintptr_t>(v.data())); };
        g.points = addr(c.points);
        g.scalars = addr(scene.scalars[i]);
        g.tets = addr(t.tets);
        g.pyramids = addr(t.pyramids);
        g.wedges = addr(t.wedges);
        g.hexes = addr(t.hexes);
        for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) g.neighbors[k] = addr(t.neighbors[k]);
        g.shell = addr(t.shell);
        table.push_back(g);
    }
    const size_t pixels = size_t(settings.width) * settings.height;
    FragmentLists lists;
    lists.width = settings.width;
    lists.height = settings.height;
    lists.counts.assign(pixels, 0);
    FrameParams fp = frame_params(scene, settings);
    fp.clusters = uint64_t(reinterpret_cast<uintptr_t>(table.data()));
    fp.tf = uint64_t(reinterpret_cast<uintptr_t>(settings.tf.entries.data()));
    fp.counts = uint64_t(reinterpret_cast<uintptr_t>(lists.counts.data()));
    uint stats[SM_STAT_COUNT] = {};
    fp.march_stats = uint64_t(reinterpret_cast<uintptr_t>(stats));

    auto run = [&](uint mode) {
        fp.list_mode = mode;
        fp.offsets = uint64_t(reinterpret_cast<uintptr_t>(lists.offsets.data()));
        fp.fragments = uint64_t(reinterpret_cast<uintptr_t>(lists.fragments.data()));
        unsigned threads = std::max(1u, std::thread::hardware_concurrency());
        std::vector<std::thread> pool;
        for (unsigned w = 0; w < threads; ++w)
            pool.emplace_back([&, w] {
                for (uint y = w; y < settings.height; y += threads)
                    for (uint x = 0; x < settings.width; ++x) sm_render_pixel(&cpu, fp, x, y);
            });
        for (std::thread& t : pool) t.join();
    };
    if (settings.list_mode == SM_LISTS_COUNT || settings.list_mode == SM_LISTS_STORE) {
        lists.offsets.assign(pixels, 0);
        run(SM_LISTS_COUNT);
        lists.fragments.resize(prefix_offsets(lists.counts, lists.offsets));
        run(SM_LISTS_STORE);
    } else {
        lists.offsets.resize(pixels);
        for (size_t p = 0; p < pixels; ++p) lists.offsets[p] = uint(p * settings.capacity);
        lists.fragments.resize(pixels * settings.capacity);
        run(settings.list_mode);
    }
    lists.lost_segments = stats[SM_STAT_LOST_SEGMENTS];
    lists.element_steps = stats[SM_STAT_ELEMENT_STEPS];
    return lists;
}

}  // namespace sm
