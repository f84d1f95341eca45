// The viewer's window: GLFW, a Vulkan swapchain and Dear ImGui drawn over the rendered image.
// Its instance and device are its own, apart from the renderer's VulkanContext (which runs on
// another thread). Dear ImGui's backends keep global state, so there is one window at a time,
// used from the thread that opened it.
#pragma once

#include "renderer/vk/device_choice.h"

#include <vulkan/vulkan.h>

#include <glm/vec2.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;

namespace sm {

// A host-visible, coherent buffer, mapped for its whole life.
struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    uint8_t* mapped = nullptr;
};

// What one frame in flight owns; reused once its fence says the GPU is done with it.
struct InFlightFrame {
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence done = VK_NULL_HANDLE;           // signalled when the frame's commands have run
    VkSemaphore acquired = VK_NULL_HANDLE;   // the swapchain image may be written
    // The display image's pixels when set_display_image was called while this frame was current;
    // one per frame so that setting an image never waits for the frame before it.
    HostBuffer staging;
};

// A presented frame read back for a screenshot.
struct CapturedFrame {
    uint32_t width = 0, height = 0;  // framebuffer pixels
    std::vector<uint8_t> rgba8;      // rows from the top; alpha is 255, as the window is opaque
};

struct ViewerWindow {
    GLFWwindow* window = nullptr;
    bool glfw_initialised = false;
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;  // only with validation
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    std::string device_name;
    VkPhysicalDeviceMemoryProperties memory_properties{};  // queried once, for every allocation
    VkDevice device = VK_NULL_HANDLE;
    uint32_t queue_family = 0;  // graphics, and presents to the surface
    VkQueue queue = VK_NULL_HANDLE;

    VkSurfaceFormatKHR surface_format{};
    bool bgra = false;  // the swapchain's channel order is B, G, R, A
    VkFormat display_format = VK_FORMAT_UNDEFINED;  // RGBA8, sRGB-encoded when the swapchain is, so a blit keeps the bytes
    // Whether the display image can be stretched onto the swapchain image with a linear blit;
    // otherwise it is copied 1:1 at the top-left, its bytes already in the swapchain's order.
    bool blit = false;
    VkRenderPass render_pass = VK_NULL_HANDLE;  // ImGui's, loading what the blit left
    VkDescriptorPool imgui_pool = VK_NULL_HANDLE;
    bool imgui_context = false, imgui_glfw = false, imgui_vulkan = false;

    // The swapchain and what depends on its images: remade when the framebuffer's size changes or
    // presentation reports it out of date.
    VkSwapchainKHR swapchain = VK_NULL_HANDLE;
    VkExtent2D extent{};           // swapchain image size, pixels
    glm::ivec2 built_for{0, 0};    // the GLFW framebuffer size the swapchain was made for, pixels
    uint32_t min_image_count = 0;
    bool capture_supported = false;  // the surface's images can be transfer sources
    std::vector<VkImage> images;     // owned by the swapchain
    std::vector<VkImageView> views;
    std::vector<VkFramebuffer> framebuffers;
    // One per swapchain image, not per frame: the presentation engine may still hold one until its
    // image comes back from vkAcquireNextImageKHR.
    std::vector<VkSemaphore> render_finished;
    bool rebuild = false;

    std::array<InFlightFrame, 2> frames;
    uint32_t frame = 0;  // index into frames; moves on only when a frame is submitted

    // The image shown under the UI: remade only when its size changes.
    VkImage display = VK_NULL_HANDLE;
    VkDeviceMemory display_memory = VK_NULL_HANDLE;
    uint32_t display_width = 0, display_height = 0;  // pixels; 0 until the first set_display_image
    uint32_t display_left = 0;  // framebuffer pixels left of the image (under a panel), which show the background
    bool upload_pending = false;                     // frames[frame].staging holds an image not yet uploaded

    bool capture_requested = false;
    HostBuffer capture_buffer;  // only between recording a capture and reading it back
    std::optional<CapturedFrame> capture;

    std::atomic<uint32_t> validation_errors{0};
};

// Why no window can open here, "" when one can: DISPLAY unset, or an X server that does not
// answer. GLFW connects and lets go again, so that this costs no load of the mesh to find out.
std::string display_problem();

// Opens a window of width x height screen pixels with a Vulkan device that can present to it and
// Dear ImGui (GLFW and Vulkan backends, fonts uploaded). With validation, VK_LAYER_KHRONOS_validation
// is on and its errors are counted; a missing layer is an error. Throws sm::VulkanError, or
// std::runtime_error when there is no display or GLFW cannot open a window.
// ImGui installs its GLFW input callbacks here; a callback set later on glfw_window() replaces
// ImGui's and should forward to the ImGui_ImplGlfw_*Callback functions.
// On the renderer's device `renders_on` where it can present (null: none on this rank), else
// the best device that can; frames reach it through the host either way (set_display_image).
std::unique_ptr<ViewerWindow> open_window(const std::string& title, int width, int height, bool validation,
                                          const DeviceDescription* renders_on);

bool window_should_close(const ViewerWindow& w);

// Polls events, remakes the swapchain if needed and starts an ImGui frame. While the window is
// minimised it sleeps until an event comes, so a minimised viewer costs nothing.
void begin_frame(ViewerWindow& w);

// The image shown under the UI, stretched to fill the window right of display_left: rgba8 rows from the top, width x
// height pixels. It is copied now and uploaded by the next end_frame that presents; the last
// one set stays on screen until another is.
void set_display_image(ViewerWindow& w, const uint8_t* rgba8, uint32_t width, uint32_t height);

// Ends the ImGui frame and presents: the display image (or the background colour, 0 to 1, where
// it does not cover the window) with the UI over it. Skips presenting while minimised or while the
// swapchain is out of date; begin_frame remakes it.
void end_frame(ViewerWindow& w, float background_r, float background_g, float background_b);

// Screenshots, UI included: the next end_frame that presents reads its image back before
// presenting it (waiting for that frame), and take_capture then hands it over once. Throws
// std::runtime_error when the surface's images cannot be read.
void request_capture(ViewerWindow& w);
std::optional<CapturedFrame> take_capture(ViewerWindow& w);

glm::ivec2 framebuffer_size(const ViewerWindow& w);  // pixels; 0 x 0 while minimised
GLFWwindow* glfw_window(ViewerWindow& w);
uint32_t validation_errors(const ViewerWindow& w);

// Waits for the device, shuts ImGui down, destroys everything in reverse order and terminates
// GLFW; leaves w empty. Returns the validation errors counted over the window's life, its
// teardown included (0 without validation). Safe on a window that open_window only partly made.
uint32_t close_window(std::unique_ptr<ViewerWindow>& w);

}  // namespace sm
