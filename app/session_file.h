// What a person set up in the viewer, as a session file (JSON): camera, field, timestep, a
// transfer function per field and the frame settings. `view` saves and loads it; `render
// --session` renders the same frame headless, at any rank count.
#pragma once

#include "renderer/frame.h"

#include <map>
#include <optional>
#include <string>

namespace sm {

struct SessionFile {
    CameraPose view;
    std::string field;
    int timestep = 0;
    uint width = 512, height = 512;      // pixels of the full-resolution frame
    float dt = 0.0f;                     // world units
    float unit_distance = 1.0f;          // world units
    std::string fragments = "fixed:8:merge";  // as render --fragments takes it
    std::string compositor = "deep";
    glm::vec3 background{0.0f};
    std::map<std::string, TransferFunction> tfs;  // per field name, in data units
    float opacity_scale = 1.0f;          // multiplies every opacity of the shown field's function
    Shading shading;                     // optional in the file: none when absent
};

// A Phong weight (0 to 1) or the shininess (0 to 1000), named by `name`: x as a float, or
// InputError where it is not 0 to `most`.
float checked_phong(double x, double most, const std::string& name);

// Throws InputError, naming `name` (--camera, a session's "camera"), unless fovy is between 0
// and 180 degrees, the eye is not the look-at point and up is not along the view.
void check_view(const CameraPose& v, const std::string& name);

// Throws InputError, naming `name`, unless each of r, g, b is 0 to 1.
void check_background(glm::vec3 c, const std::string& name);

// The shadow and occlusion rays' sample spacing in dt, as each way in gives it (render
// --shadow-step, a script's shadow-step, a session's shadow_step, named by `name`): f itself, or
// InputError where it is not 1 to SM_MAX_SHADOW_STEP.
float checked_shadow_step(double f, const std::string& name);

// The occlusion rays a sample sends, as each way in gives them (named by `name`): n itself, or
// InputError where it is not a whole number from 0 to SM_MAX_AO_RAYS.
uint checked_ao_rays(double n, const std::string& name);

// A length in world units (--dt, --unit-distance, the occlusion rays' reach), named by `name`:
// x as a float, or InputError where that float is not positive and normal (1e-50 is 0 there, and
// 1e300 infinite).
float checked_length(double x, const std::string& name);

// A number as a message shows it: six digits at most.
std::string shortest(double x);

// two-pass, or fixed:K:drop|merge, into the settings' list mode and capacity. Throws InputError
// naming `name`.
void parse_fragments(const std::string& text, FrameSettings& s, const std::string& name);

// Throw InputError naming the file and the problem; a mistake in a session file, by its key.
SessionFile read_session_file(const std::string& path);
void write_session_file(const SessionFile& state, const std::string& path);

// The shown field's function with the opacity scale applied: what the frame renders with.
TransferFunction shown_transfer_function(const SessionFile& state);

}  // namespace sm
