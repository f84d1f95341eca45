// Acceleration structures: a BLAS over each cluster's shell, one TLAS over the rank's clusters.
#pragma once

#include "renderer/vk/buffer.h"

#include <vector>

namespace sm {

struct AccelStructure {
    VkAccelerationStructureKHR handle = VK_NULL_HANDLE;
    Buffer storage;  // owns the structure's memory
    VkDeviceAddress address = 0;
};

// Builds on the device. vertices: vec3 (12 bytes each); indices: three uint32 per triangle.
AccelStructure build_blas(const VulkanContext& ctx, const Buffer& vertices, uint32_t vertex_count, const Buffer& indices,
                          uint32_t triangle_count);

// One instance per BLAS, identity transform, instance custom index = its position in blas.
AccelStructure build_tlas(const VulkanContext& ctx, const std::vector<AccelStructure>& blas);

void destroy_accel(const VulkanContext& ctx, AccelStructure& as);

}  // namespace sm
