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
    m.tlas = build_tlas(ctx, blas);
    m.pipeline = create_march_pipeline(ctx, sm_march_spv, sizeof(sm_march_spv));
    return m;
}

void destroy_gpu_marcher(GpuMarcher& m) {
    const VulkanContext& ctx = *m.ctx;
    destroy_pipeline(ctx, m.pipeline);
    destroy_accel(ctx, m.tlas);
    destroy_buffer(ctx, m.cluster_table);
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

    FragmentLists lists;
    lists.width = settings.width;
    lists.height = settings.height;
    lists.counts.resize(pixels);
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
    if (times) *times = GpuFrameTimes{};
    if (settings.list_mode == SM_LISTS_COUNT || settings.list_mode == SM_LISTS_STORE) {
        run(SM_LISTS_COUNT);
        std::memcpy(lists.counts.data(), counts.mapped, pixels * sizeof(uint));
        uint64_t total = prefix_offsets(lists.counts, lists.offsets);
        std::memcpy(offsets.mapped, lists.offsets.data(), pixels * sizeof(uint));
        fragments = create_buffer(ctx, total * sizeof(Fragment), storage);
        fp.fragments = fragments.address;
        run(SM_LISTS_STORE);
    } else {
        fragments = create_buffer(ctx, pixels * settings.capacity * sizeof(Fragment), storage);
        fp.fragments = fragments.address;
        lists.offsets.resize(pixels);
        for (size_t p = 0; p < pixels; ++p) lists.offsets[p] = uint(p * settings.capacity);
        run(settings.list_mode);
    }
    std::memcpy(lists.counts.data(), counts.mapped, pixels * sizeof(uint));
    lists.fragments.resize(fragments.size / sizeof(Fragment));
    std::memcpy(lists.fragments.data(), fragments.mapped, lists.fragments.size() * sizeof(Fragment));
    for (Buffer* b : {&tf, &counts, &offsets, &fragments, &frame}) destroy_buffer(ctx, *b);
    return lists;
}

}  // namespace sm
