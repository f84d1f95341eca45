#include "renderer/reference/cpu_marcher.h"

#include "renderer/reference/bvh_search_cpu.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <utility>

namespace sm {

template <class T>
const T* host(uint64_t address) {
    return reinterpret_cast<const T*>(address);
}

inline vec3 sm_point(ClusterRecord c, uint i) { return host<vec3>(c.points)[i]; }
inline vec4 sm_vertex(ClusterRecord c, uint i) { return vec4(sm_point(c, i), host<float>(c.scalars)[i]); }
inline TetRecord sm_tet(ClusterRecord c, uint i) { return host<TetRecord>(c.tets)[i]; }
inline PyrRecord sm_pyr(ClusterRecord c, uint i) { return host<PyrRecord>(c.pyramids)[i]; }
inline WedRecord sm_wed(ClusterRecord c, uint i) { return host<WedRecord>(c.wedges)[i]; }
inline HexRecord sm_hex(ClusterRecord c, uint i) { return host<HexRecord>(c.hexes)[i]; }
inline uint sm_neighbor(ClusterRecord c, uint type, uint slot) { return host<uint>(c.neighbors[type])[slot]; }
inline ShellTriangle sm_shell(ClusterRecord c, uint i) { return host<ShellTriangle>(c.shell)[i]; }
inline uint sm_hull_word(ClusterRecord c, uint i) { return host<uint>(c.hull)[i]; }
inline ClusterRecord sm_cluster(FrameParams f, uint i) { return host<ClusterRecord>(f.clusters)[i]; }
inline vec4 sm_tf_entry(FrameParams f, uint i) { return host<vec4>(f.tf)[i]; }
inline Fragment sm_fragment(FrameParams f, uint i) { return host<Fragment>(f.fragments)[i]; }
inline void sm_set_fragment(FrameParams f, uint i, Fragment fr) { reinterpret_cast<Fragment*>(f.fragments)[i] = fr; }
inline void sm_set_image(FrameParams f, uint pixel, vec4 rgba) { reinterpret_cast<vec4*>(f.image)[pixel] = rgba; }
inline uint sm_count(FrameParams f, uint pixel) { return host<uint>(f.counts)[pixel]; }
inline void sm_set_count(FrameParams f, uint pixel, uint n) { reinterpret_cast<uint*>(f.counts)[pixel] = n; }
inline uint sm_offset(FrameParams f, uint pixel) { return host<uint>(f.offsets)[pixel]; }
inline void sm_note_segment(FrameParams f, uint steps, bool lost) {
    uint* stats = reinterpret_cast<uint*>(f.march_stats);
    __atomic_fetch_add(&stats[SM_STAT_ELEMENT_STEPS], steps, __ATOMIC_RELAXED);
    if (lost) __atomic_fetch_add(&stats[SM_STAT_LOST_SEGMENTS], 1u, __ATOMIC_RELAXED);
}

// The compute traversal's queries: the reference takes the same path through the same BVH.
bool sm_find_exit(SM_SCENE scene, vec3 o, vec3 d, float tmin, float& t, uint& cluster, uint& prim, uint& entry) {
    return sm_bvh_find_exit(scene, o, d, tmin, t, cluster, prim, entry);
}

bool sm_find_entry(SM_SCENE scene, vec3 o, vec3 d, float tmin, uint cluster, uint& prim) {
    return sm_bvh_find_entry(scene, o, d, tmin, cluster, prim);
}

}  // namespace sm

#include "shaders/shared/march.h"

namespace sm {

FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings) { return render_cpu(scene, settings, build_shell_bvh(scene)); }

namespace {

// Every cluster's ClusterRecord, its references host pointers into the scene.
std::vector<ClusterRecord> host_clusters(const Scene& scene) {
    std::vector<ClusterRecord> table;
    for (size_t i = 0; i < scene.clusters.size(); ++i) {
        const Cluster& c = scene.clusters[i];
        const ClusterTopology& t = scene.topology[i];
        ClusterRecord g = cluster_record(c, t);
        auto addr = [](const auto& v) { return uint64_t(reinterpret_cast<uintptr_t>(v.data())); };
        g.points = addr(c.points);
        g.scalars = addr(scene.scalars[i]);
        g.tets = addr(t.tets);
        g.pyramids = addr(t.pyramids);
        g.wedges = addr(t.wedges);
        g.hexes = addr(t.hexes);
        for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) g.neighbors[k] = addr(t.neighbors[k]);
        g.shell = addr(t.shell);
        g.hull = addr(scene.hull[i]);
        table.push_back(g);
    }
    return table;
}

}  // namespace

glm::vec3 gradient_cpu(const Scene& scene, uint cluster, uint type, uint index, glm::vec3 x, float step) {
    const Cluster& c = scene.clusters.at(cluster);
    if (type >= SM_ELEMENT_TYPES || index >= c.cell_count(type)) throw std::out_of_range("gradient_cpu: no such element");
    uint v[8] = {};
    std::copy_n(c.cells[type].begin() + size_t(index) * SM_VERTEX_COUNT[type], SM_VERTEX_COUNT[type], v);
    FrameParams fp{};
    fp.gradient_step = step;
    return float(scene.value_map.scale) * sm_gradient(fp, host_clusters(scene)[cluster], type, index, v, x);
}

namespace {

// The element that contains x (sm_inside_value, as a lit sample knows its own): its cluster, its
// code and its ids in VTK order; code SM_NO_ELEMENT where x lies in none. Searched element by
// element: it serves single samples in tests.
struct HostElement {
    uint cluster = 0;
    uint code = SM_NO_ELEMENT;
    uint v[8] = {};
};

HostElement element_at(const Scene& scene, glm::vec3 x) {
    HostElement found;
    for (uint i = 0; i < scene.clusters.size(); ++i) {
        const Cluster& c = scene.clusters[i];
        for (uint type = 0; type < SM_ELEMENT_TYPES; ++type) {
            for (uint e = 0; e < c.cell_count(type); ++e) {
                vec3 p[8] = {};
                float f[8] = {};
                for (uint k = 0; k < SM_VERTEX_COUNT[type]; ++k) {
                    found.v[k] = c.cells[type][size_t(e) * SM_VERTEX_COUNT[type] + k];
                    p[k] = c.points[found.v[k]];
                }
                float value;
                if (sm_inside_value(type, p, f, x, value)) {
                    found.cluster = i;
                    found.code = sm_encode_element(type, e);
                    return found;
                }
            }
        }
    }
    return HostElement{};
}

// sm_light_reaching's shadow and ambient light at x, seen along d, with the settings' frame
// parameters pointing into the scene.
std::pair<float, float> light_reaching_cpu(const Scene& scene, const FrameSettings& settings, glm::vec3 x, glm::vec3 d) {
    std::vector<ClusterRecord> table = host_clusters(scene);
    const ShellBvh bvh = build_shell_bvh(scene);
    FrameParams fp = frame_params(scene, settings);
    fp.clusters = uint64_t(reinterpret_cast<uintptr_t>(table.data()));
    const std::array<glm::vec4, SM_TF_SIZE> tf = sample_table(settings);
    fp.tf = uint64_t(reinterpret_cast<uintptr_t>(tf.data()));
    const HostElement at = element_at(scene, x);
    float shadow, ambient;
    sm_light_reaching(&bvh, fp, table[at.cluster], at.code, at.v, x, d, shadow, ambient);
    return {shadow, ambient};
}

}  // namespace

float shadow_cpu(const Scene& scene, const FrameSettings& settings, glm::vec3 x) {
    return light_reaching_cpu(scene, settings, x, glm::vec3(0.0f, 0.0f, -1.0f)).first;
}

float occlusion_cpu(const Scene& scene, const FrameSettings& settings, glm::vec3 x, glm::vec3 d) {
    return light_reaching_cpu(scene, settings, x, d).second;
}

FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings, const ShellBvh& bvh) {
    std::vector<ClusterRecord> table = host_clusters(scene);
    const size_t pixels = size_t(settings.width) * settings.height;
    FragmentLists lists;
    lists.width = settings.width;
    lists.height = settings.height;
    lists.termination = settings.termination;
    lists.counts.assign(pixels, 0);
    FrameParams fp = frame_params(scene, settings);
    fp.clusters = uint64_t(reinterpret_cast<uintptr_t>(table.data()));
    const std::array<glm::vec4, SM_TF_SIZE> tf = sample_table(settings);
    fp.tf = uint64_t(reinterpret_cast<uintptr_t>(tf.data()));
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
                    for (uint x = 0; x < settings.width; ++x) sm_render_pixel(&bvh, fp, x, y);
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
