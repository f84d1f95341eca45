#include "app/options.h"

#include "core/errors.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sm {
namespace {

// In double: a camera beside a mesh at UTM coordinates, or a range over pressure near 1e5, needs
// more digits than a float holds.
std::vector<double> numbers(const std::string& option, const std::string& text, char sep, size_t count) {
    std::vector<double> v;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, sep)) {
        double x = 0.0;
        try {
            size_t used = 0;
            x = std::stod(item, &used);
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::out_of_range&) {
            throw InputError(option + ": '" + item + "' is out of range");
        } catch (const std::exception&) {
            throw InputError(option + ": '" + item + "' is not a number");
        }
        if (!std::isfinite(x)) throw InputError(option + ": '" + item + "' is not a finite number");
        v.push_back(x);
    }
    if (v.size() != count) throw InputError(option + ": expected " + std::to_string(count) + " numbers in '" + text + "'");
    return v;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, sep)) parts.push_back(item);
    return parts;
}

}  // namespace

void parse_size(const std::string& text, uint& width, uint& height, const std::string& name) {
    auto size = numbers(name, text, 'x', 2);
    if (size[0] < 1 || size[1] < 1 || size[0] > 16384 || size[1] > 16384 || size[0] != std::floor(size[0]) ||
        size[1] != std::floor(size[1]))
        throw InputError(name + ": expected WxH with whole numbers from 1 to 16384, got '" + text + "'");
    width = uint(size[0]);
    height = uint(size[1]);
}

void parse_window_size(const std::string& text, uint& width, uint& height, const std::string& name) {
    unsigned w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 400 || h < 200 || w > 16384 || h > 16384)
        throw InputError(name + ": expected WxH, at least 400x200 (the panel takes up to 330 on the left) and at most 16384 "
                                "each way, got '" + text + "'");
    width = w;
    height = h;
}

CameraPose parse_camera(const std::string& text, const std::string& name) {
    std::vector<std::string> parts = split(text, ':');
    if (parts.size() != 4) throw InputError(name + ": expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got '" + text + "'");
    CameraPose v;
    auto e = numbers(name + " eye", parts[0], ',', 3), l = numbers(name + " look-at", parts[1], ',', 3),
         u = numbers(name + " up", parts[2], ',', 3);
    v.eye = {e[0], e[1], e[2]};
    v.look = {l[0], l[1], l[2]};
    v.up = {u[0], u[1], u[2]};
    v.fovy_deg = numbers(name + " fovy", parts[3], ',', 1)[0];
    check_view(v, name);
    return v;
}

Fragments parse_fragments(const std::string& text, const std::string& name) {
    Fragments f;
    if (text == "two-pass") {
        f.list_mode = SM_LISTS_STORE;
        return f;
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
        throw InputError(name + ": expected two-pass or fixed:K:drop|merge with 1 <= K <= 1024, got '" + text + "'");
    f.capacity = uint(capacity);
    f.list_mode = policy == "drop" ? SM_LISTS_FIXED_DROP : SM_LISTS_FIXED_MERGE;
    return f;
}

std::string fragments_name(Fragments f) {
    if (f.list_mode == SM_LISTS_STORE) return "two-pass";
    return "fixed:" + std::to_string(f.capacity) + (f.list_mode == SM_LISTS_FIXED_DROP ? ":drop" : ":merge");
}

Compositor parse_compositor(const std::string& text, const std::string& name) {
    if (text != "deep" && text != "single") throw InputError(name + ": expected deep or single, got '" + text + "'");
    return text == "single" ? Compositor::Single : Compositor::Deep;
}

const char* compositor_name(Compositor c) { return c == Compositor::Single ? "single" : "deep"; }

uint parse_shading_model(const std::string& text, const std::string& name) {
    if (text != "none" && text != "phong") throw InputError(name + ": expected none or phong, got '" + text + "'");
    return text == "phong" ? SM_SHADING_PHONG : SM_SHADING_NONE;
}

void parse_phong(const std::string& text, Shading& s, const std::string& name) {
    auto phong = numbers(name, text, ',', 4);
    s.ambient = checked_phong(phong[0], 1.0, name + " ambient");
    s.diffuse = checked_phong(phong[1], 1.0, name + " diffuse");
    s.specular = checked_phong(phong[2], 1.0, name + " specular");
    s.shininess = checked_phong(phong[3], 1000.0, name + " shininess");
}

void parse_light(const std::string& text, Shading& s, const std::string& name) {
    glm::dvec3 light(0.0);
    const bool point = text.rfind("point:", 0) == 0;
    if (text != "headlight") {
        auto l = numbers(name, point ? text.substr(6) : text, ',', 3);
        light = {l[0], l[1], l[2]};
        if (!point && light == glm::dvec3(0.0)) throw InputError(name + ": expected headlight, x,y,z toward the light or point:x,y,z, not 0,0,0");
    }
    s.light = light;  // only once it is known good: a viewer's light stays as it was on a bad script line
    s.point_light = point;
}

glm::vec3 parse_background(const std::string& text, const std::string& name) {
    auto bg = numbers(name, text, ',', 3);
    glm::vec3 c(bg[0], bg[1], bg[2]);
    check_background(c, name);
    return c;
}

glm::dvec2 parse_tf_range(const std::string& text, const std::string& name) {
    auto r = numbers(name, text, ',', 2);
    if (!(r[1] > r[0])) throw InputError(name + ": expected lo,hi with lo < hi");
    if (std::max(-r[0], r[1]) > double(std::numeric_limits<float>::max()))
        throw InputError(name + ": lo and hi must lie within a float's range, +-3.4e38");
    return {r[0], r[1]};
}

std::vector<int> parse_timesteps(const std::string& text, const std::string& name) {
    std::vector<long> v;
    for (const std::string& p : split(text, ':')) {
        try {
            size_t used = 0;
            long x = std::stol(p, &used);
            if (used != p.size() || x < 0) throw std::invalid_argument(p);
            v.push_back(x);
        } catch (const std::exception&) {
            v.clear();
            break;
        }
    }
    if ((v.size() != 2 && v.size() != 3) || v[0] > v[1] || (v.size() == 3 && v[2] < 1) || v[1] > 1000000)
        throw InputError(name + ": expected a:b or a:b:step with 0 <= a <= b and step >= 1, got '" + text + "'");
    std::vector<int> steps;
    for (long t = v[0]; t <= v[1]; t += v.size() == 3 ? v[2] : 1) steps.push_back(int(t));
    return steps;
}

float checked_phong(double x, double most, const std::string& name) {
    if (!(x >= 0.0 && x <= most)) throw InputError(name + ": must be between 0 and " + shortest(most) + ", got " + shortest(x));
    return float(x);
}

void check_view(const CameraPose& v, const std::string& name) {
    if (!(v.fovy_deg > 0.0f && v.fovy_deg < 180.0f)) throw InputError(name + ": fovy must be between 0 and 180 degrees");
    glm::dvec3 f = v.look - v.eye;
    if (glm::length(f) == 0.0) throw InputError(name + ": the eye and the look-at point are the same");
    if (glm::length(glm::cross(f, v.up)) == 0.0) throw InputError(name + ": the up vector is parallel to the view direction");
}

void check_background(glm::vec3 c, const std::string& name) {
    for (float x : {c.x, c.y, c.z})
        if (!(x >= 0.0f && x <= 1.0f)) throw InputError(name + ": each of r, g, b must be between 0 and 1");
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

float checked_shadow_step(double f, const std::string& name) {
    if (!(f >= 1.0 && f <= SM_MAX_SHADOW_STEP))
        throw InputError(name + ": expected 1 to " + std::to_string(int(SM_MAX_SHADOW_STEP)) + " sample spacings, got " + shortest(f));
    return float(f);
}

std::string shortest(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", x);
    return text;
}

}  // namespace sm
