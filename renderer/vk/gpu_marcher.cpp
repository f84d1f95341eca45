#include "renderer/vk/gpu_marcher.h"

#include "renderer/bvh.h"
#include "shaders/march.spv.h"
#include "shaders/march_compute.spv.h"
#include "shaders/march_compute_lit.spv.h"
#include "shaders/march_lit.spv.h"
#include "shaders/point_query.spv.h"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace sm {
namespace {

constexpr VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags as_input = VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR;

// Counted in `resident` (bytes).
template <class T>
Buffer upload(const VulkanContext& ctx, uint64_t& resident, const std::vector<T>& v, VkBufferUsageFlags usage = storage) {
    resident += v.size() * sizeof(T);
    return create_buffer(ctx, v.size() * sizeof(T), usage, v.empty() ? nullptr : v.data());
}

// Before a frame allocates anything: its per-pixel buffers and, in a fixed mode, its lists (whose
// size the settings give) must fit beside the mesh. A two-pass frame's lists are checked when
// their count is known.
void check_frame_fits(const GpuMarcher& m, const FrameSettings& s) {
    const VkDeviceSize pixels = VkDeviceSize(s.width) * s.height;
    const bool fixed = s.list_mode == SM_LISTS_FIXED_DROP || s.list_mode == SM_LISTS_FIXED_MERGE;
    const VkDeviceSize lists = fixed ? pixels * s.capacity * sizeof(Fragment) : 0;
    const VkDeviceSize image = pixels * sizeof(glm::vec4);  // the composited frame
    const VkDeviceSize total = m.resident_bytes + 3 * pixels * sizeof(uint) + lists + image;
    std::string what = "a " + std::to_string(s.width) + "x" + std::to_string(s.height) + " frame";
    if (fixed)
        what += " with --fragments fixed:" + std::to_string(s.capacity) + (s.list_mode == SM_LISTS_FIXED_DROP ? ":drop" : ":merge");
    check_device_fits(*m.ctx, std::max(lists, image), total, what);
}

}  // namespace

GpuMarcher create_gpu_marcher(const VulkanContext& ctx, const Scene& scene, Traversal traversal, Sampler sampler) {
    if (sampler == Sampler::PointQuery) traversal = Traversal::Compute;
    if (traversal == Traversal::RayQuery && !ctx.ray_query)
        throw VulkanError("--traversal ray-query: " + ctx.device_name + " has no ray queries (VK_KHR_ray_query with acceleration structures); use " +
                          (ctx.ray_tracing_pipeline ? "--traversal pipeline or " : "") + "--traversal compute");
    if (traversal == Traversal::Pipeline && !ctx.ray_tracing_pipeline)
        throw VulkanError("--traversal pipeline: " + ctx.device_name +
                          " has no ray-tracing pipelines (VK_KHR_ray_tracing_pipeline with acceleration structures); use --traversal compute");
    GpuMarcher m;
    m.ctx = &ctx;
    if (traversal == Traversal::Auto) traversal = auto_traversal(ctx.description);
    m.traversal = traversal;
    const bool rq = traversal == Traversal::RayQuery || traversal == Traversal::Pipeline;  // a TLAS of per-cluster BLAS
    // Only with the extension may a buffer be an acceleration-structure build input.
    const VkBufferUsageFlags input = rq ? storage | as_input : storage;
    std::vector<ClusterRecord> table;
    std::vector<AccelStructure> blas;
    for (size_t i = 0; i < scene.clusters.size(); ++i) {
        const Cluster& c = scene.clusters[i];
        const ClusterTopology& t = scene.topology[i];
        ClusterBuffers g;
        if (scene.scalars[i].size() != c.points.size()) throw std::invalid_argument("create_gpu_marcher: not one value per point");
        std::vector<glm::vec4> points(c.points.size());
        for (size_t k = 0; k < points.size(); ++k) points[k] = glm::vec4(c.points[k], scene.scalars[i][k]);
        static_assert(sizeof(glm::vec4) == SM_DEVICE_POINT_BYTES);
        g.points = upload(ctx, m.resident_bytes, points, input);
        if (sampler == Sampler::March) {  // the point-query sampler reads only points (with their values) and its BVH
            g.tets = upload(ctx, m.resident_bytes, t.tets);
            g.pyramids = upload(ctx, m.resident_bytes, t.pyramids);
            g.wedges = upload(ctx, m.resident_bytes, t.wedges);
            g.hexes = upload(ctx, m.resident_bytes, t.hexes);
            for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) g.neighbors[k] = upload(ctx, m.resident_bytes, t.neighbors[k]);
            g.shell = upload(ctx, m.resident_bytes, t.shell);
            g.hull = upload(ctx, m.resident_bytes, scene.hull[i]);
        }
        if (rq) {
            std::vector<uint> indices;
            indices.reserve(t.shell.size() * 3);
            for (const ShellTriangle& s : t.shell) indices.insert(indices.end(), s.v, s.v + 3);
            g.indices = upload(ctx, m.resident_bytes, indices, input);
            g.blas = build_blas(ctx, g.points, uint32_t(c.points.size()), g.indices, uint32_t(t.shell.size()));
            blas.push_back(g.blas);
            m.traversal_bytes += g.blas.storage.size + g.indices.size;
            m.resident_bytes += g.blas.storage.size;
        }

        ClusterRecord cg = cluster_record(c, t);
        cg.points = g.points.address;
        cg.tets = g.tets.address;
        cg.pyramids = g.pyramids.address;
        cg.wedges = g.wedges.address;
        cg.hexes = g.hexes.address;
        for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) cg.neighbors[k] = g.neighbors[k].address;
        cg.shell = g.shell.address;
        cg.hull = g.hull.address;
        table.push_back(cg);
        m.clusters.push_back(g);
    }
    if (rq) {
        m.tlas = build_tlas(ctx, blas);
        m.traversal_bytes += m.tlas.storage.size;
        m.resident_bytes += m.tlas.storage.size;
        m.pipeline = traversal == Traversal::Pipeline ? create_trace_pipeline(ctx)
                                                      : create_march_pipeline(ctx, sm_march_spv, sizeof(sm_march_spv), true);
    } else if (sampler == Sampler::PointQuery) {
        ElementBvh bvh = build_element_bvh(scene);
        m.bvh_nodes = upload(ctx, m.resident_bytes, bvh.nodes);
        m.bvh_elements = upload(ctx, m.resident_bytes, bvh.elements);
        m.element_ids = upload(ctx, m.resident_bytes, bvh.ids);
        m.bvh_node_count = uint(bvh.nodes.size());
        m.traversal_bytes = bvh.bytes();
        m.pipeline = create_march_pipeline(ctx, sm_point_query_spv, sizeof(sm_point_query_spv), false);
    } else {
        ShellBvh bvh = build_shell_bvh(scene);
        for (size_t i = 0; i < table.size(); ++i) table[i].bvh_root = bvh.cluster_roots[i];
        m.bvh_nodes = upload(ctx, m.resident_bytes, bvh.nodes);
        m.bvh_triangles = upload(ctx, m.resident_bytes, bvh.triangles);
        m.bvh_node_count = uint(bvh.nodes.size());
        m.traversal_bytes = bvh.bytes();
        m.pipeline = create_march_pipeline(ctx, sm_march_compute_spv, sizeof(sm_march_compute_spv), false);
    }
    m.cluster_table = upload(ctx, m.resident_bytes, table);
    m.march_stats = create_buffer(ctx, SM_STAT_COUNT * sizeof(uint), storage);
    m.targets.tf = create_buffer(ctx, SM_TF_SIZE * sizeof(glm::vec4), VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    VkBufferViewCreateInfo view{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    view.buffer = m.targets.tf.buffer;
    view.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    view.range = VK_WHOLE_SIZE;
    VK_CHECK(vkCreateBufferView(ctx.device, &view, nullptr, &m.targets.tf_texels));
    m.lists = create_list_passes(ctx);
    m.sampler = sampler;
    return m;
}

namespace {

// The marcher with the effects (gradient probes, shadow rays), made on the first lit frame: it
// takes long to compile, and most sessions never light a frame. The pipeline traversal lights its frames with the
// compute traversal, whose BVH is built then: lavapipe took more than ten minutes to compile the
// lit marcher as a ray-generation shader.
MarchPipeline& lit_pipeline(GpuMarcher& m, const Scene& scene) {
    if (m.sampler == Sampler::PointQuery) throw VulkanError("--shading phong, --shadows: the point-query sampler does not light samples; leave out --sampler point-query");
    if (m.lit_pipeline.pipeline) return m.lit_pipeline;
    const VulkanContext& ctx = *m.ctx;
    if (m.traversal == Traversal::RayQuery) {
        m.lit_pipeline = create_march_pipeline(ctx, sm_march_lit_spv, sizeof sm_march_lit_spv, true);
        return m.lit_pipeline;
    }
    if (m.traversal == Traversal::Pipeline) {
        ShellBvh bvh = build_shell_bvh(scene);
        auto* table = static_cast<ClusterRecord*>(m.cluster_table.mapped);
        for (size_t i = 0; i < m.clusters.size(); ++i) table[i].bvh_root = bvh.cluster_roots[i];
        m.bvh_nodes = upload(ctx, m.resident_bytes, bvh.nodes);
        m.bvh_triangles = upload(ctx, m.resident_bytes, bvh.triangles);
        m.bvh_node_count = uint(bvh.nodes.size());
    }
    m.lit_pipeline = create_march_pipeline(ctx, sm_march_compute_lit_spv, sizeof sm_march_compute_lit_spv, false);
    return m.lit_pipeline;
}

}  // namespace

void destroy_gpu_marcher(GpuMarcher& m) {
    const VulkanContext& ctx = *m.ctx;
    destroy_pipeline(ctx, m.pipeline);
    if (m.lit_pipeline.pipeline) destroy_pipeline(ctx, m.lit_pipeline);
    destroy_list_passes(ctx, m.lists);
    FrameBuffers& t = m.targets;
    vkDestroyBufferView(ctx.device, t.tf_texels, nullptr);
    for (Buffer* b : {&t.frame, &t.tf, &t.counts, &t.offsets, &t.fragments, &t.packed_offsets, &t.packed}) destroy_buffer(ctx, *b);
    destroy_accel(ctx, m.tlas);
    destroy_buffer(ctx, m.bvh_nodes);
    destroy_buffer(ctx, m.bvh_triangles);
    destroy_buffer(ctx, m.bvh_elements);
    destroy_buffer(ctx, m.element_ids);
    destroy_buffer(ctx, m.cluster_table);
    destroy_buffer(ctx, m.march_stats);
    for (ClusterBuffers& g : m.clusters) {
        destroy_accel(ctx, g.blas);
        for (Buffer* b : {&g.points, &g.tets, &g.pyramids, &g.wedges, &g.hexes, &g.shell, &g.hull, &g.indices}) destroy_buffer(ctx, *b);
        for (Buffer& b : g.neighbors) destroy_buffer(ctx, b);
    }
    m.clusters.clear();
}

void set_values(GpuMarcher& m, const std::vector<std::vector<float>>& values) {
    if (values.size() != m.clusters.size()) throw std::invalid_argument("set_values: not one list of values per cluster");
    for (size_t i = 0; i < values.size(); ++i) {
        if (values[i].size() != static_cast<const ClusterRecord*>(m.cluster_table.mapped)[i].point_count)
            throw std::invalid_argument("set_values: not one value per point");
        auto* points = static_cast<glm::vec4*>(m.clusters[i].points.mapped);
        for (size_t k = 0; k < values[i].size(); ++k) points[k].w = values[i][k];
    }
}

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Scans the frame's counts into `into` on the device, adding the time to compact_ms; returns the total.
uint64_t prefix_sum(GpuMarcher& m, const Buffer& into, uint64_t pixels, double& compact_ms) {
    const FrameBuffers& t = m.targets;
    auto t0 = Clock::now();
    submit_and_wait(*m.ctx, [&](VkCommandBuffer cmd) { record_prefix_sum(*m.ctx, cmd, m.lists, t.counts.address, into.address, pixels); });
    compact_ms += ms_since(t0);
    return uint64_t(static_cast<const uint*>(into.mapped)[pixels - 1]) + static_cast<const uint*>(t.counts.mapped)[pixels - 1];
}

// A frame marched, its lists left on the device: per pixel t.counts fragments, from
// lists.from_offsets (two-pass) or at pixel * lists.capacity (fixed) in lists.from. With an
// image, fixed lists are also composited into it by the marcher (FrameParams::composite).
struct MarchedFrame {
    CompactParams lists{};  // what compact.comp and composite.comp read: unset fields zero
    FrameTimes times;
};

MarchedFrame march_frame(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, VkDeviceAddress image = 0) {
    MarchedFrame marched;
    FrameTimes& times = marched.times;
    CompactParams& lists = marched.lists;
    const VulkanContext& ctx = *m.ctx;
    FrameBuffers& t = m.targets;
    const size_t pixels = size_t(settings.width) * settings.height;
    check_frame_fits(m, settings);
    FrameParams fp = frame_params(scene, settings);
    MarchPipeline& pipeline = lit(settings.shading) ? lit_pipeline(m, scene) : m.pipeline;  // before the BVH's addresses
    reserve(ctx, t.frame, sizeof(FrameParams), storage);
    const std::array<glm::vec4, SM_TF_SIZE> table = sample_table(settings);
    std::memcpy(t.tf.mapped, table.data(), sizeof table);
    reserve(ctx, t.counts, pixels * sizeof(uint), storage);
    reserve(ctx, t.offsets, pixels * sizeof(uint), storage);
    fp.clusters = m.cluster_table.address;
    fp.counts = t.counts.address;
    fp.offsets = t.offsets.address;
    fp.march_stats = m.march_stats.address;
    fp.bvh_nodes = m.bvh_nodes.address;
    fp.bvh_triangles = m.bvh_triangles.address;
    fp.bvh_elements = m.bvh_elements.address;
    fp.element_ids = m.element_ids.address;
    fp.bvh_node_count = m.bvh_node_count;
    fp.image = image;
    std::memset(m.march_stats.mapped, 0, SM_STAT_COUNT * sizeof(uint));
    auto run = [&](uint mode) {
        fp.list_mode = mode;
        std::memcpy(t.frame.mapped, &fp, sizeof fp);
        bind_march_resources(ctx, pipeline, m.tlas, t.frame, t.tf_texels);
        auto t0 = Clock::now();
        submit_and_wait(ctx, [&](VkCommandBuffer cmd) { dispatch_pixels(ctx, cmd, pipeline, fp.width, fp.height, SM_LOCAL_SIZE); });
        double ms = ms_since(t0);
        times.integrate_ms += ms;
        if (mode == SM_LISTS_COUNT) times.segment_search_ms = ms;
    };
    lists.counts = t.counts.address;
    lists.pixels = uint(pixels);
    if (settings.list_mode == SM_LISTS_COUNT || settings.list_mode == SM_LISTS_STORE) {
        run(SM_LISTS_COUNT);
        reserve(ctx, t.fragments, prefix_sum(m, t.offsets, pixels, times.compact_ms) * sizeof(Fragment), storage);
        fp.fragments = t.fragments.address;
        run(SM_LISTS_STORE);
        lists.from_offsets = t.offsets.address;
    } else {
        reserve(ctx, t.fragments, pixels * settings.capacity * sizeof(Fragment), storage);
        fp.fragments = t.fragments.address;
        fp.composite = image != 0 ? 1u : 0u;
        run(settings.list_mode);
        lists.capacity = settings.capacity;
    }
    lists.from = t.fragments.address;
    return marched;
}

}  // namespace

FragmentLists render_gpu(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, FrameTimes* times) {
    const VulkanContext& ctx = *m.ctx;
    FrameBuffers& t = m.targets;
    MarchedFrame marched = march_frame(m, scene, settings);
    CompactParams& c = marched.lists;
    FrameTimes& tm = marched.times;
    const size_t pixels = c.pixels;
    reserve(ctx, t.packed_offsets, pixels * sizeof(uint), storage);
    uint64_t total = prefix_sum(m, t.packed_offsets, pixels, tm.compact_ms);
    auto t0 = Clock::now();
    reserve(ctx, t.packed, total * sizeof(Fragment), storage);
    c.to = t.packed.address;
    c.to_offsets = t.packed_offsets.address;
    submit_and_wait(ctx, [&](VkCommandBuffer cmd) { dispatch_blocks(ctx, cmd, m.lists.compact, pixels, &c, sizeof c); });
    FragmentLists lists;
    lists.width = settings.width;
    lists.height = settings.height;
    lists.termination = settings.termination;
    lists.counts.resize(pixels);
    lists.offsets.resize(pixels);
    std::memcpy(lists.counts.data(), t.counts.mapped, pixels * sizeof(uint));
    std::memcpy(lists.offsets.data(), t.packed_offsets.mapped, pixels * sizeof(uint));
    lists.fragments.resize(total);
    if (total > 0) std::memcpy(lists.fragments.data(), t.packed.mapped, total * sizeof(Fragment));
    tm.compact_ms += ms_since(t0);
    lists.lost_segments = static_cast<const uint*>(m.march_stats.mapped)[SM_STAT_LOST_SEGMENTS];
    if (times) *times = tm;
    return lists;
}

GpuImage render_gpu_image(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, FrameTimes* times) {
    const VulkanContext& ctx = *m.ctx;
    FrameBuffers& t = m.targets;
    const size_t pixels = size_t(settings.width) * settings.height;
    // The compositor's own output buffer (composite_on_device's), which a one-rank job has no other use for.
    Buffer& image = m.lists.image;
    reserve(ctx, image, pixels * sizeof(glm::vec4), storage);
    MarchedFrame marched = march_frame(m, scene, settings, image.address);
    const CompactParams& lists = marched.lists;
    auto t0 = Clock::now();
    if (lists.capacity == 0) {  // two-pass lists, in the order their segments were found
        CompositeParams c{lists.counts, lists.from_offsets, lists.from, image.address, lists.pixels, 1, settings.termination, 0};
        submit_and_wait(ctx, [&](VkCommandBuffer cmd) { dispatch_blocks(ctx, cmd, m.lists.composite, pixels, &c, sizeof c); });
    }
    GpuImage out;
    out.rgba.resize(pixels);
    std::memcpy(out.rgba.data(), image.mapped, pixels * sizeof(glm::vec4));
    out.counts.resize(pixels);
    std::memcpy(out.counts.data(), t.counts.mapped, pixels * sizeof(uint));
    out.lost_segments = static_cast<const uint*>(m.march_stats.mapped)[SM_STAT_LOST_SEGMENTS];
    marched.times.composite_ms = ms_since(t0);
    if (times) *times = marched.times;
    return out;
}

}  // namespace sm
