#include "renderer/vk/accel.h"

#include "shaders/shared/elements.h"

namespace sm {
namespace {

AccelStructure build(const VulkanContext& ctx, VkAccelerationStructureTypeKHR type, const VkAccelerationStructureGeometryKHR& geometry,
                     uint32_t primitives) {
    VkAccelerationStructureBuildGeometryInfoKHR info{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    info.type = type;
    info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
    info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
    info.geometryCount = 1;
    info.pGeometries = &geometry;
    VkAccelerationStructureBuildSizesInfoKHR sizes{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
    ctx.fn.get_build_sizes(ctx.device, VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &info, &primitives, &sizes);

    AccelStructure as;
    as.storage = create_buffer(ctx, sizes.accelerationStructureSize, VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR);
    VkAccelerationStructureCreateInfoKHR ci{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
    ci.buffer = as.storage.buffer;
    ci.size = sizes.accelerationStructureSize;
    ci.type = type;
    VK_CHECK(ctx.fn.create_acceleration_structure(ctx.device, &ci, nullptr, &as.handle));

    VkDeviceSize align = ctx.as_properties.minAccelerationStructureScratchOffsetAlignment;
    Buffer scratch = create_buffer(ctx, sizes.buildScratchSize + align, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    info.dstAccelerationStructure = as.handle;
    info.scratchData.deviceAddress = (scratch.address + align - 1) / align * align;
    VkAccelerationStructureBuildRangeInfoKHR range{primitives, 0, 0, 0};
    const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
    submit_and_wait(ctx, [&](VkCommandBuffer cmd) { ctx.fn.cmd_build_acceleration_structures(cmd, 1, &info, &ranges); });
    destroy_buffer(ctx, scratch);

    VkAccelerationStructureDeviceAddressInfoKHR ai{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
    ai.accelerationStructure = as.handle;
    as.address = ctx.fn.get_acceleration_structure_address(ctx.device, &ai);
    return as;
}

}  // namespace

AccelStructure build_blas(const VulkanContext& ctx, const Buffer& vertices, uint32_t vertex_count, const Buffer& indices,
                          uint32_t triangle_count) {
    VkAccelerationStructureGeometryKHR g{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    g.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
    g.flags = 0;  // not opaque: the entry search filters candidates
    auto& t = g.geometry.triangles;
    t.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
    t.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
    t.vertexData.deviceAddress = vertices.address;
    t.vertexStride = SM_DEVICE_POINT_BYTES;
    t.maxVertex = vertex_count == 0 ? 0 : vertex_count - 1;
    t.indexType = VK_INDEX_TYPE_UINT32;
    t.indexData.deviceAddress = indices.address;
    return build(ctx, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, g, triangle_count);
}

AccelStructure build_tlas(const VulkanContext& ctx, const std::vector<AccelStructure>& blas) {
    std::vector<VkAccelerationStructureInstanceKHR> instances(blas.size());
    for (size_t i = 0; i < blas.size(); ++i) {
        VkAccelerationStructureInstanceKHR& inst = instances[i];
        inst = {};
        inst.transform.matrix[0][0] = inst.transform.matrix[1][1] = inst.transform.matrix[2][2] = 1.0f;
        inst.instanceCustomIndex = uint32_t(i);
        inst.mask = 0xFF;
        inst.accelerationStructureReference = blas[i].address;
    }
    Buffer buffer = create_buffer(ctx, instances.size() * sizeof(VkAccelerationStructureInstanceKHR),
                                  VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR, instances.data());
    VkAccelerationStructureGeometryKHR g{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    g.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
    g.geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
    g.geometry.instances.data.deviceAddress = buffer.address;
    AccelStructure tlas = build(ctx, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, g, uint32_t(instances.size()));
    destroy_buffer(ctx, buffer);
    return tlas;
}

void destroy_accel(const VulkanContext& ctx, AccelStructure& as) {
    if (as.handle) ctx.fn.destroy_acceleration_structure(ctx.device, as.handle, nullptr);
    destroy_buffer(ctx, as.storage);
    as = AccelStructure{};
}

}  // namespace sm
