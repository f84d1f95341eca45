#include "renderer/vk/buffer.h"

#include <algorithm>
#include <cstring>

namespace sm {

uint32_t memory_type(const VkPhysicalDeviceMemoryProperties& mem, const std::string& device, uint32_t allowed, VkMemoryPropertyFlags want) {
    for (uint32_t i = 0; i < mem.memoryTypeCount; ++i)
        if ((allowed & (1u << i)) && (mem.memoryTypes[i].propertyFlags & want) == want) return i;
    throw VulkanError("no memory with properties " + std::to_string(want) + " on " + device);
}

namespace {

std::string mib(VkDeviceSize bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

// Most often it is a frame's fragment lists that do not fit.
[[noreturn]] void out_of_memory(const std::string& why) {
    throw VulkanError(why + "; a smaller --size, or --fragments two-pass (which stores only the fragments a frame has), needs less");
}

}  // namespace

void check_device_fits(const VulkanContext& ctx, VkDeviceSize largest, VkDeviceSize total, const std::string& what) {
    if (largest > ctx.max_allocation)
        out_of_memory(what + " needs a buffer of " + mib(largest) + ", more than " + ctx.device_name + " allocates at once (" +
              mib(ctx.max_allocation) + ")");
    if (total > ctx.largest_heap)
        out_of_memory(what + " needs " + mib(total) + " of device memory, more than " + ctx.device_name + "'s largest memory heap (" +
              mib(ctx.largest_heap) + ")");
}

Buffer create_buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, const void* data) {
    Buffer b;
    b.size = std::max<VkDeviceSize>(size, 4);
    const VkPhysicalDeviceMemoryProperties& mp = ctx.memory_properties;
    check_device_fits(ctx, b.size, b.size, "a device buffer");
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = b.size;
    bci.usage = usage | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
    bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(vkCreateBuffer(ctx.device, &bci, nullptr, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
    const uint32_t type =
        memory_type(mp, ctx.device_name, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
    flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, &flags};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = type;
    VkResult allocated = vkAllocateMemory(ctx.device, &mai, nullptr, &b.memory);
    if (allocated == VK_ERROR_OUT_OF_DEVICE_MEMORY || allocated == VK_ERROR_OUT_OF_HOST_MEMORY) {
        vkDestroyBuffer(ctx.device, b.buffer, nullptr);
        out_of_memory("a device buffer of " + mib(req.size) + ": " + ctx.device_name + " is out of memory");
    }
    VK_CHECK(allocated);
    VK_CHECK(vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0));
    VK_CHECK(vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
    if (data) std::memcpy(b.mapped, data, size);
    else std::memset(b.mapped, 0, b.size);
    VkBufferDeviceAddressInfo ai{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
    ai.buffer = b.buffer;
    b.address = vkGetBufferDeviceAddress(ctx.device, &ai);
    return b;
}

void destroy_buffer(const VulkanContext& ctx, Buffer& b) {
    if (b.buffer) vkDestroyBuffer(ctx.device, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(ctx.device, b.memory, nullptr);
    b = Buffer{};
}

void reserve(const VulkanContext& ctx, Buffer& b, VkDeviceSize bytes, VkBufferUsageFlags usage) {
    if (b.buffer && b.size >= bytes) return;
    VkDeviceSize grown = b.buffer ? std::max(bytes, b.size + b.size / 2) : bytes;
    destroy_buffer(ctx, b);
    b = create_buffer(ctx, grown, usage);
}

}  // namespace sm
