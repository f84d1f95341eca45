// The Vulkan device the marcher runs on: plain structs and free functions.
#pragma once

#include "renderer/vk/device_choice.h"

#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace sm {

// A Vulkan call that failed, with the VkResult's name.
struct VulkanError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

[[noreturn]] void vk_fail(VkResult result, const char* call, const char* file, int line);

// On in every build: a failed call is never silently ignored.
#define VK_CHECK(call)                                                      \
    do {                                                                    \
        VkResult vk_check_result_ = (call);                                 \
        if (vk_check_result_ != VK_SUCCESS)                                 \
            ::sm::vk_fail(vk_check_result_, #call, __FILE__, __LINE__);     \
    } while (0)

// Extension entry points the loader does not export.
struct VulkanFunctions {
    PFN_vkCreateAccelerationStructureKHR create_acceleration_structure = nullptr;
    PFN_vkDestroyAccelerationStructureKHR destroy_acceleration_structure = nullptr;
    PFN_vkGetAccelerationStructureBuildSizesKHR get_build_sizes = nullptr;
    PFN_vkCmdBuildAccelerationStructuresKHR cmd_build_acceleration_structures = nullptr;
    PFN_vkGetAccelerationStructureDeviceAddressKHR get_acceleration_structure_address = nullptr;
    PFN_vkCreateRayTracingPipelinesKHR create_ray_tracing_pipelines = nullptr;
    PFN_vkGetRayTracingShaderGroupHandlesKHR get_shader_group_handles = nullptr;
    PFN_vkCmdTraceRaysKHR cmd_trace_rays = nullptr;
};

struct VulkanContext {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queue_family = 0;
    VkCommandPool command_pool = VK_NULL_HANDLE;
    std::string device_name;
    DeviceDescription description;  // as describe_devices gives it
    // Acceleration structures with ray queries, with ray-tracing pipelines (see create_context);
    // without either, fn holds none of their entry points.
    bool ray_query = false;
    bool ray_tracing_pipeline = false;
    VkPhysicalDeviceAccelerationStructurePropertiesKHR as_properties{};
    VkPhysicalDeviceRayTracingPipelinePropertiesKHR rt_properties{};
    VkPhysicalDeviceLimits limits{};
    VkPhysicalDeviceMemoryProperties memory_properties{};  // queried once: every buffer's memory type
    // What one buffer and all of them may take, bytes: the device's largest single allocation
    // (maintenance3) and its largest memory heap. Checked before a frame allocates anything.
    VkDeviceSize max_allocation = 0;
    VkDeviceSize largest_heap = 0;
    VulkanFunctions fn;
    bool validation = false;
    // Errors the validation layer reported; owned here so the callback can count them.
    std::unique_ptr<std::atomic<uint32_t>> validation_errors = std::make_unique<std::atomic<uint32_t>>(0);
};

// Every Vulkan device of this machine, described for choose_device (device_choice.h). To test
// the fallbacks on a device that has it all: SHELLMARCH_NO_RAY_QUERY=1 in the environment makes
// every device look as if it had no ray queries (as an A100 or H100 has none),
// SHELLMARCH_NO_RAY_TRACING=1 no ray tracing at all.
std::vector<DeviceDescription> describe_devices();
// One of them: `index` is its number in vkEnumeratePhysicalDevices' order.
DeviceDescription describe_device(VkPhysicalDevice device, uint32_t index);

// describe_devices' choice (choose_device) for a process that is node-local rank local_rank
// and asks for `wanted` (--device; "" for none).
DeviceDescription pick_device(int local_rank, const std::string& wanted);

// Creates an instance (with VK_LAYER_KHRONOS_validation when validation is set; an error if the
// layer is missing) and a device on vkEnumeratePhysicalDevices' device number device_index, with
// the ray tracing it has enabled.
VulkanContext create_context(bool validation, uint32_t device_index);
// vkCreateInstance, with a message a user can act on where there is no Vulkan driver.
void create_instance(const VkInstanceCreateInfo& info, VkInstance& instance);
void destroy_context(VulkanContext& ctx);

// Whether validation should be on: SHELLMARCH_VALIDATION=1 in the environment, and always in
// debug builds.
bool validation_requested();

// Validation for every instance we make (the renderer's, the viewer's window's). Throws
// VulkanError when VK_LAYER_KHRONOS_validation is missing; else the messenger that prints each
// validation error and counts it in *errors, to chain into VkInstanceCreateInfo (so that
// vkCreateInstance's own errors count too) and to create once the instance exists.
VkDebugUtilsMessengerCreateInfoEXT validation_messenger_info(std::atomic<uint32_t>* errors);
VkDebugUtilsMessengerEXT create_validation_messenger(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info);
void destroy_validation_messenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger);

// Records commands with record() into a one-time command buffer, submits it and waits.
void submit_and_wait(const VulkanContext& ctx, const std::function<void(VkCommandBuffer)>& record);

}  // namespace sm
