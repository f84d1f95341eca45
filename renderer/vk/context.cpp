#include "renderer/vk/context.h"

#include <vulkan/vulkan.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace sm {

void vk_fail(VkResult result, const char* call, const char* file, int line) {
    throw VulkanError(std::string(call) + " failed with " + vk::to_string(static_cast<vk::Result>(result)) + " (" +
                      file + ":" + std::to_string(line) + ")");
}

bool validation_requested() {
#ifndef NDEBUG
    return true;
#else
    const char* v = std::getenv("SHELLMARCH_VALIDATION");
    return v && std::strcmp(v, "0") != 0;
#endif
}

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL count_validation_errors(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                       VkDebugUtilsMessageTypeFlagsEXT, const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                       void* user) {
    if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
        std::fprintf(stderr, "shellmarch: Vulkan validation error: %s\n", data->pMessage);
        static_cast<std::atomic<uint32_t>*>(user)->fetch_add(1);
    }
    return VK_FALSE;
}

bool has_layer(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

const char* const accel_extensions[] = {VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME, VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME};

// What the device lacks for the marcher with the compute traversal, or "" when it has it all.
std::string missing_on(VkPhysicalDevice device) {
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    vkGetPhysicalDeviceFeatures2(device, &features);
    std::string missing;
    if (!v12.bufferDeviceAddress) missing += "bufferDeviceAddress ";
    if (!v12.scalarBlockLayout) missing += "scalarBlockLayout ";
    if (!features.features.shaderInt64) missing += "shaderInt64 ";  // records load as 64-bit words (march_device.h)
    return missing;
}

bool turned_off(const char* variable) {
    const char* value = std::getenv(variable);
    return value && std::string(value) == "1";
}

bool has_extension(const std::vector<VkExtensionProperties>& available, const char* want) {
    for (const auto& e : available)
        if (std::strcmp(e.extensionName, want) == 0) return true;
    return false;
}

// What of ray tracing the device has: acceleration structures with ray queries, with ray-tracing
// pipelines, or neither. SHELLMARCH_NO_RAY_QUERY=1 hides its ray queries (as on an A100, which has
// pipelines only), SHELLMARCH_NO_RAY_TRACING=1 all of it.
struct RayTracing {
    bool ray_query = false, pipeline = false;
};

RayTracing ray_tracing_of(VkPhysicalDevice device) {
    RayTracing rt;
    if (turned_off("SHELLMARCH_NO_RAY_TRACING")) return rt;
    uint32_t n = 0;
    vkEnumerateDeviceExtensionProperties(device, nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> available(n);
    vkEnumerateDeviceExtensionProperties(device, nullptr, &n, available.data());
    for (const char* want : accel_extensions)
        if (!has_extension(available, want)) return rt;
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rtp{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    VkPhysicalDeviceRayQueryFeaturesKHR rq{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR, &rtp};
    VkPhysicalDeviceAccelerationStructureFeaturesKHR as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR, &rq};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &as};
    vkGetPhysicalDeviceFeatures2(device, &features);
    if (!as.accelerationStructure) return rt;
    rt.ray_query = rq.rayQuery && has_extension(available, VK_KHR_RAY_QUERY_EXTENSION_NAME) && !turned_off("SHELLMARCH_NO_RAY_QUERY");
    rt.pipeline = rtp.rayTracingPipeline && has_extension(available, VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME);
    return rt;
}

template <class F>
F load(VkDevice device, const char* name) {
    auto f = reinterpret_cast<F>(vkGetDeviceProcAddr(device, name));
    if (!f) throw VulkanError(std::string("the device has no ") + name);
    return f;
}

}  // namespace

VkDebugUtilsMessengerCreateInfoEXT validation_messenger_info(std::atomic<uint32_t>* errors) {
    if (!has_layer("VK_LAYER_KHRONOS_validation"))
        throw VulkanError("validation was asked for but VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)");
    VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
    info.pfnUserCallback = count_validation_errors;
    info.pUserData = errors;
    return info;
}

VkDebugUtilsMessengerEXT create_validation_messenger(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw VulkanError("the validation layer has no vkCreateDebugUtilsMessengerEXT");
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VK_CHECK(create(instance, &info, nullptr, &messenger));
    return messenger;
}

void destroy_validation_messenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(instance, messenger, nullptr);
}

namespace {

DeviceKind kind_of(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return DeviceKind::Discrete;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return DeviceKind::Integrated;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return DeviceKind::Virtual;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return DeviceKind::Cpu;
        default: return DeviceKind::Other;
    }
}

bool has_compute_queue(VkPhysicalDevice device) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &n, families.data());
    return std::any_of(families.begin(), families.end(), [](const VkQueueFamilyProperties& f) { return f.queueFlags & VK_QUEUE_COMPUTE_BIT; });
}

}  // namespace

DeviceDescription describe_device(VkPhysicalDevice device, uint32_t index) {
    VkPhysicalDeviceIDProperties id{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &id};
    vkGetPhysicalDeviceProperties2(device, &props2);
    const VkPhysicalDeviceProperties& props = props2.properties;
    DeviceDescription d;
    std::copy(std::begin(id.deviceUUID), std::end(id.deviceUUID), d.uuid.begin());
    d.index = index;
    d.name = props.deviceName;
    d.kind = kind_of(props.deviceType);
    if (props.apiVersion < VK_API_VERSION_1_2) d.missing = "Vulkan 1.2 ";
    else d.missing = missing_on(device);
    if (!has_compute_queue(device)) d.missing += "a compute queue ";
    if (!d.missing.empty()) d.missing.pop_back();
    RayTracing rt = ray_tracing_of(device);
    d.ray_query = rt.ray_query;
    d.pipeline = rt.pipeline;
    VkPhysicalDeviceMemoryProperties memory;
    vkGetPhysicalDeviceMemoryProperties(device, &memory);
    for (uint32_t i = 0; i < memory.memoryHeapCount; ++i)
        if (memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) d.memory = std::max(d.memory, uint64_t(memory.memoryHeaps[i].size));
    return d;
}

namespace {

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
    uint32_t count = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
    std::vector<VkPhysicalDevice> devices(count);
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
    return devices;
}

}  // namespace

void create_instance(const VkInstanceCreateInfo& info, VkInstance& instance) {
    VkResult result = vkCreateInstance(&info, nullptr, &instance);
    if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw VulkanError("no Vulkan driver found (the loader found no ICD that supports Vulkan 1.2): install one, "
                          "or name its ICD file in VK_DRIVER_FILES");
    VK_CHECK(result);
}

std::vector<DeviceDescription> describe_devices() {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "shellmarch";
    app.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    VkInstance instance = VK_NULL_HANDLE;
    create_instance(ici, instance);
    std::vector<DeviceDescription> out;
    try {
        std::vector<VkPhysicalDevice> devices = physical_devices(instance);
        for (uint32_t i = 0; i < devices.size(); ++i) out.push_back(describe_device(devices[i], i));
    } catch (...) {
        vkDestroyInstance(instance, nullptr);
        throw;
    }
    vkDestroyInstance(instance, nullptr);
    return out;
}

DeviceDescription pick_device(int local_rank, const std::string& wanted) {
    std::vector<DeviceDescription> devices = describe_devices();
    return devices[choose_device(devices, local_rank, wanted)];
}

VulkanContext create_context(bool validation, uint32_t device_index) {
    VulkanContext ctx;
    ctx.validation = validation;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    VkDebugUtilsMessengerCreateInfoEXT messenger{};
    if (validation) messenger = validation_messenger_info(ctx.validation_errors.get());

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "shellmarch";
    app.apiVersion = VK_API_VERSION_1_2;
    const char* instance_extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    if (validation) {
        ici.pNext = &messenger;
        ici.enabledLayerCount = 1;
        ici.ppEnabledLayerNames = &layer;
        ici.enabledExtensionCount = 1;
        ici.ppEnabledExtensionNames = instance_extensions;
    }
    create_instance(ici, ctx.instance);
    if (validation) ctx.messenger = create_validation_messenger(ctx.instance, messenger);

    std::vector<VkPhysicalDevice> devices = physical_devices(ctx.instance);
    if (device_index >= devices.size()) {
        destroy_context(ctx);
        throw VulkanError("device " + std::to_string(device_index) + " is not there (" + std::to_string(devices.size()) + " devices)");
    }
    ctx.physical = devices[device_index];
    ctx.description = describe_device(ctx.physical, device_index);
    if (!ctx.description.missing.empty()) {
        destroy_context(ctx);
        throw VulkanError("device " + std::to_string(device_index) + " (" + ctx.description.name + ") cannot render: it lacks " +
                          ctx.description.missing);
    }
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(ctx.physical, &props);
    ctx.device_name = props.deviceName;
    ctx.limits = props.limits;
    ctx.ray_query = ctx.description.ray_query;
    ctx.ray_tracing_pipeline = ctx.description.pipeline;
    vkGetPhysicalDeviceMemoryProperties(ctx.physical, &ctx.memory_properties);
    for (uint32_t i = 0; i < ctx.memory_properties.memoryHeapCount; ++i)
        ctx.largest_heap = std::max(ctx.largest_heap, ctx.memory_properties.memoryHeaps[i].size);
    VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 limits2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &m3};
    vkGetPhysicalDeviceProperties2(ctx.physical, &limits2);
    ctx.max_allocation = m3.maxMemoryAllocationSize;
    const bool accel = ctx.ray_query || ctx.ray_tracing_pipeline;
    if (accel) {
        ctx.as_properties.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR;
        ctx.rt_properties.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR;
        ctx.as_properties.pNext = &ctx.rt_properties;
        VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &ctx.as_properties};
        vkGetPhysicalDeviceProperties2(ctx.physical, &props2);
        ctx.as_properties.pNext = nullptr;
        ctx.rt_properties.pNext = nullptr;
    }

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, families.data());
    ctx.queue_family = UINT32_MAX;
    for (uint32_t i = 0; i < nq; ++i)
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
            ctx.queue_family = i;
            break;
        }

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = ctx.queue_family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    // Only what the device has, and only what was chosen above, is enabled.
    std::vector<const char*> extensions;
    void* chain = nullptr;
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rtp{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    rtp.rayTracingPipeline = VK_TRUE;
    VkPhysicalDeviceRayQueryFeaturesKHR rq{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
    rq.rayQuery = VK_TRUE;
    VkPhysicalDeviceAccelerationStructureFeaturesKHR as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
    as.accelerationStructure = VK_TRUE;
    if (ctx.ray_tracing_pipeline) {
        rtp.pNext = chain;
        chain = &rtp;
        extensions.push_back(VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME);
    }
    if (ctx.ray_query) {
        rq.pNext = chain;
        chain = &rq;
        extensions.push_back(VK_KHR_RAY_QUERY_EXTENSION_NAME);
    }
    if (accel) {
        as.pNext = chain;
        chain = &as;
        extensions.insert(extensions.end(), std::begin(accel_extensions), std::end(accel_extensions));
    }
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, chain};
    v12.bufferDeviceAddress = VK_TRUE;
    v12.scalarBlockLayout = VK_TRUE;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    features.features.shaderInt64 = VK_TRUE;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = uint32_t(extensions.size());
    dci.ppEnabledExtensionNames = extensions.data();
    VK_CHECK(vkCreateDevice(ctx.physical, &dci, nullptr, &ctx.device));
    vkGetDeviceQueue(ctx.device, ctx.queue_family, 0, &ctx.queue);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.queueFamilyIndex = ctx.queue_family;
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    VK_CHECK(vkCreateCommandPool(ctx.device, &pci, nullptr, &ctx.command_pool));

    if (ctx.ray_tracing_pipeline) {
        ctx.fn.create_ray_tracing_pipelines = load<PFN_vkCreateRayTracingPipelinesKHR>(ctx.device, "vkCreateRayTracingPipelinesKHR");
        ctx.fn.get_shader_group_handles =
            load<PFN_vkGetRayTracingShaderGroupHandlesKHR>(ctx.device, "vkGetRayTracingShaderGroupHandlesKHR");
        ctx.fn.cmd_trace_rays = load<PFN_vkCmdTraceRaysKHR>(ctx.device, "vkCmdTraceRaysKHR");
    }
    if (accel) {
        ctx.fn.create_acceleration_structure = load<PFN_vkCreateAccelerationStructureKHR>(ctx.device, "vkCreateAccelerationStructureKHR");
        ctx.fn.destroy_acceleration_structure =
            load<PFN_vkDestroyAccelerationStructureKHR>(ctx.device, "vkDestroyAccelerationStructureKHR");
        ctx.fn.get_build_sizes = load<PFN_vkGetAccelerationStructureBuildSizesKHR>(ctx.device, "vkGetAccelerationStructureBuildSizesKHR");
        ctx.fn.cmd_build_acceleration_structures =
            load<PFN_vkCmdBuildAccelerationStructuresKHR>(ctx.device, "vkCmdBuildAccelerationStructuresKHR");
        ctx.fn.get_acceleration_structure_address =
            load<PFN_vkGetAccelerationStructureDeviceAddressKHR>(ctx.device, "vkGetAccelerationStructureDeviceAddressKHR");
    }
    return ctx;
}

void destroy_context(VulkanContext& ctx) {
    if (ctx.command_pool) vkDestroyCommandPool(ctx.device, ctx.command_pool, nullptr);
    if (ctx.device) vkDestroyDevice(ctx.device, nullptr);
    if (ctx.messenger) destroy_validation_messenger(ctx.instance, ctx.messenger);
    if (ctx.instance) vkDestroyInstance(ctx.instance, nullptr);
    ctx.command_pool = VK_NULL_HANDLE;
    ctx.device = VK_NULL_HANDLE;
    ctx.messenger = VK_NULL_HANDLE;
    ctx.instance = VK_NULL_HANDLE;
}

void submit_and_wait(const VulkanContext& ctx, const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = ctx.command_pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &cmd));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    record(cmd);
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    VK_CHECK(vkCreateFence(ctx.device, &fi, nullptr, &fence));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VK_CHECK(vkQueueSubmit(ctx.queue, 1, &si, fence));
    VkResult waited = vkWaitForFences(ctx.device, 1, &fence, VK_TRUE, UINT64_MAX);
    vkDestroyFence(ctx.device, fence, nullptr);
    vkFreeCommandBuffers(ctx.device, ctx.command_pool, 1, &cmd);
    VK_CHECK(waited);
}

}  // namespace sm
