#include "app/view_state.h"

#include "renderer/mesh/dataset.h"
#include "renderer/text_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <sstream>

namespace sm {
namespace {

nlohmann::json vec(glm::vec3 v) { return {v.x, v.y, v.z}; }

// A JSON number as a T, refused unless it is finite, fits T and, for an integer T, is whole:
// converting 2e47 to an int is undefined (found by tests/fuzz/fuzz_session).
template <class T>
T checked(const nlohmann::json& v, const std::string& what) {
    constexpr bool whole = std::is_integral_v<T>;
    if (!v.is_number()) throw InputError(what + " must be a number");
    double x = v.get<double>();
    if (!std::isfinite(x) || x < double(std::numeric_limits<T>::lowest()) || x > double(std::numeric_limits<T>::max()) ||
        (whole && x != std::floor(x)))
        throw InputError(what + " must be a " + (whole ? "whole number" : "number") + " that fits, not " + v.dump());
    return T(x);
}

glm::vec3 vec(const nlohmann::json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3) throw InputError(where + ": expected three numbers");
    return {checked<float>(j[0], where + "[0]"), checked<float>(j[1], where + "[1]"), checked<float>(j[2], where + "[2]")};
}

template <class T>
T number(const nlohmann::json& j, const char* key, const std::string& path) {
    if (!j.contains(key)) throw InputError(path + ": '" + key + "' must be a number");
    return checked<T>(j[key], path + ": '" + key + "'");
}

}  // namespace

void check_shading(const Shading& s, const std::string& where) {
    for (float w : {s.ambient, s.diffuse, s.specular})
        if (!(w >= 0.0f && w <= 1.0f)) throw InputError(where + ": ambient, diffuse and specular must each be between 0 and 1");
    if (!(s.shininess >= 0.0f && s.shininess <= 1000.0f)) throw InputError(where + ": shininess must be between 0 and 1000");
    if (!std::isfinite(s.light.x) || !std::isfinite(s.light.y) || !std::isfinite(s.light.z))
        throw InputError(where + ": the light's " + (s.point_light ? "position" : "direction") + " must be finite");
    checked_ao_rays(s.ao_rays, where + ": ao_rays");
    if (s.ao_radius != 0.0f) checked_length(s.ao_radius, where + ": ao_radius (0: the default)");
    checked_shadow_step(s.shadow_step, where + ": shadow_step");
}

uint checked_ao_rays(double n, const std::string& name) {
    if (!(n >= 0.0 && n <= SM_MAX_AO_RAYS && n == std::floor(n)))
        throw InputError(name + ": expected 0 to " + std::to_string(SM_MAX_AO_RAYS) + " rays, got " + shortest(n));
    return uint(n);
}

float checked_length(double x, const std::string& name) {
    if (!(x > 0.0 && std::isnormal(float(x))))
        throw InputError(name + ": must be a positive number of world units that a float holds, got " + shortest(x));
    return float(x);
}

std::string shortest(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", x);
    return text;
}

float checked_shadow_step(double f, const std::string& name) {
    if (!(f >= 1.0 && f <= SM_MAX_SHADOW_STEP))
        throw InputError(name + ": expected 1 to " + std::to_string(int(SM_MAX_SHADOW_STEP)) + " sample spacings, got " + shortest(f));
    return float(f);
}

void parse_fragments(const std::string& text, FrameSettings& s) {
    if (text == "two-pass") {
        s.list_mode = SM_LISTS_STORE;
        return;
    }
    std::stringstream in(text);
    std::string kind, k, policy;
    std::getline(in, kind, ':');
    std::getline(in, k, ':');
    std::getline(in, policy);
    int capacity = 0;
    try {
        size_t used = 0;
        capacity = std::stoi(k, &used);
        if (used != k.size()) capacity = 0;
    } catch (const std::exception&) {
    }
    if (kind != "fixed" || capacity < 1 || capacity > 1024 || (policy != "drop" && policy != "merge"))
        throw InputError("--fragments: expected two-pass or fixed:K:drop|merge with 1 <= K <= 1024, got '" + text + "'");
    s.capacity = uint(capacity);
    s.list_mode = policy == "drop" ? SM_LISTS_FIXED_DROP : SM_LISTS_FIXED_MERGE;
}

ViewState read_view_state(const std::string& path) {
    nlohmann::json j = parse_json(read_text_file(path, "a session file"), path);
    if (!j.is_object() || !j.contains("shellmarch_session")) throw InputError(path + ": not a shellmarch session file");
    ViewState s;
    try {
        const nlohmann::json& c = j.at("camera");
        s.view.eye = vec(c.at("eye"), path + ": camera.eye");
        s.view.look = vec(c.at("look_at"), path + ": camera.look_at");
        s.view.up = vec(c.at("up"), path + ": camera.up");
        s.view.fovy_deg = number<float>(c, "fovy_deg", path + ": camera");
        s.field = j.at("field").get<std::string>();
        s.timestep = number<int>(j, "timestep", path);
        const nlohmann::json& size = j.at("size");
        s.width = checked<uint>(size.at(0), path + ": size[0]");
        s.height = checked<uint>(size.at(1), path + ": size[1]");
        s.dt = number<float>(j, "dt", path);
        s.unit_distance = number<float>(j, "unit_distance", path);
        s.fragments = j.at("fragments").get<std::string>();
        s.compositor = j.at("compositor").get<std::string>();
        s.background = vec(j.at("background"), path + ": background");
        s.opacity_scale = number<float>(j, "opacity_scale", path);
        if (j.contains("shading")) {
            const nlohmann::json& sh = j.at("shading");
            const std::string where = path + ": shading";
            std::string model = sh.at("model").get<std::string>();
            if (model != "none" && model != "phong") throw InputError(where + ": model must be none or phong, not '" + model + "'");
            s.shading.model = model == "phong" ? SM_SHADING_PHONG : SM_SHADING_NONE;
            s.shading.ambient = number<float>(sh, "ambient", where);
            s.shading.diffuse = number<float>(sh, "diffuse", where);
            s.shading.specular = number<float>(sh, "specular", where);
            s.shading.shininess = number<float>(sh, "shininess", where);
            s.shading.light = vec(sh.at("light"), where + ".light");
            // Optional: sessions saved before shadows and point lights have neither.
            s.shading.point_light = sh.value("point_light", false);
            s.shading.shadows = sh.value("shadows", false);
            s.shading.ao_rays = sh.value("ao_rays", 0u);
            s.shading.ao_radius = sh.value("ao_radius", 0.0f);
            s.shading.shadow_step = sh.value("shadow_step", Shading{}.shadow_step);
            check_shading(s.shading, where);
        }
        for (const auto& [field, tf] : j.at("transfer_functions").items())
            s.tfs[field] = parse_transfer_function(tf, path + ": transfer_functions." + field);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": a session needs camera (eye, look_at, up, fovy_deg), field, timestep, size, dt, "
                         "unit_distance, fragments, compositor, background, opacity_scale and transfer_functions (" +
                         e.what() + ")");
    }
    if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384) throw InputError(path + ": size must be 1 to 16384 each way");
    if (!(s.dt > 0) || !(s.unit_distance > 0)) throw InputError(path + ": dt and unit_distance must be positive");
    if (!(s.opacity_scale >= 0)) throw InputError(path + ": opacity_scale must not be negative");
    if (s.timestep < 0) throw InputError(path + ": timestep must not be negative");
    if (s.compositor != "deep" && s.compositor != "single") throw InputError(path + ": compositor must be deep or single");
    FrameSettings check;
    try {
        parse_fragments(s.fragments, check);
    } catch (const InputError& e) {
        throw InputError(path + ": " + e.what());
    }
    if (!s.tfs.count(s.field)) throw InputError(path + ": no transfer function for the field '" + s.field + "'");
    return s;
}

void write_view_state(const ViewState& s, const std::string& path) {
    nlohmann::json tfs = nlohmann::json::object();
    for (const auto& [field, tf] : s.tfs) tfs[field] = nlohmann::json::parse(transfer_function_json(tf))[0];
    nlohmann::json j = {{"shellmarch_session", 1},
                        {"camera", {{"eye", vec(s.view.eye)}, {"look_at", vec(s.view.look)}, {"up", vec(s.view.up)}, {"fovy_deg", s.view.fovy_deg}}},
                        {"field", s.field},
                        {"timestep", s.timestep},
                        {"size", {s.width, s.height}},
                        {"dt", s.dt},
                        {"unit_distance", s.unit_distance},
                        {"fragments", s.fragments},
                        {"compositor", s.compositor},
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

TransferFunction shown_transfer_function(const ViewState& s) {
    TransferFunction tf = s.tfs.at(s.field);
    for (OpacityPoint& p : tf.opacity) p.y = std::min(1.0f, p.y * s.opacity_scale);
    return tf;
}

}  // namespace sm
