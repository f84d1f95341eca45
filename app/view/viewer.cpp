#include "app/view/viewer.h"

#include "app/image_io.h"
#include "app/options.h"
#include "app/session.h"
#include "app/camera.h"
#include "app/view/script.h"
#include "app/view/tf_editor.h"
#include "app/view/window.h"
#include "app/session_file.h"
#include "app/stats.h"
#include "mpi/exchange.h"
#include "renderer/mesh/progress.h"
#include "core/text_file.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace sm {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The session, driven from a thread of its own so that the window never waits for a frame.
// The UI posts what it wants; a newer request replaces one not yet started.
struct RenderThread {
    struct Values {
        std::string field;
        int timestep, prefetch;
    };
    struct PostedFrame {
        FrameRequest request;
        uint64_t version;  // of the viewer's state it shows
    };
    std::mutex mutex;
    std::condition_variable wake;
    std::optional<Values> values;
    std::optional<PostedFrame> frame;
    bool quit = false, busy = false;
    // Results, taken by the UI.
    std::optional<FrameResult> frame_done;
    uint64_t frame_done_version = 0;
    std::optional<ValuesResult> values_done;
    std::exception_ptr error;
    std::thread thread;
};

void render_loop(RenderThread& t, Session& session) {
    try {
        for (;;) {
            std::unique_lock<std::mutex> lock(t.mutex);
            t.wake.wait(lock, [&] { return t.quit || t.values || t.frame; });
            if (t.quit) break;
            t.busy = true;
            if (t.values) {
                RenderThread::Values v = *t.values;
                t.values.reset();
                lock.unlock();
                ValuesResult r = request_values(session, v.field, v.timestep, v.prefetch);
                lock.lock();
                t.values_done = r;
            } else {
                RenderThread::PostedFrame f = *t.frame;
                t.frame.reset();
                lock.unlock();
                FrameResult r = request_frame(session, f.request);
                lock.lock();
                t.frame_done = std::move(r);
                t.frame_done_version = f.version;
            }
            t.busy = false;
        }
        close_session(session);
    } catch (...) {
        std::lock_guard<std::mutex> lock(t.mutex);
        t.error = std::current_exception();
    }
}

// Everything the window shows and edits; what a session file saves.
struct Viewer {
    const Session* session = nullptr;
    SessionFile state;
    CameraPose home;                   // reset-view goes back here
    uint64_t version = 1;        // bumped by every change the image shows
    Clock::time_point changed = Clock::now();
    bool heatmap = false;
    bool reduce = true;          // reduced resolution while anything moves
    bool playing = false;
    float rate = 4.0f;           // timesteps per second while playing
    Clock::time_point stepped = Clock::now();
    bool values_pending = false;
    Histogram histogram{};
    TfEditor editor;
    bool editor_dragging = false;
    uint64_t posted_version = 0;
    uint32_t posted_level = 0;
    uint64_t shown_version = 0;
    uint32_t shown_level = 99;
    uint32_t interactive_level = 2;
    double full_frame_ms = 0.0;  // the last full-resolution frame's
    FrameResult last_full;       // the last full-resolution one: what screenshots write
    uint64_t real_moves = 0;     // camera moves by mouse input
    std::vector<nlohmann::json> frames, value_changes;
    bool keep_stats = false;     // --stats: every entry of frames and value_changes, for the file
    Clock::time_point start = Clock::now();
    bool quit = false;
    std::string message;
    char session_path[512] = "shellmarch-session.json";
    char screenshot_path[512] = "shellmarch.png";
};

// The panel sits left of the image, never over it: a third of the window, 240 to 330 pixels.
int panel_width(glm::ivec2 framebuffer) { return std::clamp(framebuffer.x / 3, 240, 330); }

// The frame's full-resolution size: the window right of the panel.
glm::ivec2 image_size(glm::ivec2 framebuffer) { return {framebuffer.x - panel_width(framebuffer), framebuffer.y}; }

void touch(Viewer& v) {
    ++v.version;
    v.changed = Clock::now();
}

TransferFunction& shown_tf(Viewer& v) {
    if (!v.state.tfs.count(v.state.field)) {
        const FieldRange& f = field_range(v.session->data, v.state.field);
        v.state.tfs[v.state.field] = default_transfer_function(f.range[0], f.range[1]);
    }
    return v.state.tfs[v.state.field];
}

void post_values(Viewer& v, RenderThread& t, bool prefetch) {
    int n = int(v.session->data.timesteps);
    {
        std::lock_guard<std::mutex> lock(t.mutex);
        t.values = RenderThread::Values{v.state.field, v.state.timestep, prefetch && n > 1 ? (v.state.timestep + 1) % n : -1};
    }
    t.wake.notify_one();
    v.values_pending = true;
    touch(v);
}

// Phong's settings, shadows, ambient occlusion and the light; with more than one rank they stay
// as they are, and the frame is unlit.
void edit_shading(Viewer& v) {
    Shading& s = v.state.shading;
    if (v.session->job->size > 1) {
        ImGui::TextDisabled("gradient shading, shadows and occlusion: one rank only");
        return;
    }
    bool phong = s.model == SM_SHADING_PHONG;
    bool changed = ImGui::Checkbox("gradient shading (Phong)", &phong);
    s.model = phong ? SM_SHADING_PHONG : SM_SHADING_NONE;
    if (phong) {
        changed |= ImGui::SliderFloat("ambient", &s.ambient, 0.0f, 1.0f);
        changed |= ImGui::SliderFloat("diffuse", &s.diffuse, 0.0f, 1.0f);
        changed |= ImGui::SliderFloat("specular", &s.specular, 0.0f, 1.0f);
        changed |= ImGui::SliderFloat("shininess", &s.shininess, 1.0f, 200.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    }
    changed |= ImGui::Checkbox("volumetric shadows", &s.shadows);
    bool ao = s.ao_rays > 0;
    if (ImGui::Checkbox("ambient occlusion", &ao)) {
        s.ao_rays = ao ? 8u : 0u;
        changed = true;
    }
    if (ao) {
        const float diagonal = glm::length(v.session->data.hi - v.session->data.lo);
        if (!(s.ao_radius > 0.0f)) s.ao_radius = default_ao_radius(v.session->data.lo, v.session->data.hi);
        int rays = int(s.ao_rays);
        if (ImGui::SliderInt("rays", &rays, 1, int(SM_MAX_AO_RAYS))) {
            s.ao_rays = uint(rays);
            changed = true;
        }
        changed |= ImGui::SliderFloat("radius", &s.ao_radius, diagonal / 1000.0f, diagonal / 2.0f, "%.4g", ImGuiSliderFlags_Logarithmic);
    }
    if (s.shadows || ao)
        changed |= ImGui::SliderFloat("shadow step (dt)", &s.shadow_step, 1.0f, SM_MAX_SHADOW_STEP, "%.1f",
                                       ImGuiSliderFlags_Logarithmic | ImGuiSliderFlags_AlwaysClamp);
    if (uses_light(s) && s.point_light) {
        // A point light comes from the command line or a session; here it can be swapped for a headlight.
        ImGui::Text("point light at %.4g, %.4g, %.4g", s.light.x, s.light.y, s.light.z);
        if (ImGui::Button("use a headlight")) {
            s.point_light = false;
            s.light = glm::dvec3(0.0);
            changed = true;
        }
    } else if (uses_light(s)) {
        bool headlight = s.light == glm::dvec3(0.0);
        if (ImGui::Checkbox("headlight", &headlight)) {
            s.light = headlight ? glm::dvec3(0.0) : -glm::normalize(v.state.view.look - v.state.view.eye);
            changed = true;
        }
        const double lo = -1.0, hi = 1.0;
        if (!headlight) changed |= ImGui::SliderScalarN("toward the light", ImGuiDataType_Double, &s.light.x, 3, &lo, &hi, "%.3f");
        if (s.light == glm::dvec3(0.0) && !headlight) s.light = glm::dvec3(0.0, 0.0, 1.0);
    }
    if (changed) touch(v);
}

FrameRequest frame_request(const Viewer& v, glm::ivec2 framebuffer, uint32_t level) {
    FrameRequest r;
    r.settings = frame_settings(frame_choices(v.state), v.session->data, v.state.field);
    FrameSettings& s = r.settings;
    s.width = std::max(1, framebuffer.x >> level);
    s.height = std::max(1, framebuffer.y >> level);
    // Zoomed far out, a dt the sample index cannot count in a float is raised to the least it can.
    s.dt = std::max(s.dt * float(1u << level), smallest_dt(v.session->data.lo, v.session->data.hi, s.view.eye));
    // Lighting multiplies a frame's work: it is left out of the coarse frames shown while moving,
    // and out altogether where the mesh is spread over ranks (thesis 3.4).
    if (level > 0 || v.session->job->size > 1) {
        s.shading.model = SM_SHADING_NONE;
        s.shading.shadows = false;
        s.shading.ao_rays = 0;
    }
    r.level = level;
    r.compositor = v.state.compositor;
    r.extras = v.heatmap ? SM_EXTRA_COUNTS : 0;
    return r;
}

void post_frame(Viewer& v, RenderThread& t, glm::ivec2 framebuffer, uint32_t level) {
    {
        std::lock_guard<std::mutex> lock(t.mutex);
        t.frame = RenderThread::PostedFrame{frame_request(v, framebuffer, level), v.version};
    }
    t.wake.notify_one();
    v.posted_version = v.version;
    v.posted_level = level;
}

std::vector<uint8_t> display_bytes(const Viewer& v, const FrameResult& r) {
    if (!r.counts.empty()) {
        std::vector<float> all = sum_counts(r.counts);
        return over_background(heatmap_colors(all, *std::max_element(all.begin(), all.end())), glm::vec3(0.0f));
    }
    return over_background(r.image, v.state.background);
}

nlohmann::json frame_entry(const Viewer& v, const FrameResult& r) {
    nlohmann::json e = frame_stats(r);
    e["t_s"] = seconds_since(v.start);
    return e;
}

// Adds e to one of the lists --stats writes. Without --stats only the last entry stays, for the
// panel: a long session would grow by over a kilobyte a frame (issue 35's soak).
void record(const Viewer& v, std::vector<nlohmann::json>& list, nlohmann::json e) {
    if (!v.keep_stats) list.clear();
    list.push_back(std::move(e));
}

// Takes what the render thread finished.
void collect(Viewer& v, RenderThread& t, ViewerWindow& w) {
    std::optional<FrameResult> frame;
    std::optional<ValuesResult> values;
    uint64_t version = 0;
    {
        std::lock_guard<std::mutex> lock(t.mutex);
        if (t.error) std::rethrow_exception(t.error);
        frame.swap(t.frame_done);
        values.swap(t.values_done);
        version = t.frame_done_version;
    }
    if (values) {
        v.histogram = values->histogram;
        v.values_pending = false;
        record(v, v.value_changes, {{"timestep", v.state.timestep}, {"stall_ms", values->stall_ms}, {"prefetched", values->prefetched}});
    }
    if (!frame) return;
    std::vector<uint8_t> bytes = display_bytes(v, *frame);
    set_display_image(w, bytes.data(), frame->width, frame->height);
    record(v, v.frames, frame_entry(v, *frame));
    v.shown_version = version;
    v.shown_level = frame->level;
    if (frame->level == 0) {
        v.full_frame_ms = frame->frame_ms;
        // Reduced frames aim at about 15 per second: each level has a quarter of the pixels.
        uint32_t level = 1;
        while (level < 4 && v.full_frame_ms / double(1u << (2 * level)) > 66.0) ++level;
        v.interactive_level = level;
        v.last_full = std::move(*frame);
    }
}

bool full_frame_shown(const Viewer& v, const RenderThread& t) {
    return !v.values_pending && v.shown_version == v.version && v.shown_level == 0 && !t.busy && !t.frame;
}

void set_timestep(Viewer& v, RenderThread& t, int k, bool prefetch) {
    int n = int(v.session->data.timesteps);
    v.state.timestep = ((k % n) + n) % n;
    post_values(v, t, prefetch);
}

void screenshot(const Viewer& v, const std::string& path) {
    if (v.last_full.image.empty()) throw InputError(path + ": no full-resolution frame shown yet");
    write_file(path, png_rgb(v.last_full.image, v.last_full.width, v.last_full.height, v.state.background), "the screenshot");
}

void save_session(Viewer& v, const std::string& path, glm::ivec2 image) {
    SessionFile s = v.state;
    s.width = uint(image.x);
    s.height = uint(image.y);
    write_session_file(s, path);
}

void load_session(Viewer& v, RenderThread& t, const std::string& path, bool prefetch) {
    SessionFile s = read_session_file(path);
    field_range(v.session->data, s.field);  // an error now if the dataset lacks the field
    if (size_t(s.timestep) >= v.session->data.timesteps)
        throw InputError(path + ": timestep " + std::to_string(s.timestep) + ", but the dataset has " +
                         std::to_string(v.session->data.timesteps));
    bool values = s.field != v.state.field || s.timestep != v.state.timestep;
    v.state = s;
    if (values) post_values(v, t, prefetch);
    touch(v);
}

// A script's timestep is one the dataset has: the keys and play wrap around, a script line that
// goes past the last step is a mistake.
int script_timestep(const Viewer& v, double k, const std::string& what) {
    size_t n = v.session->data.timesteps;
    if (!(k >= 0 && k < double(n) && k == std::floor(k)))
        throw InputError(what + ": expected a whole number from 0 to " + std::to_string(n - 1) + ", the dataset's timesteps, not " +
                         shortest(k));
    return int(k);
}

// One action a frame; a wait holds the script, not the window.
struct ScriptRun {
    std::string path;  // the script's file, for messages
    std::vector<ScriptAction> actions;
    size_t next = 0;
    Clock::time_point waiting_since = Clock::now();
    uint64_t moves_at_wait = 0;
    double spun = 0.0;  // seconds of the current spin already turned
    bool waiting = false;
};

void run_script(ScriptRun& s, Viewer& v, RenderThread& t, ViewerWindow& w, bool prefetch) {
    if (s.next >= s.actions.size()) return;
    const ScriptAction& a = s.actions[s.next];
    // Named as read_script names a line: the file, the line and the action; errors from elsewhere
    // (a file, the dataset) get the same name.
    const std::string at = s.path + ":" + std::to_string(a.line) + ": " + a.verb;
    auto named = [&](auto&& action) {
        try {
            action();
        } catch (const InputError& e) {
            throw InputError(at + ": " + e.what());
        }
    };
    if (!s.waiting) {
        s.waiting = true;
        s.waiting_since = Clock::now();
        s.moves_at_wait = v.real_moves;
    }
    const std::string& verb = a.verb;
    if (verb == "wait-frame") {
        if (!full_frame_shown(v, t)) return;
    } else if (verb == "wait-orbit") {
        if (v.real_moves == s.moves_at_wait) {
            if (seconds_since(s.waiting_since) > a.number(0)) throw InputError(at + ": no mouse input moved the camera");
            return;
        }
    } else if (verb == "sleep") {
        if (seconds_since(s.waiting_since) < a.number(0)) return;
    } else if (verb == "orbit") {
        v.state.view = orbit(v.state.view, float(a.number(0)), float(a.number(1)));
        touch(v);
    } else if (verb == "spin") {
        double elapsed = seconds_since(s.waiting_since);
        v.state.view = orbit(v.state.view, float(a.number(0) * (elapsed - s.spun)), 0.0f);
        s.spun = elapsed;
        touch(v);
        if (elapsed < a.number(1)) return;
        s.spun = 0.0;
    } else if (verb == "reduce") {
        v.reduce = a.words[0] == "on";
    } else if (verb == "pan") {
        v.state.view = pan(v.state.view, float(a.number(0)), float(a.number(1)));
        touch(v);
    } else if (verb == "zoom") {
        v.state.view = zoom(v.state.view, float(a.number(0)));
        touch(v);
    } else if (verb == "reset-view") {
        v.state.view = v.home;
        touch(v);
    } else if (verb == "field") {
        named([&] { field_range(v.session->data, a.words[0]); });
        v.state.field = a.words[0];
        post_values(v, t, prefetch);
    } else if (verb == "timestep") {
        set_timestep(v, t, script_timestep(v, a.number(0), at), prefetch);
    } else if (verb == "play") {
        v.playing = a.words[0] == "on";
    } else if (verb == "rate") {
        v.rate = float(std::max(0.1, a.number(0)));
    } else if (verb == "preset") {
        named([&] { shown_tf(v) = apply_preset(shown_tf(v), a.words[0]); });
        touch(v);
    } else if (verb == "opacity-point") {
        add_opacity_point(shown_tf(v), float(a.number(0)), float(a.number(1)));
        touch(v);
    } else if (verb == "opacity-scale") {
        v.state.opacity_scale = float(std::max(0.0, a.number(0)));
        touch(v);
    } else if (verb == "range") {
        if (!(a.number(1) > a.number(0))) throw InputError(at + ": expected LO < HI");
        shown_tf(v) = rescale(shown_tf(v), a.number(0), a.number(1));
        touch(v);
    } else if (verb == "compositor") {
        v.state.compositor = parse_compositor(a.words[0], at);
        touch(v);
    } else if (verb == "shading") {
        const uint model = parse_shading_model(a.words[0], at);
        if (model == SM_SHADING_PHONG && v.session->job->size > 1) throw InputError(at + ": phong lighting needs one rank");
        v.state.shading.model = model;
        touch(v);
    } else if (verb == "light") {
        parse_light(a.words[0], v.state.shading, at);
        touch(v);
    } else if (verb == "ao") {
        uint rays = checked_ao_rays(a.number(0), at);
        if (rays > 0 && v.session->job->size > 1) throw InputError(at + ": ambient occlusion needs one rank");
        v.state.shading.ao_rays = rays;
        touch(v);
    } else if (verb == "ao-radius") {
        v.state.shading.ao_radius = checked_length(a.number(0), at);
        touch(v);
    } else if (verb == "shadow-step") {
        v.state.shading.shadow_step = checked_shadow_step(a.number(0), at);
        touch(v);
    } else if (verb == "shadows") {
        if (a.words[0] == "on" && v.session->job->size > 1) throw InputError(at + ": shadows need one rank");
        v.state.shading.shadows = a.words[0] == "on";
        touch(v);
    } else if (verb == "heatmap") {
        v.heatmap = a.words[0] == "on";
        touch(v);
    } else if (verb == "screenshot") {
        named([&] { screenshot(v, a.words[0]); });
    } else if (verb == "capture") {
        std::optional<CapturedFrame> c = take_capture(w);
        if (!c) {
            request_capture(w);
            return;
        }
        named([&] { write_file(a.words[0], png_rgba8(c->rgba8, c->width, c->height), "the capture"); });
    } else if (verb == "save-session") {
        named([&] { save_session(v, a.words[0], image_size(framebuffer_size(w))); });
    } else if (verb == "load-session") {
        named([&] { load_session(v, t, a.words[0], prefetch); });
    } else if (verb == "export-tf") {
        named([&] { write_transfer_function(shown_tf(v), a.words[0]); });
    } else if (verb == "import-tf") {
        named([&] { shown_tf(v) = read_transfer_function(a.words[0]); });
        touch(v);
    } else if (verb == "quit") {
        v.quit = true;
    }
    s.waiting = false;
    ++s.next;
}

// Key presses since the last frame. ImGui 1.86 sees only whether a key is down when a frame
// starts, so a press and release within one slow frame (xdotool's, or a quick tap) would be lost.
struct KeyPresses {
    std::vector<int> keys;  // GLFW key codes
};

void on_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
    ImGui_ImplGlfw_KeyCallback(window, key, scancode, action, mods);
    if (action != GLFW_RELEASE) static_cast<KeyPresses*>(glfwGetWindowUserPointer(window))->keys.push_back(key);
}

// The mouse over the image (not over the panel) moves the camera; keys when no widget has them.
void handle_input(Viewer& v, RenderThread& t, KeyPresses& presses, glm::ivec2 framebuffer, bool prefetch) {
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureMouse) {
        float dx = io.MouseDelta.x, dy = io.MouseDelta.y;
        bool moved = dx != 0.0f || dy != 0.0f;
        bool pan_drag = io.MouseDown[1] || io.MouseDown[2] || (io.MouseDown[0] && io.KeyShift);
        if (moved && pan_drag) {
            v.state.view = pan(v.state.view, -dx / float(framebuffer.y), dy / float(framebuffer.y));
        } else if (moved && io.MouseDown[0]) {
            v.state.view = orbit(v.state.view, dx * 0.4f, dy * 0.4f);
        }
        if (io.MouseWheel != 0.0f) v.state.view = zoom(v.state.view, std::pow(1.15f, io.MouseWheel));
        if ((moved && (io.MouseDown[0] || io.MouseDown[1] || io.MouseDown[2])) || io.MouseWheel != 0.0f) {
            ++v.real_moves;
            touch(v);
        }
    }
    std::vector<int> keys;
    keys.swap(presses.keys);
    if (io.WantCaptureKeyboard) return;
    for (int key : keys) {
        if (key == GLFW_KEY_ESCAPE) v.quit = true;
        if (key == GLFW_KEY_RIGHT) set_timestep(v, t, v.state.timestep + 1, prefetch);
        if (key == GLFW_KEY_LEFT) set_timestep(v, t, v.state.timestep - 1, prefetch);
        if (key == GLFW_KEY_SPACE) v.playing = !v.playing;
        if (key == GLFW_KEY_R) {
            v.state.view = v.home;
            touch(v);
        }
    }
}

void try_action(Viewer& v, const std::function<void()>& action) {
    try {
        action();
    } catch (const InputError& e) {
        v.message = e.what();
    }
}

void draw_panel(Viewer& v, RenderThread& t, ViewerWindow& w, bool prefetch) {
    const Session& session = *v.session;
    glm::ivec2 fb = framebuffer_size(w);
    ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(float(panel_width(fb)), float(fb.y)), ImGuiCond_Always);
    ImGui::Begin("shellmarch", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::PushItemWidth(ImGui::GetWindowWidth() * 0.58f);
    ImGui::TextWrapped("%s", session.options.path.c_str());
    ImGui::Text("%llu cells, %d rank%s, %s", (unsigned long long)session.data.cells, session.job->size,
                session.job->size == 1 ? "" : "s", session.device.c_str());
    if (ImGui::BeginCombo("field", v.state.field.c_str())) {
        for (const FieldRange& f : session.data.fields)
            if (ImGui::Selectable(f.name.c_str(), f.name == v.state.field) && f.name != v.state.field) {
                v.state.field = f.name;
                post_values(v, t, prefetch);
            }
        ImGui::EndCombo();
    }
    int steps = int(session.data.timesteps);
    if (steps > 1) {
        int k = v.state.timestep;
        if (ImGui::SliderInt("timestep", &k, 0, steps - 1) && k != v.state.timestep) set_timestep(v, t, k, prefetch);
        if (ImGui::Button(v.playing ? "pause" : "play")) v.playing = !v.playing;
        ImGui::SameLine();
        ImGui::SetNextItemWidth(140);
        ImGui::SliderFloat("steps/s", &v.rate, 0.5f, 30.0f, "%.1f",
                                       ImGuiSliderFlags_Logarithmic | ImGuiSliderFlags_AlwaysClamp);
    }
    if (ImGui::CollapsingHeader("transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
        TfEdit e = edit_transfer_function(v.editor, shown_tf(v), v.state.opacity_scale, field_range(session.data, v.state.field),
                                          v.histogram);
        if (e.changed) touch(v);
        v.editor_dragging = e.dragging;
    }
    if (ImGui::CollapsingHeader("rendering")) {
        float diagonal = glm::length(session.data.hi - session.data.lo);
        if (ImGui::DragFloat("dt", &v.state.dt, v.state.dt * 0.01f, diagonal * 1e-5f, diagonal, "%.4g", ImGuiSliderFlags_Logarithmic))
            touch(v);
        if (ImGui::DragFloat("unit distance", &v.state.unit_distance, v.state.unit_distance * 0.01f, diagonal * 1e-6f, diagonal * 10.0f,
                             "%.4g", ImGuiSliderFlags_Logarithmic))
            touch(v);
        const char* modes[] = {"fixed:8:merge", "fixed:16:merge", "fixed:8:drop", "two-pass"};
        const std::string shown = fragments_name(v.state.fragments);
        if (ImGui::BeginCombo("fragments", shown.c_str())) {
            for (const char* m : modes)
                if (ImGui::Selectable(m, shown == m)) {
                    v.state.fragments = parse_fragments(m, "fragments");
                    touch(v);
                }
            ImGui::EndCombo();
        }
        bool single = v.state.compositor == Compositor::Single;
        if (ImGui::Checkbox("single-fragment compositor (as IceT)", &single)) {
            v.state.compositor = single ? Compositor::Single : Compositor::Deep;
            touch(v);
        }
        if (ImGui::Checkbox("fragment heatmap", &v.heatmap)) touch(v);
        edit_shading(v);
        ImGui::Checkbox("reduce resolution while moving", &v.reduce);
        if (ImGui::ColorEdit3("background", &v.state.background.x)) touch(v);
        if (ImGui::Button("reset view (R)")) {
            v.state.view = v.home;
            touch(v);
        }
    }
    if (ImGui::CollapsingHeader("statistics", ImGuiTreeNodeFlags_DefaultOpen) && !v.frames.empty()) {
        const nlohmann::json& f = v.frames.back();
        ImGui::Text("frame %.0f ms at %ux%u (level %u)", f["frame_ms"].get<double>(), f["width"].get<uint>(), f["height"].get<uint>(),
                    f["level"].get<uint>());
        ImGui::Text("integrate %.0f, exchange %.0f, composite %.0f ms", f["integrate_ms"].get<double>(), f["exchange_ms"].get<double>(),
                    f["composite_ms"].get<double>());
        ImGui::Text("%llu fragments; window %.0f fps", (unsigned long long)f["fragments"].get<uint64_t>(), ImGui::GetIO().Framerate);
        if (!v.value_changes.empty())
            ImGui::Text("last timestep change waited %.0f ms%s", v.value_changes.back()["stall_ms"].get<double>(),
                        v.value_changes.back()["prefetched"].get<bool>() ? " (read ahead)" : "");
    }
    if (ImGui::CollapsingHeader("files")) {
        ImGui::InputText("screenshot", v.screenshot_path, sizeof v.screenshot_path);
        if (ImGui::Button("save screenshot")) try_action(v, [&] {
                screenshot(v, v.screenshot_path);
                v.message = std::string("wrote ") + v.screenshot_path;
            });
        ImGui::InputText("session", v.session_path, sizeof v.session_path);
        if (ImGui::Button("save session")) try_action(v, [&] {
                save_session(v, v.session_path, image_size(fb));
                v.message = std::string("wrote ") + v.session_path;
            });
        ImGui::SameLine();
        if (ImGui::Button("load session")) try_action(v, [&] { load_session(v, t, v.session_path, prefetch); });
    }
    if (!v.message.empty()) ImGui::TextWrapped("%s", v.message.c_str());
    ImGui::PopItemWidth();
    ImGui::End();
}

// What a person sees is rendered reduced while anything moves and in full once it stops.
void request_frames(Viewer& v, RenderThread& t, glm::ivec2 framebuffer, bool dragging) {
    if (framebuffer.x <= 0 || framebuffer.y <= 0) return;
    bool moving = dragging || v.editor_dragging || seconds_since(v.changed) < 0.2;
    if (!v.reduce) moving = false;
    if (v.version != v.posted_version) post_frame(v, t, framebuffer, moving ? v.interactive_level : 0);
    else if (!moving && v.posted_level > 0) post_frame(v, t, framebuffer, 0);
}

void write_stats(const Viewer& v, const std::string& path) {
    nlohmann::json j = {{"frames", v.frames}, {"timestep_changes", v.value_changes}, {"ranks", v.session->job->size}};
    write_file(path, j.dump(2) + "\n", "the statistics");
}

void ui_loop(Viewer& v, RenderThread& t, ViewerWindow& w, ScriptRun& script, bool prefetch) {
    KeyPresses presses;
    glfwSetWindowUserPointer(glfw_window(w), &presses);
    glfwSetKeyCallback(glfw_window(w), on_key);
    post_values(v, t, prefetch);  // the histogram, and the next timestep read ahead
    while (!v.quit && !window_should_close(w)) {
        begin_frame(w);
        collect(v, t, w);
        ImGuiIO& io = ImGui::GetIO();
        bool dragging = !io.WantCaptureMouse && (io.MouseDown[0] || io.MouseDown[1] || io.MouseDown[2]);
        glm::ivec2 fb = framebuffer_size(w);
        w.display_left = uint32_t(panel_width(fb));
        handle_input(v, t, presses, image_size(fb), prefetch);
        if (v.playing && !v.values_pending && seconds_since(v.stepped) >= 1.0 / v.rate) {
            v.stepped = Clock::now();
            set_timestep(v, t, v.state.timestep + 1, prefetch);
        }
        draw_panel(v, t, w, prefetch);
        run_script(script, v, t, w, prefetch);
        request_frames(v, t, image_size(fb), dragging);
        end_frame(w, v.state.background.x, v.state.background.y, v.state.background.z);
    }
}

// Within a catch. A mistake (a bad script line) found after the workers were let go is
// reported by rank 0 alone, as a mistake in the options is; a failure of the render thread may
// leave them in a collective, and the caller then ends the whole job.
[[noreturn]] void rethrow_failure(const RenderThread& t) {
    try {
        throw;
    } catch (const InputError& e) {
        if (t.error) throw;
        throw OptionError(e.what());
    }
}

}  // namespace

int run_view(const ViewOptions& o, const MpiJob& job) {
    ScriptRun script;
    std::optional<SessionFile> start;
    try {
        script.path = o.script;
        if (!o.script.empty()) script.actions = read_script(o.script);
        if (!o.session_file.empty()) start = read_session_file(o.session_file);
        if (!job.threads) throw InputError("this MPI has no MPI_THREAD_SERIALIZED support, which view needs");
    } catch (const InputError& e) {
        throw OptionError(e.what());
    }
    // Only rank 0 needs a display. It says whether it has one before anything loads, so that
    // every rank ends alike with its message, as for a mistake in the options.
    std::string display = job.rank == 0 ? display_problem() : "";
    broadcast_text(display);
    if (!display.empty()) throw OptionError(display);
    Progress progress(!o.session.quiet && job.rank == 0);
    SessionOptions so = o.session;
    if (start) {
        so.load.values_field = start->field;
        so.load.values_timestep = start->timestep;
    }
    Session session;
    if (!start_session(session, so, job, progress)) return 0;

    Viewer v;
    v.session = &session;
    v.keep_stats = !o.stats.empty();
    FrameSettings defaults = default_settings(session.data, session.field);
    v.home = defaults.view;
    v.state.view = defaults.view;
    v.state.dt = defaults.dt;
    v.state.unit_distance = defaults.unit_distance;
    v.state.field = session.field;
    v.state.timestep = session.timestep;
    v.state.background = {0.1f, 0.1f, 0.12f};
    if (start) v.state = *start;
    shown_tf(v);

    std::string name = o.session.path.substr(o.session.path.find_last_of('/') + 1);
    std::unique_ptr<ViewerWindow> window;
    RenderThread t;
    t.thread = std::thread(render_loop, std::ref(t), std::ref(session));
    auto stop = [&] {
        {
            std::lock_guard<std::mutex> lock(t.mutex);
            t.quit = true;
        }
        t.wake.notify_one();
        t.thread.join();
    };
    uint32_t window_errors = 0;
    try {
        const RankRenderer& r = session.renderer;
        window = open_window("shellmarch - " + name, int(o.width), int(o.height), validation_requested(), r.ctx ? &r.ctx->description : nullptr);
        ui_loop(v, t, *window, script, o.session.prefetch);
    } catch (...) {
        // The workers serve every request the render thread makes, so it finishes its last and
        // closes the session, letting them go, unless it failed itself (t.error).
        if (window) close_window(window);
        stop();
        rethrow_failure(t);
    }
    stop();
    window_errors = close_window(window);
    if (t.error) std::rethrow_exception(t.error);
    if (!o.stats.empty()) write_stats(v, o.stats);
    if (window_errors) throw VulkanError(std::to_string(window_errors) + " Vulkan validation errors in the window (printed above)");
    return 0;
}

}  // namespace sm
