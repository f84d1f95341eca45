#include "renderer/transfer_function.h"

#include "core/errors.h"
#include "core/text_file.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sm {
namespace {

enum class Space { rgb, diverging, lab, hsv };

bool parse_space(const std::string& name, Space& space) {
    static const std::pair<const char*, Space> spaces[] = {
        {"RGB", Space::rgb}, {"Diverging", Space::diverging}, {"Lab", Space::lab}, {"HSV", Space::hsv}};
    for (const auto& [n, s] : spaces)
        if (name == n) {
            space = s;
            return true;
        }
    return false;
}

std::string bad_space(const std::string& where, const std::string& name) {
    return where + ": ColorSpace '" + name + "' is not one of RGB, Diverging, Lab and HSV";
}

// sRGB (D65) to CIELAB and back with vtkMath's constants, so that Lab and Diverging maps give
// ParaView's colours.
const glm::dvec3 white{0.9505, 1.0, 1.089};

glm::dvec3 rgb_to_lab(glm::dvec3 c) {
    for (int i = 0; i < 3; ++i) c[i] = c[i] > 0.04045 ? std::pow((c[i] + 0.055) / 1.055, 2.4) : c[i] / 12.92;
    glm::dvec3 f = glm::dvec3(c.r * 0.4124 + c.g * 0.3576 + c.b * 0.1805, c.r * 0.2126 + c.g * 0.7152 + c.b * 0.0722,
                              c.r * 0.0193 + c.g * 0.1192 + c.b * 0.9505) / white;
    for (int i = 0; i < 3; ++i) f[i] = f[i] > 0.008856 ? std::cbrt(f[i]) : 7.787 * f[i] + 16.0 / 116.0;
    return {116.0 * f.y - 16.0, 500.0 * (f.x - f.y), 200.0 * (f.y - f.z)};
}

glm::dvec3 lab_to_rgb(glm::dvec3 lab) {
    double fy = (lab.x + 16.0) / 116.0;
    glm::dvec3 f(lab.y / 500.0 + fy, fy, fy - lab.z / 200.0);
    for (int i = 0; i < 3; ++i) f[i] = f[i] * f[i] * f[i] > 0.008856 ? f[i] * f[i] * f[i] : (f[i] - 16.0 / 116.0) / 7.787;
    f *= white;
    glm::dvec3 c(f.x * 3.2406 - f.y * 1.5372 - f.z * 0.4986, -f.x * 0.9689 + f.y * 1.8758 + f.z * 0.0415,
                 f.x * 0.0557 - f.y * 0.2040 + f.z * 1.0570);
    for (int i = 0; i < 3; ++i) c[i] = c[i] > 0.0031308 ? 1.055 * std::pow(c[i], 1.0 / 2.4) - 0.055 : 12.92 * c[i];
    // Out of gamut: vtkMath scales the brightest channel down to 1 and clips negatives.
    double top = std::max({c.r, c.g, c.b});
    return glm::max(top > 1.0 ? c / top : c, 0.0);
}

glm::dvec3 rgb_to_hsv(glm::dvec3 c) {
    double hi = std::max({c.r, c.g, c.b}), span = hi - std::min({c.r, c.g, c.b});
    if (!(hi > 0.0 && span > 0.0)) return {0.0, 0.0, hi};
    double h = c.r == hi ? (c.g - c.b) / span : c.g == hi ? 2.0 + (c.b - c.r) / span : 4.0 + (c.r - c.g) / span;
    return {h < 0.0 ? h / 6.0 + 1.0 : h / 6.0, span / hi, hi};
}

glm::dvec3 hsv_to_rgb(glm::dvec3 hsv) {
    double h = 6.0 * hsv.x;
    glm::dvec3 hue = glm::clamp(glm::dvec3(std::abs(h - 3.0) - 1.0, 2.0 - std::abs(h - 2.0), 2.0 - std::abs(h - 4.0)), 0.0, 1.0);
    return hsv.z * (hsv.y * hue + (1.0 - hsv.y));
}

// Moreland's diverging maps ("Diverging Color Maps for Scientific Visualization", 2009) as
// vtkColorTransferFunction 9.1 (ParaView 5.11's) interpolates them: in Msh, polar Lab, through
// white between two distinct saturated colours, and spinning an unsaturated end's hue.
glm::dvec3 lab_to_msh(glm::dvec3 lab) {
    double m = glm::length(lab), s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
    return {m, s, s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0};
}

glm::dvec3 msh_to_lab(glm::dvec3 msh) {
    return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z), msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

double hue_for_unsaturated(glm::dvec3 saturated, double unsaturated_m) {
    if (saturated.x >= unsaturated_m - 0.1) return saturated.z;
    double spin = saturated.y * std::sqrt(unsaturated_m * unsaturated_m - saturated.x * saturated.x) /
                  (saturated.x * std::sin(saturated.y));
    return saturated.z > -0.3 * M_PI ? saturated.z + spin : saturated.z - spin;
}

glm::dvec3 diverging(glm::dvec3 a, glm::dvec3 b, double s) {
    glm::dvec3 m1 = lab_to_msh(rgb_to_lab(a)), m2 = lab_to_msh(rgb_to_lab(b));
    double hue_gap = std::abs(m1.z - m2.z);
    if (hue_gap > M_PI) hue_gap = 2.0 * M_PI - hue_gap;
    if (m1.y > 0.05 && m2.y > 0.05 && hue_gap > 0.33 * M_PI) {
        glm::dvec3 mid(std::max({88.0, m1.x, m2.x}), 0.0, 0.0);
        if (s < 0.5) m2 = mid, s = 2.0 * s;
        else m1 = mid, s = 2.0 * s - 1.0;
    }
    if (m1.y < 0.05 && m2.y > 0.05) m1.z = hue_for_unsaturated(m2, m1.x);
    else if (m2.y < 0.05 && m1.y > 0.05) m2.z = hue_for_unsaturated(m1, m2.x);
    return lab_to_rgb(msh_to_lab(glm::mix(m1, m2, s)));
}

glm::dvec3 blend(Space space, glm::dvec3 a, glm::dvec3 b, double s) {
    switch (space) {
    case Space::rgb: return glm::mix(a, b, s);
    case Space::lab: return lab_to_rgb(glm::mix(rgb_to_lab(a), rgb_to_lab(b), s));
    case Space::diverging: return diverging(a, b, s);
    case Space::hsv: {
        glm::dvec3 h1 = rgb_to_hsv(a), h2 = rgb_to_hsv(b);
        // The short way round the hue circle, as with vtkColorTransferFunction's HSVWrap (on).
        if (std::abs(h1.x - h2.x) > 0.5) (h1.x > h2.x ? h1.x : h2.x) -= 1.0;
        glm::dvec3 h = glm::mix(h1, h2, s);
        if (h.x < 0.0) h.x += 1.0;
        return hsv_to_rgb(h);
    }
    }
    return a;
}

// vtkPiecewiseFunction's curve from a to b at fraction s: s moved so that a's midpoint maps to
// one half, then linear (sharpness 0), a step (sharpness 1), or between them a Hermite curve
// flatter at the ends and steeper in the middle as sharpness grows.
double opacity_between(const OpacityPoint& a, const OpacityPoint& b, double s) {
    double mid = std::clamp(double(a.midpoint), 0.00001, 0.99999), sharp = a.sharpness;
    s = s < mid ? 0.5 * s / mid : 0.5 + 0.5 * (s - mid) / (1.0 - mid);
    if (sharp > 0.99) return s < 0.5 ? a.y : b.y;
    if (sharp < 0.01) return (1.0 - s) * a.y + s * b.y;
    double power = 1.0 + 10.0 * sharp;
    if (s < 0.5) s = 0.5 * std::pow(2.0 * s, power);
    else if (s > 0.5) s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), power);
    double ss = s * s, sss = ss * s, slope = (1.0 - sharp) * (double(b.y) - a.y);
    double v = (2 * sss - 3 * ss + 1) * a.y + (3 * ss - 2 * sss) * b.y + (sss - 2 * ss + s) * slope + (sss - ss) * slope;
    return std::clamp(v, double(std::min(a.y, b.y)), double(std::max(a.y, b.y)));
}

// between(a, b, s) for the points a, b around x, s being x's fraction of the way from a to b;
// outside the points, the nearest one's value. A point ends the segment before it, as in VTK's
// GetTable, so at a repeated x the first of the repeats holds.
template <class P, class Value, class Between>
auto piecewise(const std::vector<P>& points, double x, Value value, Between between) {
    if (x <= points.front().x) return value(points.front());
    if (x > points.back().x) return value(points.back());
    auto b = std::lower_bound(points.begin(), points.end(), x, [](const P& p, double v) { return p.x < v; });
    auto a = b - 1;
    return between(*a, *b, (x - a->x) / (double(b->x) - a->x));
}

glm::dvec3 colour_of(const glm::dvec4& p) { return {p.y, p.z, p.w}; }

bool unit(double v) { return v >= 0.0 && v <= 1.0; }  // false for NaN

// Within a float's range, as the renderer's table needs (FrameParams::tf_scale).
bool finite_float(double x) { return std::abs(x) <= double(std::numeric_limits<float>::max()); }

void check(const TransferFunction& tf, const std::string& where) {
    Space space;
    if (!parse_space(tf.color_space, space)) throw InputError(bad_space(where, tf.color_space));
    if (tf.rgb.empty()) throw InputError(where + ": the colour map has no RGBPoints");
    if (tf.opacity.empty()) throw InputError(where + ": the colour map has no opacity Points");
    if (!unit(tf.nan_color.r) || !unit(tf.nan_color.g) || !unit(tf.nan_color.b))
        throw InputError(where + ": NanColor's r, g and b must lie within [0, 1]");
    for (size_t i = 0; i < tf.rgb.size(); ++i) {
        const glm::dvec4& p = tf.rgb[i];
        std::string point = where + ": RGBPoints point " + std::to_string(i + 1);
        if (!finite_float(p.x)) throw InputError(point + " has an x that is not a finite float");
        if (!unit(p.y) || !unit(p.z) || !unit(p.w)) throw InputError(point + " has r, g or b outside [0, 1]");
        if (i > 0 && p.x < tf.rgb[i - 1].x) throw InputError(where + ": RGBPoints are not sorted by x");
    }
    for (size_t i = 0; i < tf.opacity.size(); ++i) {
        const OpacityPoint& p = tf.opacity[i];
        std::string point = where + ": opacity Points point " + std::to_string(i + 1);
        if (!finite_float(p.x)) throw InputError(point + " has an x that is not a finite float");
        if (!unit(p.y)) throw InputError(point + " has an opacity outside [0, 1]");
        if (!unit(p.midpoint) || !unit(p.sharpness)) throw InputError(point + " has a midpoint or sharpness outside [0, 1]");
        if (i > 0 && p.x < tf.opacity[i - 1].x) throw InputError(where + ": opacity Points are not sorted by x");
    }
}

// The shortest decimal that reads back as the same float, so that written files say 0.5, not
// 0.50000000953674316. RGBPoints and the opacity points' x are doubles, which JSON writes shortest.
double shortest(float v) {
    char text[32];
    for (int digits = 6;; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, double(v));
        if (digits == 9 || std::strtof(text, nullptr) == v) return std::strtod(text, nullptr);
    }
}

std::string json_text(const TransferFunction& tf, const std::string& where) {
    check(tf, where);
    nlohmann::json rgb = nlohmann::json::array(), points = nlohmann::json::array();
    for (const glm::dvec4& p : tf.rgb)
        for (double v : {p.x, p.y, p.z, p.w}) rgb.push_back(v);
    for (const OpacityPoint& p : tf.opacity) {
        points.push_back(p.x);
        for (float v : {p.y, p.midpoint, p.sharpness}) points.push_back(shortest(v));
    }
    nlohmann::json nan = {shortest(tf.nan_color.r), shortest(tf.nan_color.g), shortest(tf.nan_color.b)};
    nlohmann::json map = {{"Name", tf.name}, {"ColorSpace", tf.color_space}, {"NanColor", nan}, {"RGBPoints", rgb}, {"Points", points}};
    return nlohmann::json::array({map}).dump(2) + "\n";
}

// RGBPoints from ParaView 5.11's builtin presets (vtkSMTransferFunctionPresets, as
// GetPresetAsString gives them). ParaView's Viridis and Inferno are matplotlib's 256-entry
// tables (_cm_listed.py, x = i / 255); here every eighth entry, ends kept, which blends to within
// 0.0065 of the full table. Viridis also keeps entries 139 and 140: its Lab hue passes +-pi
// between them, and Diverging blending (as VTK 9.1 and ParaView 5.11 do it) does not unwrap hue,
// so that segment swings through magenta in ParaView too; any wider segment would spread that.
struct Preset {
    const char* name;
    const char* color_space;
    glm::vec3 nan_color;
    std::vector<double> rgb;  // x, r, g, b on the preset's own x range
};

const std::vector<Preset>& presets() {
    static const std::vector<Preset> all = {
        {"Cool to Warm", "Diverging", {1, 1, 0},
         {0, 0.23137254902, 0.298039215686, 0.752941176471, 0.5, 0.865, 0.865, 0.865,
          1, 0.705882352941, 0.0156862745098, 0.149019607843}},
        {"Viridis (matplotlib)", "Diverging", {1, 0, 0},
         {0, 0.267004, 0.004874, 0.329415, 0.031373, 0.277018, 0.050344, 0.375715,
          0.062745, 0.282327, 0.094955, 0.417331, 0.094118, 0.282884, 0.13592, 0.453427,
          0.12549, 0.278826, 0.17549, 0.483397, 0.156863, 0.270595, 0.214069, 0.507052,
          0.188235, 0.258965, 0.251537, 0.524736, 0.219608, 0.244972, 0.287675, 0.53726,
          0.25098, 0.229739, 0.322361, 0.545706, 0.282353, 0.214298, 0.355619, 0.551184,
          0.313725, 0.19943, 0.387607, 0.554642, 0.345098, 0.185556, 0.41857, 0.556753,
          0.376471, 0.172719, 0.448791, 0.557885, 0.407843, 0.160665, 0.47854, 0.558115,
          0.439216, 0.149039, 0.508051, 0.55725, 0.470588, 0.13777, 0.537492, 0.554906,
          0.501961, 0.127568, 0.566949, 0.550556, 0.529412, 0.121148, 0.592739, 0.544641,
          0.545098, 0.119512, 0.607464, 0.540218, 0.54902, 0.119423, 0.611141, 0.538982,
          0.560784, 0.120081, 0.622161, 0.534946, 0.592157, 0.130067, 0.651384, 0.521608,
          0.623529, 0.153894, 0.680203, 0.504172, 0.654902, 0.19109, 0.708366, 0.482284,
          0.686275, 0.239374, 0.735588, 0.455688, 0.717647, 0.296479, 0.761561, 0.424223,
          0.74902, 0.360741, 0.785964, 0.387814, 0.780392, 0.430983, 0.808473, 0.346476,
          0.811765, 0.506271, 0.828786, 0.300362, 0.843137, 0.585678, 0.846661, 0.249897,
          0.87451, 0.668054, 0.861999, 0.196293, 0.905882, 0.751884, 0.874951, 0.143228,
          0.937255, 0.83527, 0.886029, 0.102646, 0.968627, 0.916242, 0.896091, 0.100717,
          1, 0.993248, 0.906157, 0.143936}},
        {"Inferno (matplotlib)", "Diverging", {0, 1, 0},
         {0, 0.001462, 0.000466, 0.013866, 0.031373, 0.013995, 0.011225, 0.071862,
          0.062745, 0.042253, 0.028139, 0.141141, 0.094118, 0.081962, 0.043328, 0.215289,
          0.12549, 0.129285, 0.047293, 0.290788, 0.156863, 0.183429, 0.040329, 0.354971,
          0.188235, 0.238273, 0.036621, 0.396353, 0.219608, 0.290763, 0.045644, 0.418637,
          0.25098, 0.3415, 0.062325, 0.429425, 0.282353, 0.391453, 0.080927, 0.433109,
          0.313725, 0.441207, 0.099338, 0.431594, 0.345098, 0.491022, 0.117179, 0.425552,
          0.376471, 0.54092, 0.134729, 0.415123, 0.407843, 0.590734, 0.152563, 0.40029,
          0.439216, 0.640135, 0.171438, 0.381065, 0.470588, 0.688653, 0.192239, 0.357603,
          0.501961, 0.735683, 0.215906, 0.330245, 0.529412, 0.775059, 0.239667, 0.303526,
          0.560784, 0.817341, 0.270954, 0.27039, 0.592157, 0.855992, 0.307038, 0.235133,
          0.623529, 0.890341, 0.347957, 0.198286, 0.654902, 0.919879, 0.393389, 0.16007,
          0.686275, 0.944285, 0.442772, 0.120354, 0.717647, 0.963387, 0.495462, 0.079073,
          0.74902, 0.977092, 0.55085, 0.03905, 0.780392, 0.985315, 0.608422, 0.024202,
          0.811765, 0.987945, 0.667748, 0.058329, 0.843137, 0.984865, 0.728427, 0.120785,
          0.87451, 0.976108, 0.789974, 0.196018, 0.905882, 0.962517, 0.851476, 0.285546,
          0.937255, 0.948683, 0.910473, 0.395289, 0.968627, 0.95174, 0.960587, 0.524203,
          1, 0.988362, 0.998364, 0.644924}},
        {"Grayscale", "RGB", {1, 0, 0}, {0, 0, 0, 0, 1, 1, 1, 1}},
        {"X Ray", "RGB", {1, 0, 0}, {0, 1, 1, 1, 1, 0, 0, 0}},
        // ParaView's Jet has no NanColor: applying it keeps the lookup table's default.
        {"Jet", "RGB", {1, 1, 0},
         {-1, 0, 0, 0.5625, -0.777778, 0, 0, 1, -0.269841, 0, 1, 1, -0.015873, 0.5, 1, 0.5,
          0.238095, 1, 1, 0, 0.746032, 1, 0, 0, 1, 0.5, 0, 0}},
        {"Rainbow Desaturated", "RGB", {1, 1, 0},
         {0, 0.278431372549, 0.278431372549, 0.858823529412, 0.143, 0, 0, 0.360784313725,
          0.285, 0, 1, 1, 0.429, 0, 0.501960784314, 0, 0.571, 1, 1, 0, 0.714, 1, 0.380392156863, 0,
          0.857, 0.419607843137, 0, 0, 1, 0.878431372549, 0.301960784314, 0.301960784314}},
        {"Black-Body Radiation", "RGB", {0, 0.498039215686, 1},
         {0, 0, 0, 0, 0.4, 0.901960784314, 0, 0, 0.8, 0.901960784314, 0.901960784314, 0, 1, 1, 1, 1}},
    };
    return all;
}

}  // namespace

TransferFunction default_transfer_function(double lo, double hi) {
    TransferFunction tf = preset("Cool to Warm", lo, hi);
    tf.color_space = "RGB";
    return tf;
}

std::vector<std::string> preset_names() {
    std::vector<std::string> names;
    for (const Preset& p : presets()) names.push_back(p.name);
    return names;
}

TransferFunction preset(const std::string& name, double lo, double hi) {
    for (const Preset& p : presets()) {
        if (name != p.name) continue;
        TransferFunction tf;
        tf.name = p.name;
        tf.color_space = p.color_space;
        tf.nan_color = p.nan_color;
        for (size_t i = 0; i < p.rgb.size(); i += 4) tf.rgb.emplace_back(p.rgb[i], p.rgb[i + 1], p.rgb[i + 2], p.rgb[i + 3]);
        tf.opacity = {{tf.rgb.front().x, 0.0f}, {tf.rgb.back().x, 1.0f}};
        return rescale(tf, lo, hi > lo ? hi : lo + 1.0);
    }
    std::string names;
    for (const std::string& n : preset_names()) names += (names.empty() ? "'" : ", '") + n + "'";
    throw InputError("unknown colour map '" + name + "': the presets are " + names);
}

TransferFunction parse_transfer_function(const nlohmann::json& doc, const std::string& where) {
    if (doc.is_array() && doc.empty()) throw InputError(where + ": no colour map in the file");
    const nlohmann::json& j = doc.is_array() ? doc[0] : doc;
    if (!j.is_object() || !j.contains("RGBPoints")) throw InputError(where + ": no RGBPoints: not a ParaView colour map");
    auto numbers = [&](const char* key, size_t group, const char* holding) {
        std::vector<double> v;
        try {
            v = j.at(key).get<std::vector<double>>();
        } catch (const nlohmann::json::exception&) {
            throw InputError(where + ": " + key + " must be an array of numbers");
        }
        if (v.empty() || v.size() % group != 0) throw InputError(where + ": " + key + " must hold " + holding);
        return v;
    };
    auto text = [&](const char* key, std::string& out) {
        if (!j.contains(key)) return;
        if (!j.at(key).is_string()) throw InputError(where + ": " + key + " must be a string");
        out = j.at(key).get<std::string>();
    };
    TransferFunction tf;
    text("Name", tf.name);
    text("ColorSpace", tf.color_space);
    if (j.contains("NanColor")) {
        std::vector<double> c = numbers("NanColor", 3, "r, g, b");
        if (c.size() != 3) throw InputError(where + ": NanColor must hold r, g, b");
        tf.nan_color = {c[0], c[1], c[2]};
    }
    std::vector<double> rgb = numbers("RGBPoints", 4, "x, r, g, b quadruples");
    for (size_t i = 0; i < rgb.size(); i += 4) tf.rgb.emplace_back(rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]);
    if (j.contains("Points")) {
        std::vector<double> op = numbers("Points", 4, "x, a, midpoint, sharpness quadruples");
        for (size_t i = 0; i < op.size(); i += 4)
            tf.opacity.push_back({op[i], float(op[i + 1]), float(op[i + 2]), float(op[i + 3])});
    } else {
        tf.opacity = {{tf.rgb.front().x, 0.0f}, {tf.rgb.back().x, 1.0f}};
    }
    check(tf, where);
    return tf;
}

TransferFunction read_transfer_function(const std::string& path) {
    return parse_transfer_function(parse_json(read_text_file(path, "a transfer function"), path), path);
}

std::string transfer_function_json(const TransferFunction& tf) { return json_text(tf, "transfer function '" + tf.name + "'"); }

void write_transfer_function(const TransferFunction& tf, const std::string& path) {
    write_file(path, json_text(tf, path), "the transfer function");
}

TransferFunction rescale(const TransferFunction& tf, double lo, double hi) {
    double a = std::min(tf.rgb.front().x, tf.opacity.front().x), b = std::max(tf.rgb.back().x, tf.opacity.back().x);
    double scale = b > a ? (hi - lo) / (b - a) : 0.0;
    TransferFunction out = tf;
    for (auto& p : out.rgb) p.x = lo + (p.x - a) * scale;
    for (auto& p : out.opacity) p.x = lo + (p.x - a) * scale;
    return out;
}

glm::vec4 evaluate(const TransferFunction& tf, double x) {
    if (std::isnan(x)) return {tf.nan_color, 0.0f};
    Space space;
    if (!parse_space(tf.color_space, space)) throw InputError(bad_space("transfer function '" + tf.name + "'", tf.color_space));
    glm::dvec3 c = piecewise(tf.rgb, x, colour_of, [&](const glm::dvec4& a, const glm::dvec4& b, double s) {
        return blend(space, colour_of(a), colour_of(b), s);
    });
    double a = piecewise(tf.opacity, x, [](const OpacityPoint& p) { return double(p.y); }, opacity_between);
    return {glm::vec3(c), float(a)};
}

TransferTable tabulate(const TransferFunction& tf) {
    TransferTable t;
    t.lo = std::min(tf.rgb.front().x, tf.opacity.front().x);
    t.hi = std::max(tf.rgb.back().x, tf.opacity.back().x);
    if (!(t.hi > t.lo)) t.hi = t.lo + std::max(1.0, std::abs(t.lo) * 1e-6);
    for (unsigned i = 0; i < SM_TF_SIZE; ++i) t.entries[i] = evaluate(tf, t.lo + (t.hi - t.lo) * i / (SM_TF_SIZE - 1));
    return t;
}

}  // namespace sm
