// libFuzzer target: the viewer's scripted actions (issue 35). The bytes choose a random script
// (app/view/random_script.h, as bench/soak.sh runs it); read_script must accept every one, and its
// actions, applied through the pure functions viewer.cpp's run_script calls, must keep the camera
// finite and the transfer function valid, and sessions and colour maps must read back as written.
#include "app/options.h"
#include "app/camera.h"
#include "app/view/random_script.h"
#include "app/view/script.h"
#include "app/view/tf_editor.h"
#include "app/session_file.h"
#include "core/text_file.h"
#include "renderer/transfer_function.h"

#include <fuzzer/FuzzedDataProvider.h>
#include <glm/geometric.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

namespace {

void require(bool ok, const std::string& what, int line) {
    if (ok) return;
    std::fprintf(stderr, "fuzz_view_actions: script line %d: %s\n", line, what.c_str());
    std::abort();
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string dir = "/tmp/shellmarch_fuzz_view_" + std::to_string(getpid());
    std::filesystem::create_directories(dir);
    FuzzedDataProvider bytes(data, size);
    // Two fields, one of a small range, over a mesh of the flange's timesteps.
    sm::ScriptDataset d{{"T", "p"}, {{{20.0, 600.0}}, {{-1e-3, 2e-3}}}, 11, bytes.ConsumeBool(), dir};
    const std::string script = sm::random_script(d, bytes.remaining_bytes() / 3 + 1,
                                                 [&](uint32_t n) { return bytes.ConsumeIntegralInRange<uint32_t>(0, n - 1); });
    std::ofstream(dir + "/script.txt") << script;

    sm::SessionFile state;
    const sm::CameraPose home = sm::default_pose(glm::vec3(-1.0f), glm::vec3(2.0f));
    state.view = home;
    state.field = "T";
    state.dt = 0.01f;  // as the viewer sets it from the mesh: a session needs it positive
    // The shown field's function, made on first use as viewer.cpp's shown_tf makes it.
    auto shown_tf = [&]() -> sm::TransferFunction& {
        auto field = std::find(d.fields.begin(), d.fields.end(), state.field) - d.fields.begin();
        if (!state.tfs.count(state.field)) state.tfs[state.field] = sm::default_transfer_function(d.ranges[field][0], d.ranges[field][1]);
        return state.tfs[state.field];
    };
    for (const sm::ScriptAction& a : sm::read_script(dir + "/script.txt")) {
        const std::string& verb = a.verb;
        sm::TransferFunction& tf = shown_tf();
        if (verb == "orbit") state.view = sm::orbit(state.view, float(a.number(0)), float(a.number(1)));
        if (verb == "spin") state.view = sm::orbit(state.view, float(a.number(0) * a.number(1)), 0.0f);
        if (verb == "pan") state.view = sm::pan(state.view, float(a.number(0)), float(a.number(1)));
        if (verb == "zoom") state.view = sm::zoom(state.view, float(a.number(0)));
        if (verb == "reset-view") state.view = home;
        if (verb == "field") state.field = a.words[0];
        if (verb == "timestep") {
            require(a.number(0) >= 0 && a.number(0) < d.timesteps && a.number(0) == std::floor(a.number(0)), "a timestep the mesh lacks", a.line);
            state.timestep = int(a.number(0));
        }
        if (verb == "preset") tf = sm::apply_preset(tf, a.words[0]);
        if (verb == "opacity-point") sm::add_opacity_point(tf, float(a.number(0)), float(a.number(1)));
        if (verb == "opacity-scale") state.opacity_scale = float(std::max(0.0, a.number(0)));
        if (verb == "range") {
            require(a.number(1) > a.number(0), "range: LO is not below HI", a.line);
            tf = sm::rescale(tf, a.number(0), a.number(1));
        }
        if (verb == "compositor") state.compositor = sm::parse_compositor(a.words[0], "compositor");
        if (verb == "shading") state.shading.model = a.words[0] == "phong" ? sm::SM_SHADING_PHONG : sm::SM_SHADING_NONE;
        if (verb == "shadows") state.shading.shadows = a.words[0] == "on";
        if (verb == "light") sm::parse_light(a.words[0], state.shading, "light");
        if (verb == "ao") state.shading.ao_rays = sm::checked_ao_rays(a.number(0), "ao");
        if (verb == "ao-radius") state.shading.ao_radius = sm::checked_length(a.number(0), "ao-radius");
        if (verb == "shadow-step") state.shading.shadow_step = sm::checked_shadow_step(a.number(0), "shadow-step");
        if (verb == "save-session") sm::write_session_file(state, a.words[0]);
        if (verb == "load-session") {
            const std::string saved = sm::read_text_file(a.words[0], "the session");
            state = sm::read_session_file(a.words[0]);
            sm::write_session_file(state, a.words[0]);
            require(sm::read_text_file(a.words[0], "the session") == saved, "the session does not read back as written", a.line);
        }
        if (verb == "export-tf") sm::write_transfer_function(tf, a.words[0]);
        if (verb == "import-tf") {
            tf = sm::read_transfer_function(a.words[0]);
            require(sm::transfer_function_json(tf) == sm::read_text_file(a.words[0], "the colour map"),
                    "the colour map does not read back as written", a.line);
        }
        const sm::CameraPose& v = state.view;
        require(finite(v.eye) && finite(v.look) && finite(v.up) && glm::length(v.eye - v.look) > 0.0f, "the camera is not finite", a.line);
        // After each change to the shown function (its table is 4096 samples, too slow for every
        // line): transfer_function_json checks it, and the table is what a frame renders with.
        static const std::set<std::string> tf_verbs = {"field", "preset", "opacity-point", "opacity-scale", "range", "load-session", "import-tf"};
        if (!tf_verbs.count(verb)) continue;
        shown_tf();
        const sm::TransferFunction shown = sm::shown_transfer_function(state);
        sm::transfer_function_json(shown);
        for (const glm::vec4& e : sm::tabulate(shown).entries)
            require(std::isfinite(e.r) && std::isfinite(e.g) && std::isfinite(e.b) && std::isfinite(e.a), "the table is not finite", a.line);
    }
    return 0;
}
