#include "renderer/vk/compute.h"

#include "shaders/march_rgen.spv.h"
#include "shaders/shared/abi.h"
#include "shaders/shell_hit_rahit.spv.h"
#include "shaders/shell_hit_rchit.spv.h"
#include "shaders/shell_hit_rmiss.spv.h"

#include <algorithm>
#include <cstring>

namespace sm {
namespace {

VkShaderModule create_module(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes) {
    VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smci.codeSize = bytes;
    smci.pCode = spirv;
    VkShaderModule module = VK_NULL_HANDLE;
    VK_CHECK(vkCreateShaderModule(ctx.device, &smci, nullptr, &module));
    return module;
}

VkPipeline create_pipeline(const VulkanContext& ctx, VkShaderModule module, VkPipelineLayout layout) {
    VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cp.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = module;
    cp.stage.pName = "main";
    cp.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &cp, nullptr, &pipeline));
    return pipeline;
}

// The frame's binding, the transfer function's texels, and the TLAS's when tlas, for the given
// stages; one set.
void create_march_descriptors(const VulkanContext& ctx, MarchPipeline& p, VkShaderStageFlags stages) {
    const VkDescriptorType types[3] = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                       VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR};
    const uint32_t slots[3] = {SM_BINDING_FRAME, SM_BINDING_TF, SM_BINDING_TLAS};
    VkDescriptorSetLayoutBinding bindings[3] = {};
    VkDescriptorPoolSize sizes[3] = {};
    for (int i = 0; i < 3; ++i) {
        bindings[i].binding = slots[i];
        bindings[i].descriptorType = types[i];
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = stages;
        sizes[i] = {types[i], 1};
    }
    const uint32_t count = p.tlas ? 3 : 2;
    VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dl.bindingCount = count;
    dl.pBindings = bindings;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &dl, nullptr, &p.set_layout));
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &p.set_layout;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &pl, nullptr, &p.layout));
    VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dp.maxSets = 1;
    dp.poolSizeCount = count;
    dp.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(ctx.device, &dp, nullptr, &p.pool));
    VkDescriptorSetAllocateInfo da{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    da.descriptorPool = p.pool;
    da.descriptorSetCount = 1;
    da.pSetLayouts = &p.set_layout;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device, &da, &p.set));
}

}  // namespace

MarchPipeline create_march_pipeline(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes, bool tlas) {
    MarchPipeline p;
    p.tlas = tlas;
    p.modules.push_back(create_module(ctx, spirv, bytes));
    create_march_descriptors(ctx, p, VK_SHADER_STAGE_COMPUTE_BIT);
    p.pipeline = create_pipeline(ctx, p.modules[0], p.layout);
    return p;
}

MarchPipeline create_trace_pipeline(const VulkanContext& ctx) {
    if (!ctx.ray_tracing_pipeline) throw VulkanError(ctx.device_name + " has no ray-tracing pipelines");
    MarchPipeline p;
    p.tlas = true;
    p.bind_point = VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR;
    p.modules = {create_module(ctx, sm_march_rgen_spv, sizeof sm_march_rgen_spv),
                 create_module(ctx, sm_shell_hit_rmiss_spv, sizeof sm_shell_hit_rmiss_spv),
                 create_module(ctx, sm_shell_hit_rchit_spv, sizeof sm_shell_hit_rchit_spv),
                 create_module(ctx, sm_shell_hit_rahit_spv, sizeof sm_shell_hit_rahit_spv)};
    create_march_descriptors(ctx, p, VK_SHADER_STAGE_RAYGEN_BIT_KHR);
    const VkShaderStageFlagBits kinds[4] = {VK_SHADER_STAGE_RAYGEN_BIT_KHR, VK_SHADER_STAGE_MISS_BIT_KHR,
                                            VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR, VK_SHADER_STAGE_ANY_HIT_BIT_KHR};
    VkPipelineShaderStageCreateInfo stages[4];
    for (int i = 0; i < 4; ++i) {
        stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        stages[i].stage = kinds[i];
        stages[i].module = p.modules[size_t(i)];
        stages[i].pName = "main";
    }
    VkRayTracingShaderGroupCreateInfoKHR groups[3];
    for (auto& g : groups) {
        g = {VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
        g.generalShader = g.closestHitShader = g.anyHitShader = g.intersectionShader = VK_SHADER_UNUSED_KHR;
    }
    groups[0].type = groups[1].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
    groups[0].generalShader = 0;
    groups[1].generalShader = 1;
    groups[2].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
    groups[2].closestHitShader = 2;
    groups[2].anyHitShader = 3;
    VkRayTracingPipelineCreateInfoKHR ci{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
    ci.stageCount = 4;
    ci.pStages = stages;
    ci.groupCount = 3;
    ci.pGroups = groups;
    ci.maxPipelineRayRecursionDepth = 1;  // only the ray-generation shader traces
    ci.layout = p.layout;
    VK_CHECK(ctx.fn.create_ray_tracing_pipelines(ctx.device, VK_NULL_HANDLE, VK_NULL_HANDLE, 1, &ci, nullptr, &p.pipeline));

    // One record per group, each region starting on the base alignment.
    const VkPhysicalDeviceRayTracingPipelinePropertiesKHR& rt = ctx.rt_properties;
    auto align = [](VkDeviceSize x, VkDeviceSize a) { return (x + a - 1) / a * a; };
    const VkDeviceSize handle = rt.shaderGroupHandleSize, stride = align(handle, rt.shaderGroupHandleAlignment);
    const VkDeviceSize region = align(stride, rt.shaderGroupBaseAlignment);
    std::vector<uint8_t> handles(3 * handle);
    VK_CHECK(ctx.fn.get_shader_group_handles(ctx.device, p.pipeline, 0, 3, handles.size(), handles.data()));
    p.binding_table = create_buffer(ctx, 3 * region + rt.shaderGroupBaseAlignment, VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR);
    const VkDeviceAddress base = align(p.binding_table.address, rt.shaderGroupBaseAlignment);
    for (VkDeviceSize g = 0; g < 3; ++g)
        std::memcpy(static_cast<uint8_t*>(p.binding_table.mapped) + (base - p.binding_table.address) + g * region,
                    handles.data() + g * handle, handle);
    p.raygen = {base, stride, stride};
    p.miss = {base + region, stride, stride};
    p.hit = {base + 2 * region, stride, stride};
    return p;
}

void bind_march_resources(const VulkanContext& ctx, MarchPipeline& p, const AccelStructure& tlas, const Buffer& frame, VkBufferView tf) {
    VkDescriptorBufferInfo bi{frame.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSetAccelerationStructureKHR as{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
    as.accelerationStructureCount = 1;
    as.pAccelerationStructures = &tlas.handle;
    VkWriteDescriptorSet w[3] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}, {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET},
                                 {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
    for (VkWriteDescriptorSet& x : w) {
        x.dstSet = p.set;
        x.descriptorCount = 1;
    }
    w[0].dstBinding = SM_BINDING_FRAME;
    w[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[0].pBufferInfo = &bi;
    w[1].dstBinding = SM_BINDING_TF;
    w[1].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    w[1].pTexelBufferView = &tf;
    w[2].pNext = &as;
    w[2].dstBinding = SM_BINDING_TLAS;
    w[2].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
    vkUpdateDescriptorSets(ctx.device, p.tlas ? 3 : 2, w, 0, nullptr);
}

void destroy_pipeline(const VulkanContext& ctx, MarchPipeline& p) {
    if (p.pool) vkDestroyDescriptorPool(ctx.device, p.pool, nullptr);
    if (p.pipeline) vkDestroyPipeline(ctx.device, p.pipeline, nullptr);
    if (p.layout) vkDestroyPipelineLayout(ctx.device, p.layout, nullptr);
    if (p.set_layout) vkDestroyDescriptorSetLayout(ctx.device, p.set_layout, nullptr);
    for (VkShaderModule m : p.modules) vkDestroyShaderModule(ctx.device, m, nullptr);
    destroy_buffer(ctx, p.binding_table);
    p = MarchPipeline{};
}

ComputePipeline create_compute_pipeline(const VulkanContext& ctx, const uint32_t* spirv, size_t bytes, uint32_t push_bytes) {
    ComputePipeline p;
    p.push_bytes = push_bytes;
    p.module = create_module(ctx, spirv, bytes);
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &range;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &pl, nullptr, &p.layout));
    p.pipeline = create_pipeline(ctx, p.module, p.layout);
    return p;
}

void destroy_pipeline(const VulkanContext& ctx, ComputePipeline& p) {
    if (p.pipeline) vkDestroyPipeline(ctx.device, p.pipeline, nullptr);
    if (p.layout) vkDestroyPipelineLayout(ctx.device, p.layout, nullptr);
    if (p.module) vkDestroyShaderModule(ctx.device, p.module, nullptr);
    p = ComputePipeline{};
}

void dispatch_blocks(const VulkanContext& ctx, VkCommandBuffer cmd, const ComputePipeline& p, uint64_t items, const void* push,
                     uint32_t push_bytes) {
    if (items == 0) throw std::invalid_argument("dispatch_blocks: no work items");
    if (push_bytes != p.push_bytes)
        throw std::invalid_argument("dispatch_blocks: " + std::to_string(push_bytes) + " bytes of push constants for a pass that takes " +
                                    std::to_string(p.push_bytes));
    uint64_t groups = (items + SM_BLOCK_SIZE - 1) / SM_BLOCK_SIZE;
    uint64_t gx = std::min<uint64_t>(groups, ctx.limits.maxComputeWorkGroupCount[0]), gy = (groups + gx - 1) / gx;
    if (gy > ctx.limits.maxComputeWorkGroupCount[1])
        throw std::invalid_argument("dispatch_blocks: " + std::to_string(items) + " work items exceed the device's limits");
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
    vkCmdDispatch(cmd, uint32_t(gx), uint32_t(gy), 1);
}

void compute_barrier(VkCommandBuffer cmd) {
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &b, 0, nullptr, 0,
                         nullptr);
}

void dispatch_pixels(const VulkanContext& ctx, VkCommandBuffer cmd, const MarchPipeline& p, uint32_t width, uint32_t height,
                     uint32_t local_size) {
    if (width == 0 || height == 0 || local_size == 0)
        throw std::invalid_argument("dispatch_pixels: empty grid " + std::to_string(width) + "x" + std::to_string(height));
    if (p.bind_point == VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR) {
        if (uint64_t(width) * height > ctx.rt_properties.maxRayDispatchInvocationCount)
            throw std::invalid_argument("dispatch_pixels: " + std::to_string(width) + "x" + std::to_string(height) +
                                        " launches exceed the device's limit");
        vkCmdBindPipeline(cmd, p.bind_point, p.pipeline);
        vkCmdBindDescriptorSets(cmd, p.bind_point, p.layout, 0, 1, &p.set, 0, nullptr);
        ctx.fn.cmd_trace_rays(cmd, &p.raygen, &p.miss, &p.hit, &p.callable, width, height, 1);
        return;
    }
    uint32_t gx = (width + local_size - 1) / local_size, gy = (height + local_size - 1) / local_size;
    if (gx > ctx.limits.maxComputeWorkGroupCount[0] || gy > ctx.limits.maxComputeWorkGroupCount[1])
        throw std::invalid_argument("dispatch_pixels: " + std::to_string(gx) + "x" + std::to_string(gy) +
                                    " workgroups exceed the device's limits");
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &p.set, 0, nullptr);
    vkCmdDispatch(cmd, gx, gy, 1);
}

}  // namespace sm
