// Compute pipelines and the one helper that dispatches them.
#pragma once

#include "renderer/vk/accel.h"

#include <cstddef>
#include <vector>

namespace sm {

// The marcher's pipeline: the frame parameters, and for the ray-query and pipeline traversals
// the TLAS. A compute pipeline, or a ray-tracing one with its shader binding table.
struct MarchPipeline {
    bool tlas = false;  // whether it binds a TLAS
    VkPipelineBindPoint bind_point = VK_PIPELINE_BIND_POINT_COMPUTE;
    std::vector<VkShaderModule> modules;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
    Buffer binding_table;  // ray tracing: the group handles the regions below point into
    VkStridedDeviceAddressRegionKHR raygen{}, miss{}, hit{}, callable{};
};

MarchPipeline create_march_pipeline(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes, bool tlas);
// The pipeline traversal's: march.rgen, with shell_hit.rchit and .rahit in one hit group and
// shell_hit.rmiss. Needs ctx.ray_tracing_pipeline.
MarchPipeline create_trace_pipeline(const VulkanContext& ctx);
// tlas is not read by a pipeline without one; tf: the transfer function's texels (SM_BINDING_TF).
void bind_march_resources(const VulkanContext& ctx, MarchPipeline& p, const AccelStructure& tlas, const Buffer& frame, VkBufferView tf);
void destroy_pipeline(const VulkanContext& ctx, MarchPipeline& p);

// A pass whose buffers all hang off its push constants: no descriptors.
struct ComputePipeline {
    VkShaderModule module = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    uint32_t push_bytes = 0;
};

ComputePipeline create_compute_pipeline(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes, uint32_t push_bytes);
void destroy_pipeline(const VulkanContext& ctx, ComputePipeline& p);

// Dispatches workgroups of SM_BLOCK_SIZE invocations, one per work item, in rows of
// workgroups when one row would exceed the device's limit; throws on no items, push constants
// of the wrong size, or a grid the device cannot take.
void dispatch_blocks(const VulkanContext& ctx, VkCommandBuffer cmd, const ComputePipeline& p, uint64_t items, const void* push,
                     uint32_t push_bytes);

// Makes one pass's buffer writes visible to the next pass.
void compute_barrier(VkCommandBuffer cmd);

// Dispatches enough workgroups of local_size^2 invocations to cover width x height (a
// ray-tracing pipeline: width x height launches); throws on an empty grid or one beyond the
// device's limits instead of letting the driver decide.
void dispatch_pixels(const VulkanContext& ctx, VkCommandBuffer cmd, const MarchPipeline& p, uint32_t width, uint32_t height,
                     uint32_t local_size);

}  // namespace sm
