#include "renderer/vk/gpu_marcher.h"

#include "shaders/march.spv.h"

#include <chrono>
#include <cstring>

namespace sm {
namespace {

constexpr VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags as_input = VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR;

template <class T>
Buffer upload(const VulkanContext& ctx, const std::vector<T>& v, VkBufferUsageFlags usage = storage) {
    return create_buffer(ctx, v.size() * sizeof(T), usage, v.empty() ? nullptr : v.data());
}

}  // namespace

GpuMarcher create_gpu_marcher(const VulkanContext& ctx, const Scene& scene) {
    GpuMarcher m;
    m.ctx = &ctx;
    std::vector<ClusterGpu> table;
    std::vector<AccelStructure> blas;
    for (size_t i = 0; i < scene.clusters.size(); ++i) {
        const Cluster& c = scene.clusters[i];
        const ClusterTopology& t = scene.topology[i];
        GpuCluster g;
        g.points = upload(ctx, c.points, storage | as_input);
        g.scalars = upload(ctx, scene.scalars[i]);
        g.tets = upload(ctx, t.tets);
        g.pyramids = upload(ctx, t.pyramids);
        g.wedges = upload(ctx, t.wedges);
        g.hexes = upload(ctx, t.hexes);
        for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) g.neighbors[k] = upload(ctx, t.neighbors[k]);
        g.shell = upload(ctx, t.shell);
        std::vector<uint> indices;
        indices.reserve(t.shell.size() * 3);
        for (const ShellTriangle& s : t.shell) indices.insert(indices.end(), s.v, s.v + 3);
        g.indices = upload(ctx, indices, storage | as_input);
        g.blas = build_blas(ctx, g.points, uint32_t(c.points.size()), g.indices, uint32_t(t.shell.size()));
        blas.push_back(g.blas);

        ClusterGpu cg = cluster_gpu(c, t);
        cg.points = g.points.address;
        cg.scalars = g.scalars.address;
        cg.tets = g.tets.address;
        cg.pyramids = g.pyramids.address;
        cg.wedges = g.wedges.address;
        cg.hexes = g.hexes.address;
        for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) cg.neighbors[k] = g.neighbors[k].address;
        cg.shell = g.shell.address;
        table.push_back(cg);
        m.clusters.push_back(g);
    }
    m.cluster_table = upload(ctx, table);
    m.march_stats = create_buffer(ctx, SM_STAT_COUNT * sizeof(uint), storage);
    m.tlas = build_tlas(ctx, blas);
    m.pipeline = create_march_pipeline(ctx, sm_march_spv, sizeof(sm_march_spv));
    m.lists = create_list_passes(ctx);
    return m;
}

void destroy_gpu_marcher(GpuMarcher& m) {
    const VulkanContext& ctx = *m.ctx;
    destroy_pipeline(ctx, m.pipeline);
    destroy_list_passes(ctx, m.lists);
    destroy_accel(ctx, m.tlas);
    destroy_buffer(ctx, m.cluster_table);
    destroy_buffer(ctx, m.march_stats);
    for (GpuCluster& g : m.clusters) {
        destroy_accel(ctx, g.blas);
        for (Buffer* b : {&g.points, &g.scalars, &g.tets, &g.pyramids, &g.wedges, &g.hexes, &g.shell, &g.indices}) destroy_buffer(ctx, *b);
        for (Buffer& b : g.neighbors) destroy_buffer(ctx, b);
    }
    m.clusters.clear();
}

FragmentLists render_gpu(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, GpuFrameTimes* times) {
    const VulkanContext& ctx = *m.ctx;
    const size_t pixels = size_t(settings.width) * settings.height;
    FrameParams fp = frame_params(scene, settings);
    Buffer tf = create_buffer(ctx, sizeof settings.tf.entries, storage, settings.tf.entries.data());
    Buffer counts = create_buffer(ctx, pixels * sizeof(uint), storage);
    Buffer offsets = create_buffer(ctx, pixels * sizeof(uint), storage);
    Buffer fragments;
    Buffer frame = create_buffer(ctx, sizeof(FrameParams), storage);
    fp.clusters = m.cluster_table.address;
    fp.tf = tf.address;
    fp.counts = counts.address;
    fp.offsets = offsets.address;
    fp.march_stats = m.march_stats.address;
    std::memset(m.march_stats.mapped, 0, SM_STAT_COUNT * sizeof(uint));

    FragmentLists lists;
    lists.width = settings.width;
    lists.height = settings.height;
    auto run = [&](uint mode) {
        fp.list_mode = mode;
        std::memcpy(frame.mapped, &fp, sizeof fp);
        bind_march_resources(ctx, m.pipeline, m.tlas, frame);
        auto t0 = std::chrono::steady_clock::now();
        submit_and_wait(ctx, [&](VkCommandBuffer cmd) { dispatch_pixels(ctx, cmd, m.pipeline, fp.width, fp.height, SM_LOCAL_SIZE); });
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (times) {
            times->integrate_ms += ms;
            if (mode == SM_LISTS_COUNT) times->count_ms = ms;
        }
    };
    double compact_ms = 0.0;
    std::vector<Buffer> scratch;
    // Scans the counts into `into` on the device; returns the total.
    auto prefix_sum = [&](const Buffer& into) {
        auto t0 = std::chrono::steady_clock::now();
        submit_and_wait(ctx, [&](VkCommandBuffer cmd) { record_prefix_sum(ctx, cmd, m.lists, counts.address, into.address, pixels, scratch); });
        compact_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return uint64_t(static_cast<const uint*>(into.mapped)[pixels - 1]) + static_cast<const uint*>(counts.mapped)[pixels - 1];
    };
    if (times) *times = GpuFrameTimes{};
    CompactParams c{};
    c.counts = counts.address;
    c.pixels = uint(pixels);
    if (settings.list_mode == SM_LISTS_COUNT || settings.list_mode == SM_LISTS_STORE) {
        run(SM_LISTS_COUNT);
        fragments = create_buffer(ctx, prefix_sum(offsets) * sizeof(Fragment), storage);
        fp.fragments = fragments.address;
        run(SM_LISTS_STORE);
        c.from_offsets = offsets.address;
    } else {
        fragments = create_buffer(ctx, pixels * settings.capacity * sizeof(Fragment), storage);
        fp.fragments = fragments.address;
        run(settings.list_mode);
        c.capacity = settings.capacity;
    }
    Buffer packed_offsets = create_buffer(ctx, pixels * sizeof(uint), storage);
    uint64_t total = prefix_sum(packed_offsets);
    auto t0 = std::chrono::steady_clock::now();
    Buffer packed = create_buffer(ctx, total * sizeof(Fragment), storage);
    c.from = fragments.address;
    c.to = packed.address;
    c.to_offsets = packed_offsets.address;
    submit_and_wait(ctx, [&](VkCommandBuffer cmd) { dispatch_blocks(ctx, cmd, m.lists.compact, pixels, &c, sizeof c); });
    lists.counts.resize(pixels);
    lists.offsets.resize(pixels);
    std::memcpy(lists.counts.data(), counts.mapped, pixels * sizeof(uint));
    std::memcpy(lists.offsets.data(), packed_offsets.mapped, pixels * sizeof(uint));
    lists.fragments.resize(total);
    if (total > 0) std::memcpy(lists.fragments.data(), packed.mapped, total * sizeof(Fragment));
    compact_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (times) times->compact_ms = compact_ms;
    lists.lost_segments = static_cast<const uint*>(m.march_stats.mapped)[SM_STAT_LOST_SEGMENTS];
    for (Buffer& b : scratch) destroy_buffer(ctx, b);
    for (Buffer* b : {&tf, &counts, &offsets, &fragments, &packed_offsets, &packed, &frame}) destroy_buffer(ctx, *b);
    return lists;
}

}  // namespace sm
