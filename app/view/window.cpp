#include "app/view/window.h"

#include "renderer/vk/buffer.h"
#include "renderer/vk/context.h"

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace sm {

namespace {

// GLFW's error callback takes no user pointer, so its last message has to live here.
std::string glfw_error;

void on_glfw_error(int, const char* description) { glfw_error = description; }

// Why glfwInit failed: no display named, or the named one does not answer.
std::string no_display() {
    const char* display = std::getenv("DISPLAY");
    std::string why = display && *display ? "cannot open display '" + std::string(display) + "' (" + glfw_error + ")"
                                          : "no display (DISPLAY is not set)";
    return why + ": view needs a window; use shellmarch render for frames on disk";
}

// ImGui's backend reports through a plain function pointer: a failure ends the viewer as any
// other Vulkan failure does.
void on_imgui_vk_result(VkResult result) {
    if (result != VK_SUCCESS) vk_fail(result, "a Vulkan call in ImGui's backend", __FILE__, __LINE__);
}

bool device_has_swapchain(VkPhysicalDevice device) {
    uint32_t n = 0;
    VK_CHECK(vkEnumerateDeviceExtensionProperties(device, nullptr, &n, nullptr));
    std::vector<VkExtensionProperties> extensions(n);
    VK_CHECK(vkEnumerateDeviceExtensionProperties(device, nullptr, &n, extensions.data()));
    return std::any_of(extensions.begin(), extensions.end(),
                       [](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, VK_KHR_SWAPCHAIN_EXTENSION_NAME) == 0; });
}

// A queue family of device that draws and presents to surface, or UINT32_MAX.
uint32_t present_family(VkPhysicalDevice device, VkSurfaceKHR surface) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &n, families.data());
    for (uint32_t i = 0; i < n; ++i) {
        VkBool32 presents = VK_FALSE;
        VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(device, i, surface, &presents));
        if ((families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && presents) return i;
    }
    return UINT32_MAX;
}

void allocate(const ViewerWindow& w, const VkMemoryRequirements& req, VkMemoryPropertyFlags want, VkDeviceMemory& memory) {
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = memory_type(w.memory_properties, w.device_name, req.memoryTypeBits, want);
    VK_CHECK(vkAllocateMemory(w.device, &mai, nullptr, &memory));
}

// Fills b as it goes, so that what a failure leaves is still destroyed with the window.
void make_host_buffer(const ViewerWindow& w, HostBuffer& b, VkDeviceSize bytes, VkBufferUsageFlags usage) {
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = bytes;
    bci.usage = usage;
    VK_CHECK(vkCreateBuffer(w.device, &bci, nullptr, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(w.device, b.buffer, &req);
    allocate(w, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, b.memory);
    VK_CHECK(vkBindBufferMemory(w.device, b.buffer, b.memory, 0));
    void* mapped = nullptr;
    VK_CHECK(vkMapMemory(w.device, b.memory, 0, VK_WHOLE_SIZE, 0, &mapped));
    b.mapped = static_cast<uint8_t*>(mapped);
}

void destroy_host_buffer(const ViewerWindow& w, HostBuffer& b) {
    if (b.buffer) vkDestroyBuffer(w.device, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(w.device, b.memory, nullptr);  // unmaps it
    b = HostBuffer{};
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage,
                   VkAccessFlags src_access, VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

// Prefers 8-bit UNORM, where the display image's bytes reach the screen unchanged.
VkSurfaceFormatKHR pick_surface_format(VkPhysicalDevice physical, VkSurfaceKHR surface) {
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, formats.data()));
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
        for (const auto& f : formats)
            if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
    throw VulkanError("the window's surface offers no 8-bit RGBA or BGRA format");
}

void destroy_swapchain_images(ViewerWindow& w) {
    for (VkFramebuffer f : w.framebuffers) vkDestroyFramebuffer(w.device, f, nullptr);
    for (VkImageView v : w.views) vkDestroyImageView(w.device, v, nullptr);
    for (VkSemaphore s : w.render_finished) vkDestroySemaphore(w.device, s, nullptr);
    w.framebuffers.clear();
    w.views.clear();
    w.render_finished.clear();
    w.images.clear();
}

// (Re)makes the swapchain for the framebuffer's current size; while the surface has no area (the
// window is minimised) it keeps the old one and leaves the rebuild pending.
void make_swapchain(ViewerWindow& w) {
    int fb_width = 0, fb_height = 0;
    glfwGetFramebufferSize(w.window, &fb_width, &fb_height);
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(w.physical, w.surface, &caps));
    VkExtent2D extent = caps.currentExtent;
    if (extent.width == UINT32_MAX) {  // the surface takes its size from the swapchain
        extent.width = std::clamp(uint32_t(fb_width), caps.minImageExtent.width, caps.maxImageExtent.width);
        extent.height = std::clamp(uint32_t(fb_height), caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    if (extent.width == 0 || extent.height == 0) {
        w.rebuild = true;
        return;
    }

    const VkImageUsageFlags needed = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    if ((caps.supportedUsageFlags & needed) != needed)
        throw VulkanError("the window's swapchain images cannot be both colour attachments and transfer destinations");
    w.capture_supported = caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    w.min_image_count = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;

    VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    sci.surface = w.surface;
    sci.minImageCount = w.min_image_count;
    sci.imageFormat = w.surface_format.format;
    sci.imageColorSpace = w.surface_format.colorSpace;
    sci.imageExtent = extent;
    sci.imageArrayLayers = 1;
    sci.imageUsage = needed | (w.capture_supported ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                             ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                             : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    // FIFO waits for the display, so the viewer never draws frames nobody sees (on lavapipe each
    // one costs CPU the renderer could use); every implementation has it.
    sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    // Unclipped, so that a capture is whole even where another window covers this one.
    sci.clipped = VK_FALSE;
    sci.oldSwapchain = w.swapchain;

    VK_CHECK(vkDeviceWaitIdle(w.device));
    destroy_swapchain_images(w);
    VkSwapchainKHR made = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSwapchainKHR(w.device, &sci, nullptr, &made));
    if (w.swapchain) vkDestroySwapchainKHR(w.device, w.swapchain, nullptr);
    w.swapchain = made;
    w.extent = extent;
    w.built_for = {fb_width, fb_height};

    uint32_t n = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(w.device, w.swapchain, &n, nullptr));
    w.images.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(w.device, w.swapchain, &n, w.images.data()));
    for (VkImage image : w.images) {
        VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vci.image = image;
        vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vci.format = w.surface_format.format;
        vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        w.views.push_back(VK_NULL_HANDLE);
        VK_CHECK(vkCreateImageView(w.device, &vci, nullptr, &w.views.back()));
        VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fci.renderPass = w.render_pass;
        fci.attachmentCount = 1;
        fci.pAttachments = &w.views.back();
        fci.width = extent.width;
        fci.height = extent.height;
        fci.layers = 1;
        w.framebuffers.push_back(VK_NULL_HANDLE);
        VK_CHECK(vkCreateFramebuffer(w.device, &fci, nullptr, &w.framebuffers.back()));
        VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        w.render_finished.push_back(VK_NULL_HANDLE);
        VK_CHECK(vkCreateSemaphore(w.device, &sem, nullptr, &w.render_finished.back()));
    }
    if (w.imgui_vulkan) ImGui_ImplVulkan_SetMinImageCount(std::max(2u, w.min_image_count));
    w.rebuild = false;
}

// The UI pass draws over what the blit or clear left, then hands the image to presentation (or,
// for a capture, to a copy: hence the transfer stage in the second dependency).
void make_render_pass(ViewerWindow& w) {
    VkAttachmentDescription colour{};
    colour.format = w.surface_format.format;
    colour.samples = VK_SAMPLE_COUNT_1_BIT;
    colour.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    colour.initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    colour.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    VkSubpassDependency deps[2]{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[0].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rci.attachmentCount = 1;
    rci.pAttachments = &colour;
    rci.subpassCount = 1;
    rci.pSubpasses = &subpass;
    rci.dependencyCount = 2;
    rci.pDependencies = deps;
    VK_CHECK(vkCreateRenderPass(w.device, &rci, nullptr, &w.render_pass));
}

void make_instance(ViewerWindow& w, bool validation) {
    const char* layer = "VK_LAYER_KHRONOS_validation";
    // Also chained into the instance's creation, so that errors in vkCreateInstance and
    // vkDestroyInstance are counted too.
    VkDebugUtilsMessengerCreateInfoEXT messenger{};
    if (validation) messenger = validation_messenger_info(&w.validation_errors);
    uint32_t glfw_count = 0;
    const char** glfw_extensions = glfwGetRequiredInstanceExtensions(&glfw_count);
    if (!glfw_extensions) throw VulkanError("GLFW cannot make Vulkan surfaces here: " + glfw_error);
    std::vector<const char*> extensions(glfw_extensions, glfw_extensions + glfw_count);
    if (validation) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "shellmarch view";
    app.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    ici.enabledExtensionCount = uint32_t(extensions.size());
    ici.ppEnabledExtensionNames = extensions.data();
    if (validation) {
        ici.pNext = &messenger;
        ici.enabledLayerCount = 1;
        ici.ppEnabledLayerNames = &layer;
    }
    create_instance(ici, w.instance);
    if (validation) w.messenger = create_validation_messenger(w.instance, messenger);
}

// The renderer's own device where it can present (`renders_on`, null on a rank that renders
// nothing), else the best kind that can: a GPU before a CPU implementation such as lavapipe.
void pick_device(ViewerWindow& w, const DeviceDescription* renders_on) {
    uint32_t count = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(w.instance, &count, nullptr));
    std::vector<VkPhysicalDevice> devices(count);
    VK_CHECK(vkEnumeratePhysicalDevices(w.instance, &count, devices.data()));
    std::string rejected;
    DeviceKind best = DeviceKind::Cpu;
    bool same = false;
    for (uint32_t i = 0; i < count; ++i) {
        DeviceDescription d = describe_device(devices[i], i);
        uint32_t family = device_has_swapchain(devices[i]) ? present_family(devices[i], w.surface) : UINT32_MAX;
        if (family == UINT32_MAX) {
            rejected += std::string(rejected.empty() ? "" : "; ") + d.name + " cannot draw to the window";
            continue;
        }
        const bool renderer = renders_on && d.uuid == renders_on->uuid;
        if (same || (w.physical && !renderer && d.kind >= best)) continue;
        same = renderer;
        best = d.kind;
        w.physical = devices[i];
        w.device_name = d.name;
        w.queue_family = family;
    }
    if (!w.physical)
        throw VulkanError("no Vulkan device can present to the window: " + (devices.empty() ? "no Vulkan device at all" : rejected));
    vkGetPhysicalDeviceMemoryProperties(w.physical, &w.memory_properties);

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = w.queue_family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    const char* extension = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = 1;
    dci.ppEnabledExtensionNames = &extension;
    VK_CHECK(vkCreateDevice(w.physical, &dci, nullptr, &w.device));
    vkGetDeviceQueue(w.device, w.queue_family, 0, &w.queue);
}

// Chooses how the display image reaches the swapchain image, from the formats' features.
void pick_display_path(ViewerWindow& w) {
    w.surface_format = pick_surface_format(w.physical, w.surface);
    const VkFormat f = w.surface_format.format;
    w.bgra = f == VK_FORMAT_B8G8R8A8_UNORM || f == VK_FORMAT_B8G8R8A8_SRGB;
    const bool srgb = f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_R8G8B8A8_SRGB;
    w.display_format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    VkFormatProperties src, dst;
    vkGetPhysicalDeviceFormatProperties(w.physical, w.display_format, &src);
    vkGetPhysicalDeviceFormatProperties(w.physical, f, &dst);
    const VkFormatFeatureFlags src_needs = VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    w.blit = (src.optimalTilingFeatures & src_needs) == src_needs && (dst.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT);
}

void make_frames(ViewerWindow& w) {
    for (InFlightFrame& f : w.frames) {
        VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
        pci.queueFamilyIndex = w.queue_family;
        VK_CHECK(vkCreateCommandPool(w.device, &pci, nullptr, &f.pool));
        VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        ai.commandPool = f.pool;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 1;
        VK_CHECK(vkAllocateCommandBuffers(w.device, &ai, &f.cmd));
        VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;  // the first wait on it returns at once
        VK_CHECK(vkCreateFence(w.device, &fci, nullptr, &f.done));
        VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VK_CHECK(vkCreateSemaphore(w.device, &sci, nullptr, &f.acquired));
    }
}

void init_imgui(ViewerWindow& w) {
    // ImGui 1.86 needs one combined image sampler, for the font atlas, and never frees it.
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.maxSets = 1;
    dpi.poolSizeCount = 1;
    dpi.pPoolSizes = &size;
    VK_CHECK(vkCreateDescriptorPool(w.device, &dpi, nullptr, &w.imgui_pool));

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    w.imgui_context = true;
    // No imgui.ini in whatever directory the viewer was started from.
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    if (!ImGui_ImplGlfw_InitForVulkan(w.window, true)) throw std::runtime_error("ImGui's GLFW backend did not start");
    w.imgui_glfw = true;

    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = w.instance;
    info.PhysicalDevice = w.physical;
    info.Device = w.device;
    info.QueueFamily = w.queue_family;
    info.Queue = w.queue;
    info.DescriptorPool = w.imgui_pool;
    info.MinImageCount = std::max(2u, w.min_image_count);
    // ImGui cycles this many vertex buffers, one per frame drawn; with at least as many as there
    // are frames in flight, the fence of the frame being reused covers the one it rewrites.
    info.ImageCount = std::max(uint32_t(w.images.size()), std::max(info.MinImageCount, uint32_t(w.frames.size())));
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = on_imgui_vk_result;
    if (!ImGui_ImplVulkan_Init(&info, w.render_pass)) throw std::runtime_error("ImGui's Vulkan backend did not start");
    w.imgui_vulkan = true;

    VkCommandBuffer cmd = w.frames[0].cmd;
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    if (!ImGui_ImplVulkan_CreateFontsTexture(cmd)) throw std::runtime_error("ImGui could not make its font texture");
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VK_CHECK(vkQueueSubmit(w.queue, 1, &si, VK_NULL_HANDLE));
    VK_CHECK(vkQueueWaitIdle(w.queue));
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

void destroy_display(ViewerWindow& w) {
    for (InFlightFrame& f : w.frames) destroy_host_buffer(w, f.staging);
    if (w.display) vkDestroyImage(w.device, w.display, nullptr);
    if (w.display_memory) vkFreeMemory(w.device, w.display_memory, nullptr);
    w.display = VK_NULL_HANDLE;
    w.display_memory = VK_NULL_HANDLE;
    w.display_width = w.display_height = 0;
    w.upload_pending = false;
}

void make_display(ViewerWindow& w, uint32_t width, uint32_t height) {
    VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ici.imageType = VK_IMAGE_TYPE_2D;
    ici.format = w.display_format;
    ici.extent = {width, height, 1};
    ici.mipLevels = 1;
    ici.arrayLayers = 1;
    ici.samples = VK_SAMPLE_COUNT_1_BIT;
    ici.tiling = VK_IMAGE_TILING_OPTIMAL;
    ici.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VK_CHECK(vkCreateImage(w.device, &ici, nullptr, &w.display));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(w.device, w.display, &req);
    allocate(w, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, w.display_memory);
    VK_CHECK(vkBindImageMemory(w.device, w.display, w.display_memory, 0));
    for (InFlightFrame& f : w.frames) make_host_buffer(w, f.staging, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    w.display_width = width;
    w.display_height = height;
}

// Records the upload of a new display image and its way onto the swapchain image, which is left
// in TRANSFER_DST_OPTIMAL for the UI pass.
void record_display(ViewerWindow& w, VkCommandBuffer cmd, VkImage target, const VkClearColorValue& background) {
    if (w.display && w.upload_pending) {
        // UNDEFINED: the whole image is rewritten; the barrier also keeps the copy behind the
        // previous frame's blit out of it.
        image_barrier(cmd, w.display, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {w.display_width, w.display_height, 1};
        vkCmdCopyBufferToImage(cmd, w.frames[w.frame].staging.buffer, w.display, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        image_barrier(cmd, w.display, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        w.upload_pending = false;
    }
    // The swapchain image's last contents are never needed: UNDEFINED. Its source stage is the
    // one the acquire semaphore's wait blocks, so the transition waits for the acquire.
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    const uint32_t left = std::min(w.display_left, w.extent.width - 1);
    const bool covers = w.display && left == 0 && (w.blit || (w.display_width >= w.extent.width && w.display_height >= w.extent.height));
    if (!covers) {
        VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &background, 1, &all);
        if (w.display)
            image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    }
    if (!w.display) return;
    const VkImageSubresourceLayers layer{VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    if (w.blit) {
        VkImageBlit blit{};
        blit.srcSubresource = layer;
        blit.srcOffsets[1] = {int32_t(w.display_width), int32_t(w.display_height), 1};
        blit.dstSubresource = layer;
        blit.dstOffsets[0] = {int32_t(left), 0, 0};
        blit.dstOffsets[1] = {int32_t(w.extent.width), int32_t(w.extent.height), 1};
        vkCmdBlitImage(cmd, w.display, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                       VK_FILTER_LINEAR);
    } else {
        VkImageCopy copy{};
        copy.srcSubresource = layer;
        copy.dstSubresource = layer;
        copy.dstOffset = {int32_t(left), 0, 0};
        copy.extent = {std::min(w.display_width, w.extent.width - left), std::min(w.display_height, w.extent.height), 1};
        vkCmdCopyImage(cmd, w.display, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    }
}

// Copies the drawn image into buffer, and leaves it ready for presentation again.
void record_capture(ViewerWindow& w, VkCommandBuffer cmd, VkImage target, const HostBuffer& buffer) {
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {w.extent.width, w.extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer.buffer, 1, &region);
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
}

// Writes n pixels from src to dst, swapping R and B when swap is set.
void copy_pixels(uint8_t* dst, const uint8_t* src, size_t n, bool swap) {
    if (!swap) {
        std::memcpy(dst, src, n * 4);
        return;
    }
    for (size_t i = 0; i < n; ++i) {
        dst[4 * i + 0] = src[4 * i + 2];
        dst[4 * i + 1] = src[4 * i + 1];
        dst[4 * i + 2] = src[4 * i + 0];
        dst[4 * i + 3] = src[4 * i + 3];
    }
}

}  // namespace

std::string display_problem() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) return no_display();
    glfwTerminate();
    return "";
}

std::unique_ptr<ViewerWindow> open_window(const std::string& title, int width, int height, bool validation,
                                          const DeviceDescription* renders_on) {
    auto w = std::make_unique<ViewerWindow>();
    try {
        glfwSetErrorCallback(on_glfw_error);
        if (!glfwInit()) throw std::runtime_error(no_display());
        w->glfw_initialised = true;
        if (!glfwVulkanSupported()) throw std::runtime_error("GLFW finds no Vulkan loader with surface support: " + glfw_error);
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
        w->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
        if (!w->window) throw std::runtime_error("cannot open a window: " + glfw_error);

        make_instance(*w, validation);
        VK_CHECK(glfwCreateWindowSurface(w->instance, w->window, nullptr, &w->surface));
        pick_device(*w, renders_on);
        pick_display_path(*w);
        make_render_pass(*w);
        make_frames(*w);
        make_swapchain(*w);
        init_imgui(*w);
    } catch (...) {
        close_window(w);
        throw;
    }
    return w;
}

bool window_should_close(const ViewerWindow& w) { return glfwWindowShouldClose(w.window); }

void begin_frame(ViewerWindow& w) {
    glfwPollEvents();
    glm::ivec2 size = framebuffer_size(w);
    while ((size.x == 0 || size.y == 0) && !glfwWindowShouldClose(w.window)) {
        glfwWaitEvents();
        size = framebuffer_size(w);
    }
    if (size.x > 0 && size.y > 0 && (w.rebuild || size != w.built_for)) make_swapchain(w);
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void set_display_image(ViewerWindow& w, const uint8_t* rgba8, uint32_t width, uint32_t height) {
    if (width == 0 || height == 0) throw std::invalid_argument("set_display_image: the image is empty");
    if (width != w.display_width || height != w.display_height) {
        VK_CHECK(vkDeviceWaitIdle(w.device));  // the old image may still be blitted from
        destroy_display(w);
        make_display(w, width, height);
    }
    InFlightFrame& f = w.frames[w.frame];
    VK_CHECK(vkWaitForFences(w.device, 1, &f.done, VK_TRUE, UINT64_MAX));  // its last upload read this staging buffer
    // A copy cannot reorder channels, so without a blit the bytes go in the swapchain's order.
    copy_pixels(f.staging.mapped, rgba8, size_t(width) * height, !w.blit && w.bgra);
    w.upload_pending = true;
}

void end_frame(ViewerWindow& w, float background_r, float background_g, float background_b) {
    ImGui::Render();
    ImDrawData* draw_data = ImGui::GetDrawData();
    if (w.rebuild || !w.swapchain || draw_data->DisplaySize.x <= 0.0f || draw_data->DisplaySize.y <= 0.0f) return;

    InFlightFrame& f = w.frames[w.frame];
    VK_CHECK(vkWaitForFences(w.device, 1, &f.done, VK_TRUE, UINT64_MAX));
    uint32_t index = 0;
    VkResult acquired = vkAcquireNextImageKHR(w.device, w.swapchain, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &index);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
        w.rebuild = true;
        return;
    }
    // Suboptimal still acquires the image and signals the semaphore: draw and present it, then rebuild.
    if (acquired == VK_SUBOPTIMAL_KHR)
        w.rebuild = true;
    else
        VK_CHECK(acquired);
    VK_CHECK(vkResetFences(w.device, 1, &f.done));
    VK_CHECK(vkResetCommandPool(w.device, f.pool, 0));

    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(f.cmd, &bi));
    VkClearColorValue background{{background_r, background_g, background_b, 1.0f}};
    record_display(w, f.cmd, w.images[index], background);
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = w.render_pass;
    rbi.framebuffer = w.framebuffers[index];
    rbi.renderArea.extent = w.extent;
    vkCmdBeginRenderPass(f.cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(draw_data, f.cmd);
    vkCmdEndRenderPass(f.cmd);
    // Recorded only once an image is acquired, so a request skipped frames (minimised, out of
    // date) wait for the next frame that is drawn.
    if (w.capture_requested) {
        make_host_buffer(w, w.capture_buffer, VkDeviceSize(w.extent.width) * w.extent.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        record_capture(w, f.cmd, w.images[index], w.capture_buffer);
    }
    VK_CHECK(vkEndCommandBuffer(f.cmd));

    VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;  // the first write is the clear or blit
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &f.acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &f.cmd;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &w.render_finished[index];
    VK_CHECK(vkQueueSubmit(w.queue, 1, &si, f.done));
    w.frame = (w.frame + 1) % uint32_t(w.frames.size());

    if (w.capture_buffer.buffer) {
        VK_CHECK(vkWaitForFences(w.device, 1, &f.done, VK_TRUE, UINT64_MAX));
        CapturedFrame c;
        c.width = w.extent.width;
        c.height = w.extent.height;
        c.rgba8.resize(size_t(c.width) * c.height * 4);
        copy_pixels(c.rgba8.data(), w.capture_buffer.mapped, size_t(c.width) * c.height, w.bgra);
        for (size_t i = 3; i < c.rgba8.size(); i += 4) c.rgba8[i] = 255;
        w.capture = std::move(c);
        w.capture_requested = false;
        destroy_host_buffer(w, w.capture_buffer);  // a screenshot is rare: no buffer kept for it
    }

    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &w.render_finished[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &w.swapchain;
    pi.pImageIndices = &index;
    VkResult presented = vkQueuePresentKHR(w.queue, &pi);
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR)
        w.rebuild = true;
    else
        VK_CHECK(presented);
}

void request_capture(ViewerWindow& w) {
    if (!w.capture_supported) throw std::runtime_error("the window's images cannot be read back for a screenshot on this device");
    w.capture_requested = true;
}

std::optional<CapturedFrame> take_capture(ViewerWindow& w) {
    std::optional<CapturedFrame> c = std::move(w.capture);
    w.capture.reset();
    return c;
}

glm::ivec2 framebuffer_size(const ViewerWindow& w) {
    glm::ivec2 size{0, 0};
    glfwGetFramebufferSize(w.window, &size.x, &size.y);
    return size;
}

GLFWwindow* glfw_window(ViewerWindow& w) { return w.window; }

uint32_t validation_errors(const ViewerWindow& w) { return w.validation_errors.load(); }

uint32_t close_window(std::unique_ptr<ViewerWindow>& owned) {
    if (!owned) return 0;
    ViewerWindow& w = *owned;
    if (w.device) vkDeviceWaitIdle(w.device);  // not checked: a lost device must still be torn down
    if (w.imgui_vulkan) ImGui_ImplVulkan_Shutdown();
    if (w.imgui_glfw) ImGui_ImplGlfw_Shutdown();
    if (w.imgui_context) ImGui::DestroyContext();
    if (w.device) {
        destroy_host_buffer(w, w.capture_buffer);
        destroy_display(w);
        for (InFlightFrame& f : w.frames) {
            if (f.acquired) vkDestroySemaphore(w.device, f.acquired, nullptr);
            if (f.done) vkDestroyFence(w.device, f.done, nullptr);
            if (f.pool) vkDestroyCommandPool(w.device, f.pool, nullptr);  // frees f.cmd
        }
        destroy_swapchain_images(w);
        if (w.swapchain) vkDestroySwapchainKHR(w.device, w.swapchain, nullptr);
        if (w.render_pass) vkDestroyRenderPass(w.device, w.render_pass, nullptr);
        if (w.imgui_pool) vkDestroyDescriptorPool(w.device, w.imgui_pool, nullptr);
        vkDestroyDevice(w.device, nullptr);
    }
    if (w.surface) vkDestroySurfaceKHR(w.instance, w.surface, nullptr);
    if (w.messenger) destroy_validation_messenger(w.instance, w.messenger);
    if (w.instance) vkDestroyInstance(w.instance, nullptr);
    if (w.window) glfwDestroyWindow(w.window);
    if (w.glfw_initialised) glfwTerminate();
    uint32_t errors = w.validation_errors.load();
    owned.reset();
    return errors;
}

}  // namespace sm
