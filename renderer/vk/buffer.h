// Buffers the marcher reads and writes. All of them are host-visible and coherent: lavapipe has
// one memory, and frames are read back whole; a discrete GPU would want device-local copies.
#pragma once

#include "renderer/vk/context.h"

namespace sm {

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;     // bytes
    void* mapped = nullptr;    // host view of the whole buffer, owned by memory
    VkDeviceAddress address = 0;
};

// The first memory type of mem among `allowed` (VkMemoryRequirements::memoryTypeBits) with every
// one of the `want` properties; throws VulkanError naming the device when there is none.
uint32_t memory_type(const VkPhysicalDeviceMemoryProperties& mem, const std::string& device, uint32_t allowed,
                     VkMemoryPropertyFlags want);

// Throws VulkanError, with what to do about it, when `what` needs a buffer of `largest` bytes
// that the device cannot allocate at once, or `total` bytes in all that exceed its largest heap.
void check_device_fits(const VulkanContext& ctx, VkDeviceSize largest, VkDeviceSize total, const std::string& what);

// A buffer of size bytes (at least 4), filled with data when given, else zeroed.
Buffer create_buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, const void* data = nullptr);
void destroy_buffer(const VulkanContext& ctx, Buffer& b);

// Makes b hold at least `bytes`: recreated (contents lost) only when it is smaller, then with
// half again as much room, so that frames whose lists grow a little do not reallocate each time.
void reserve(const VulkanContext& ctx, Buffer& b, VkDeviceSize bytes, VkBufferUsageFlags usage);

}  // namespace sm
