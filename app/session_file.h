// What a person set up in the viewer, as a session file (JSON): camera, field, timestep, a
// transfer function per field and the frame settings. `view` saves and loads it; `render
// --session` renders the same frame headless, at any rank count.
#pragma once

#include "app/options.h"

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
    Fragments fragments;
    Compositor compositor = Compositor::Deep;
    glm::vec3 background{0.0f};
    std::map<std::string, TransferFunction> tfs;  // per field name, in data units
    float opacity_scale = 1.0f;          // multiplies every opacity of the shown field's function
    Shading shading;                     // optional in the file: none when absent
};

// Throw InputError naming the file and the problem; a mistake in a session file, by its key.
SessionFile read_session_file(const std::string& path);
void write_session_file(const SessionFile& state, const std::string& path);

// The shown field's function with the opacity scale applied: what the frame renders with.
TransferFunction shown_transfer_function(const SessionFile& state);

// The frame the file describes, as render --session and the viewer render it.
FrameChoices frame_choices(const SessionFile& state);

}  // namespace sm
