#include "app/session_file.h"

#include "core/errors.h"
#include "core/text_file.h"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <sstream>

namespace sm {
namespace {

template <class T>
nlohmann::json vec(glm::vec<3, T> v) {
    return {v.x, v.y, v.z};
}

// Where a value sits in a session file, as messages name it: the file, then the keys down to
// it (s.json: "shading"."ao_rays").
struct Where {
    std::string file, keys;
    Where operator[](const std::string& key) const { return {file, keys + (keys.empty() ? "" : ".") + "\"" + key + "\""}; }
    std::string name() const { return file + ": " + keys; }
};

// A JSON number as a T, refused unless it is finite, fits T and, for an integer T, is whole:
// converting 2e47 to an int is undefined (found by tests/fuzz/fuzz_session).
template <class T>
T checked(const nlohmann::json& v, const std::string& what) {
    constexpr bool whole = std::is_integral_v<T>;
    if (!v.is_number()) throw InputError(what + ": must be a number");
    double x = v.get<double>();
    if (!std::isfinite(x) || x < double(std::numeric_limits<T>::lowest()) || x > double(std::numeric_limits<T>::max()) ||
        (whole && x != std::floor(x)))
        throw InputError(what + ": must be a " + (whole ? "whole number" : "number") + " that fits, not " + v.dump());
    return T(x);
}

// j[key], of the kind each asks for, or InputError naming the key: missing, or of another kind.
const nlohmann::json& member(const nlohmann::json& j, const char* key, const Where& at) {
    auto it = j.find(key);
    if (it == j.end()) throw InputError(at[key].name() + ": missing");
    return *it;
}

const nlohmann::json& object(const nlohmann::json& j, const char* key, const Where& at) {
    const nlohmann::json& v = member(j, key, at);
    if (!v.is_object()) throw InputError(at[key].name() + ": must be an object");
    return v;
}

std::string text(const nlohmann::json& j, const char* key, const Where& at) {
    const nlohmann::json& v = member(j, key, at);
    if (!v.is_string()) throw InputError(at[key].name() + ": must be a string");
    return v.get<std::string>();
}

template <class T>
T number(const nlohmann::json& j, const char* key, const Where& at) {
    return checked<T>(member(j, key, at), at[key].name());
}

bool flag(const nlohmann::json& j, const char* key, const Where& at) {
    const nlohmann::json& v = member(j, key, at);
    if (!v.is_boolean()) throw InputError(at[key].name() + ": must be true or false");
    return v.get<bool>();
}

// Positions in double (a camera beside a mesh at UTM coordinates), colours in float.
template <class T = double>
glm::vec<3, T> vec(const nlohmann::json& j, const char* key, const Where& at) {
    const nlohmann::json& v = member(j, key, at);
    const std::string name = at[key].name();
    if (!v.is_array() || v.size() != 3) throw InputError(name + ": expected three numbers");
    return {checked<T>(v[0], name + "[0]"), checked<T>(v[1], name + "[1]"), checked<T>(v[2], name + "[2]")};
}

// The optional shading block: sessions saved before shadows and point lights have neither key.
Shading read_shading(const nlohmann::json& j, const Where& at) {
    Shading s;
    std::string model = text(j, "model", at);
    if (model != "none" && model != "phong") throw InputError(at["model"].name() + ": must be none or phong, not '" + model + "'");
    s.model = model == "phong" ? SM_SHADING_PHONG : SM_SHADING_NONE;
    s.ambient = checked_phong(number<double>(j, "ambient", at), 1.0, at["ambient"].name());
    s.diffuse = checked_phong(number<double>(j, "diffuse", at), 1.0, at["diffuse"].name());
    s.specular = checked_phong(number<double>(j, "specular", at), 1.0, at["specular"].name());
    s.shininess = checked_phong(number<double>(j, "shininess", at), 1000.0, at["shininess"].name());
    s.light = vec(j, "light", at);
    if (j.contains("point_light")) s.point_light = flag(j, "point_light", at);
    if (j.contains("shadows")) s.shadows = flag(j, "shadows", at);
    if (j.contains("ao_rays")) s.ao_rays = checked_ao_rays(number<double>(j, "ao_rays", at), at["ao_rays"].name());
    if (j.contains("ao_radius")) s.ao_radius = number<float>(j, "ao_radius", at);
    if (s.ao_radius != 0.0f) checked_length(s.ao_radius, at["ao_radius"].name() + " (0: the default)");
    if (j.contains("shadow_step")) s.shadow_step = checked_shadow_step(number<double>(j, "shadow_step", at), at["shadow_step"].name());
    return s;
}

}  // namespace

SessionFile read_session_file(const std::string& path) {
    nlohmann::json j = parse_json(read_text_file(path, "a session file"), path);
    if (!j.is_object() || !j.contains("shellmarch_session")) throw InputError(path + ": not a shellmarch session file");
    const Where at{path, ""};
    SessionFile s;
    const nlohmann::json& c = object(j, "camera", at);
    s.view.eye = vec(c, "eye", at["camera"]);
    s.view.look = vec(c, "look_at", at["camera"]);
    s.view.up = vec(c, "up", at["camera"]);
    s.view.fovy_deg = number<float>(c, "fovy_deg", at["camera"]);
    check_view(s.view, at["camera"].name());
    s.field = text(j, "field", at);
    s.timestep = number<int>(j, "timestep", at);
    if (s.timestep < 0) throw InputError(at["timestep"].name() + ": must not be negative");
    const nlohmann::json& size = member(j, "size", at);
    if (!size.is_array() || size.size() != 2) throw InputError(at["size"].name() + ": expected the width and the height");
    s.width = checked<uint>(size[0], at["size"].name() + "[0]");
    s.height = checked<uint>(size[1], at["size"].name() + "[1]");
    if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384) throw InputError(at["size"].name() + ": must be 1 to 16384 each way");
    s.dt = checked_length(number<double>(j, "dt", at), at["dt"].name());
    s.unit_distance = checked_length(number<double>(j, "unit_distance", at), at["unit_distance"].name());
    s.fragments = parse_fragments(text(j, "fragments", at), at["fragments"].name());
    const std::string compositor = text(j, "compositor", at);
    if (compositor != "deep" && compositor != "single") throw InputError(at["compositor"].name() + ": must be deep or single");
    s.compositor = parse_compositor(compositor, at["compositor"].name());
    s.background = vec<float>(j, "background", at);
    check_background(s.background, at["background"].name());
    s.opacity_scale = number<float>(j, "opacity_scale", at);
    if (!(s.opacity_scale >= 0)) throw InputError(at["opacity_scale"].name() + ": must not be negative");
    if (j.contains("shading")) s.shading = read_shading(object(j, "shading", at), at["shading"]);
    for (const auto& [field, tf] : object(j, "transfer_functions", at).items())
        s.tfs[field] = parse_transfer_function(tf, at["transfer_functions"][field].name());
    if (!s.tfs.count(s.field)) throw InputError(at["transfer_functions"].name() + ": none for the field '" + s.field + "'");
    return s;
}

void write_session_file(const SessionFile& s, const std::string& path) {
    nlohmann::json tfs = nlohmann::json::object();
    for (const auto& [field, tf] : s.tfs) tfs[field] = nlohmann::json::parse(transfer_function_json(tf))[0];
    nlohmann::json j = {{"shellmarch_session", 1},
                        {"camera", {{"eye", vec(s.view.eye)}, {"look_at", vec(s.view.look)}, {"up", vec(s.view.up)}, {"fovy_deg", s.view.fovy_deg}}},
                        {"field", s.field},
                        {"timestep", s.timestep},
                        {"size", {s.width, s.height}},
                        {"dt", s.dt},
                        {"unit_distance", s.unit_distance},
                        {"fragments", fragments_name(s.fragments)},
                        {"compositor", compositor_name(s.compositor)},
                        {"background", vec(s.background)},
                        {"opacity_scale", s.opacity_scale},
                        {"shading",
                         {{"model", s.shading.model == SM_SHADING_PHONG ? "phong" : "none"},
                          {"ambient", s.shading.ambient},
                          {"diffuse", s.shading.diffuse},
                          {"specular", s.shading.specular},
                          {"shininess", s.shading.shininess},
                          {"light", vec(s.shading.light)},
                          {"point_light", s.shading.point_light},
                          {"shadows", s.shading.shadows},
                          {"ao_rays", s.shading.ao_rays},
                          {"ao_radius", s.shading.ao_radius},
                          {"shadow_step", s.shading.shadow_step}}},
                        {"transfer_functions", tfs}};
    write_file(path, j.dump(2) + "\n", "the session file");
}

TransferFunction shown_transfer_function(const SessionFile& s) {
    TransferFunction tf = s.tfs.at(s.field);
    for (OpacityPoint& p : tf.opacity) p.y = std::min(1.0f, p.y * s.opacity_scale);
    return tf;
}

FrameChoices frame_choices(const SessionFile& s) {
    FrameChoices c;
    c.camera = s.view;
    c.width = s.width;
    c.height = s.height;
    c.dt = s.dt;
    c.unit_distance = s.unit_distance;
    c.fragments = s.fragments;
    c.compositor = s.compositor;
    c.background = s.background;
    c.shading = s.shading;
    c.tf = shown_transfer_function(s);
    return c;
}

}  // namespace sm
