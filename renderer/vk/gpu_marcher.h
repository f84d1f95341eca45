// The marcher on a Vulkan device: the scene's buffers, BLAS per cluster and TLAS, and frames.
#pragma once

#include "renderer/frame.h"
#include "renderer/vk/lists.h"

namespace sm {

struct GpuCluster {
    Buffer points, scalars, tets, pyramids, wedges, hexes, shell, indices;
    Buffer neighbors[4];
    AccelStructure blas;
};

struct GpuMarcher {
    const VulkanContext* ctx = nullptr;  // not owned
    std::vector<GpuCluster> clusters;
    Buffer cluster_table;                // ClusterGpu[]
    Buffer march_stats;                  // uint[SM_STAT_COUNT], host-visible
    AccelStructure tlas;
    MarchPipeline pipeline;
    ListPasses lists;
};

GpuMarcher create_gpu_marcher(const VulkanContext& ctx, const Scene& scene);
void destroy_gpu_marcher(GpuMarcher& m);

struct GpuFrameTimes {
    double integrate_ms = 0.0;  // both passes in two-pass mode
    double count_ms = 0.0;      // two-pass mode: the first pass, shell traversal without marching
    double compact_ms = 0.0;    // prefix sum and compaction on the device, and reading the lists back
};

// The frame's fragment lists, compacted on the device: pixel by pixel in one buffer, offsets the
// prefix sum of the counts, as the deep compositor sends them.
FragmentLists render_gpu(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, GpuFrameTimes* times = nullptr);

}  // namespace sm
