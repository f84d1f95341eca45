#include "renderer/transfer_function.h"

#include "renderer/mesh/dataset.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

namespace sm {
namespace {

// Piecewise linear through (x, value) pairs, clamped outside.
template <class P, class Get>
auto piecewise(const std::vector<P>& points, double x, Get value) -> decltype(value(points.front())) {
    if (x <= points.front().x) return value(points.front());
    if (x >= points.back().x) return value(points.back());
    auto hi = std::upper_bound(points.begin(), points.end(), x, [](double v, const auto& p) { return v < p.x; });
    auto lo = hi - 1;
    double span = double(hi->x) - double(lo->x);
    float f = span > 0 ? float((x - lo->x) / span) : 0.0f;
    return value(*lo) * (1.0f - f) + value(*hi) * f;
}

void check(const TransferFunction& tf, const std::string& where) {
    if (tf.rgb.empty()) throw InputError(where + ": the colour map has no RGBPoints");
    if (tf.opacity.empty()) throw InputError(where + ": the colour map has no opacity Points");
    for (size_t i = 1; i < tf.rgb.size(); ++i)
        if (tf.rgb[i].x < tf.rgb[i - 1].x) throw InputError(where + ": RGBPoints are not sorted by x");
    for (size_t i = 1; i < tf.opacity.size(); ++i)
        if (tf.opacity[i].x < tf.opacity[i - 1].x) throw InputError(where + ": opacity Points are not sorted by x");
}

}  // namespace

TransferFunction default_transfer_function(double lo, double hi) {
    if (!(hi > lo)) hi = lo + 1.0;
    auto at = [&](double u) { return float(lo + u * (hi - lo)); };
    TransferFunction tf;
    tf.rgb = {{at(0.0), 0.231373f, 0.298039f, 0.752941f}, {at(0.5), 0.865003f, 0.865003f, 0.865003f},
              {at(1.0), 0.705882f, 0.0156863f, 0.14902f}};
    tf.opacity = {{at(0.0), 0.0f}, {at(1.0), 1.0f}};
    return tf;
}

TransferFunction read_transfer_function(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the transfer function");
    nlohmann::json j;
    try {
        in >> j;
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": not valid JSON (" + e.what() + ")");
    }
    if (j.is_array()) {
        if (j.empty()) throw InputError(path + ": no colour map in the file");
        j = j[0];
    }
    if (!j.is_object() || !j.contains("RGBPoints")) throw InputError(path + ": no RGBPoints: not a ParaView colour map");
    TransferFunction tf;
    try {
        std::vector<double> rgb = j["RGBPoints"].get<std::vector<double>>();
        if (rgb.size() % 4 != 0 || rgb.empty()) throw InputError(path + ": RGBPoints must hold x, r, g, b quadruples");
        for (size_t i = 0; i < rgb.size(); i += 4) tf.rgb.emplace_back(rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]);
        if (j.contains("Points")) {
            std::vector<double> op = j["Points"].get<std::vector<double>>();
            if (op.size() % 4 != 0 || op.empty()) throw InputError(path + ": Points must hold x, a, midpoint, sharpness quadruples");
            for (size_t i = 0; i < op.size(); i += 4) tf.opacity.emplace_back(op[i], op[i + 1]);
        } else {
            tf.opacity = {{tf.rgb.front().x, 0.0f}, {tf.rgb.back().x, 1.0f}};
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": RGBPoints and Points must be arrays of numbers (" + e.what() + ")");
    }
    check(tf, path);
    return tf;
}

void write_transfer_function(const TransferFunction& tf, const std::string& path) {
    std::vector<double> rgb, op;
    for (const auto& p : tf.rgb) rgb.insert(rgb.end(), {p.x, p.y, p.z, p.w});
    for (const auto& p : tf.opacity) op.insert(op.end(), {p.x, p.y, 0.5, 0.0});
    nlohmann::json j = nlohmann::json::array({{{"Name", "shellmarch"}, {"ColorSpace", "RGB"}, {"RGBPoints", rgb}, {"Points", op}}});
    std::ofstream out(path);
    out << j.dump(2) << "\n";
    if (!out) throw InputError(path + ": cannot write the transfer function");
}

TransferFunction rescale(const TransferFunction& tf, double lo, double hi) {
    double a = std::min(tf.rgb.front().x, tf.opacity.front().x), b = std::max(tf.rgb.back().x, tf.opacity.back().x);
    double scale = b > a ? (hi - lo) / (b - a) : 0.0;
    TransferFunction out = tf;
    for (auto& p : out.rgb) p.x = float(lo + (p.x - a) * scale);
    for (auto& p : out.opacity) p.x = float(lo + (p.x - a) * scale);
    return out;
}

glm::vec4 evaluate(const TransferFunction& tf, double x) {
    glm::vec3 c = piecewise(tf.rgb, x, [](const glm::vec4& p) { return glm::vec3(p.y, p.z, p.w); });
    float a = piecewise(tf.opacity, x, [](const glm::vec2& p) { return p.y; });
    return {c, a};
}

TransferTable tabulate(const TransferFunction& tf) {
    TransferTable t;
    t.lo = std::min(tf.rgb.front().x, tf.opacity.front().x);
    t.hi = std::max(tf.rgb.back().x, tf.opacity.back().x);
    if (!(t.hi > t.lo)) t.hi = t.lo + 1.0f;
    for (unsigned i = 0; i < SM_TF_SIZE; ++i)
        t.entries[i] = evaluate(tf, t.lo + (double(t.hi) - t.lo) * i / (SM_TF_SIZE - 1));
    return t;
}

}  // namespace sm
