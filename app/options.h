// The options of `render` and `view`, typed once: app/main.cpp parses each command-line option
// into these structs as it reads it, and a session file (app/session_file.h) and the viewer fill
// the same FrameChoices. The checks here are shared by every way in (an option, a session file's
// key, a viewer script's line), each naming its source.
#pragma once

#include "renderer/frame.h"
#include "renderer/mesh/dataset.h"
#include "renderer/traversal.h"

#include <optional>
#include <string>
#include <vector>

namespace sm {

// deep: every fragment in depth order; single: one fragment per rank and pixel, as IceT.
enum class Compositor : uint32_t { Deep, Single };

// How a frame keeps its fragments (FrameSettings::list_mode and capacity).
struct Fragments {
    uint list_mode = SM_LISTS_FIXED_MERGE;
    uint capacity = 8;  // fixed modes: fragments per pixel
};

// What a frame shows and how, as a person chose it on render's command line, in a session file
// or in the viewer. frame_settings (app/session.h) makes a frame's FrameSettings of it.
struct FrameChoices {
    std::optional<CameraPose> camera;        // default: framed on the bounds
    uint width = 512, height = 512;
    std::optional<float> dt, unit_distance;  // world units; default: default_settings'
    Fragments fragments;
    Compositor compositor = Compositor::Deep;
    glm::vec3 background{0.0f};              // under the image of --out, not in --out-raw
    Shading shading;
    std::optional<TransferFunction> tf;      // data units; default: cool to warm over the field's range
    std::optional<glm::dvec2> tf_range;      // tf rescaled onto lo..hi
};

// What `render` and `view` share: the dataset, what the first frame shows, and how every rank
// renders it.
struct SessionOptions {
    std::string path;
    LoadOptions load = first_frame();  // values_field / values_timestep: what the first frame shows
    bool reference = false;            // the CPU reference marcher instead of the GPU
    Traversal traversal = Traversal::Auto;
    Sampler sampler = Sampler::March;  // point-query: the baseline; GPU only
    std::string device;                // --device or SHELLMARCH_DEVICE: an index or part of a name; "" chooses
    bool prefetch = true;              // rank 0 has the next timestep read while one renders
    bool quiet = false;

    static LoadOptions first_frame() {
        LoadOptions l;
        l.values_timestep = 0;
        return l;
    }
};

struct RenderOptions {
    SessionOptions session;
    FrameChoices frame;
    std::vector<int> timesteps;  // --timesteps a:b[:step]: one frame each, to --out with a %d
    int orbit = 0;               // --orbit N: frames turning 360/N degrees about the look-at point; 0: one view
    std::string out, out_raw, stats;
    std::string session_file;    // --session: a viewer's camera, field, timestep, TF and settings
    std::string error_heatmap;   // PNG of the per-pixel L2 difference between the two compositors
    std::string heatmap;         // folder for per-rank and combined fragment-count images
};

struct ViewOptions {
    SessionOptions session;
    uint width = 1024, height = 640;  // the window's, in screen pixels
    std::string session_file;         // a session file to start from
    std::string script;               // UI actions (app/view/script.h)
    std::string stats;                // JSON of every frame shown, written at exit
};

// Each parse_* reads one option's text into its typed value, or throws InputError naming `name`.
// WxH, each 1 to 16384.
void parse_size(const std::string& text, uint& width, uint& height, const std::string& name);
// WxH for the viewer's window: at least 400x200, for the panel beside the image.
void parse_window_size(const std::string& text, uint& width, uint& height, const std::string& name);
CameraPose parse_camera(const std::string& text, const std::string& name);  // ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy
Fragments parse_fragments(const std::string& text, const std::string& name);  // two-pass, or fixed:K:drop|merge
std::string fragments_name(Fragments f);                                      // as parse_fragments reads it
Compositor parse_compositor(const std::string& text, const std::string& name);  // deep or single
const char* compositor_name(Compositor c);
uint parse_shading_model(const std::string& text, const std::string& name);     // none or phong: SM_SHADING_*
// ambient,diffuse,specular,shininess into s.
void parse_phong(const std::string& text, Shading& s, const std::string& name);
// headlight, x,y,z toward a directional light, or point:x,y,z, a point light's position (world
// units), into s's light, leaving s as it was on a mistake.
void parse_light(const std::string& text, Shading& s, const std::string& name);
glm::vec3 parse_background(const std::string& text, const std::string& name);    // r,g,b, each 0 to 1
glm::dvec2 parse_tf_range(const std::string& text, const std::string& name);     // lo,hi, lo < hi, within a float
std::vector<int> parse_timesteps(const std::string& text, const std::string& name);  // a:b[:step], both ends included

// A Phong weight (0 to 1) or the shininess (0 to 1000): x as a float, or InputError where it is
// not 0 to `most`.
float checked_phong(double x, double most, const std::string& name);

// Throws InputError unless fovy is between 0 and 180 degrees, the eye is not the look-at point
// and up is not along the view.
void check_view(const CameraPose& v, const std::string& name);

// Throws InputError unless each of r, g, b is 0 to 1.
void check_background(glm::vec3 c, const std::string& name);

// The shadow and occlusion rays' sample spacing in dt: f itself, or InputError where it is not 1
// to SM_MAX_SHADOW_STEP.
float checked_shadow_step(double f, const std::string& name);

// The occlusion rays a sample sends: n itself, or InputError where it is not a whole number from
// 0 to SM_MAX_AO_RAYS.
uint checked_ao_rays(double n, const std::string& name);

// A length in world units (--dt, --unit-distance, the occlusion rays' reach): x as a float, or
// InputError where that float is not positive and normal (1e-50 is 0 there, and 1e300 infinite).
float checked_length(double x, const std::string& name);

// A number as a message shows it: six digits at most.
std::string shortest(double x);

}  // namespace sm
