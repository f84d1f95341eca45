// Compute pipelines and the one helper that dispatches them.
#pragma once

#include "renderer/vk/accel.h"

#include <cstddef>

namespace sm {

// The marcher's pipeline: binding 0 the TLAS, binding 1 the frame parameters.
struct MarchPipeline {
    VkShaderModule module = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
};

MarchPipeline create_march_pipeline(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes);
void bind_march_resources(const VulkanContext& ctx, MarchPipeline& p, const AccelStructure& tlas, const Buffer& frame);
void destroy_pipeline(const VulkanContext& ctx, MarchPipeline& p);

// Dispatches enough workgroups of local_size^2 invocations to cover width x height; throws on
// an empty grid or one beyond the device's limits instead of letting the driver decide.
void dispatch_pixels(const VulkanContext& ctx, VkCommandBuffer cmd, const MarchPipeline& p, uint32_t width, uint32_t height,
                     uint32_t local_size);

}  // namespace sm
