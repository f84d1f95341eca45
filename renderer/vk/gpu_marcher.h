// The marcher on a Vulkan device: the scene's buffers, BLAS per cluster and TLAS, and frames.
#pragma once

#include "renderer/frame.h"
#include "renderer/traversal.h"
#include "renderer/vk/lists.h"

namespace sm {

struct GpuCluster {
    Buffer points, tets, pyramids, wedges, hexes, shell, indices;
    Buffer neighbors[4];
    // Per point: the shown values in scalars[shown], the next timestep's staged in the other, so
    // that a timestep change swaps them between frames instead of stalling on the upload.
    Buffer scalars[2];
    AccelStructure blas;  // ray-query traversal only
};

// What a frame writes, made at the first frame and grown only when a frame needs more (a larger
// size, more fragments): never allocated per frame.
struct FrameTargets {
    Buffer frame, tf;                     // FrameParams, TransferTable::entries
    Buffer counts, offsets, fragments;    // per pixel; fragments as the list mode stores them
    Buffer packed_offsets, packed;        // compacted: the lists as the compositor reads them
};

struct GpuMarcher {
    const VulkanContext* ctx = nullptr;  // not owned
    Traversal traversal = Traversal::RayQuery;  // never Auto once made
    uint64_t traversal_bytes = 0;        // the BLAS, their index buffers and the TLAS, or the BVH's nodes and triangles
    uint64_t resident_bytes = 0;         // every buffer made with the marcher, the traversal's among them
    std::vector<GpuCluster> clusters;
    Buffer cluster_table;                // ClusterGpu[], host-visible: a timestep swap rewrites its scalars
    Buffer march_stats;                  // uint[SM_STAT_COUNT], host-visible
    uint shown = 0;                      // which of GpuCluster::scalars the cluster table points at
    AccelStructure tlas;                 // ray-query traversal
    Buffer bvh_nodes, bvh_triangles;     // compute traversal; bvh_nodes the element BVH for point queries
    Buffer bvh_elements, element_ids;    // point-query sampler
    uint bvh_node_count = 0;
    MarchPipeline pipeline;
    MarchPipeline lit_pipeline;          // lit frames' variant (SM_LIGHTING), made on the first
    Sampler sampler = Sampler::March;
    ListPasses lists;
    FrameTargets targets;
};

// Throws VulkanError when traversal is RayQuery and the device has no ray queries. The
// point-query sampler uses no shell traversal (traversal is then Compute: no ray queries).
GpuMarcher create_gpu_marcher(const VulkanContext& ctx, const Scene& scene, Traversal traversal = Traversal::Auto,
                              Sampler sampler = Sampler::March);
void destroy_gpu_marcher(GpuMarcher& m);

struct GpuFrameTimes {
    double integrate_ms = 0.0;  // both passes in two-pass mode
    double count_ms = 0.0;      // two-pass mode: the first pass, shell traversal without marching
    double compact_ms = 0.0;    // prefix sum and compaction on the device, and reading the lists back
};

// The frame's fragment lists, compacted on the device: pixel by pixel in one buffer, offsets the
// prefix sum of the counts, as the deep compositor sends them.
// Writes a cluster's values into its spare scalar buffer. Safe while a frame renders (it reads
// the other one); not while another stage or swap runs.
void stage_scalars(GpuMarcher& m, size_t cluster, const std::vector<float>& values);
// Shows the staged values: between frames only.
void swap_scalars(GpuMarcher& m);

FragmentLists render_gpu(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, GpuFrameTimes* times = nullptr);

}  // namespace sm
