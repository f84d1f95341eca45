#include "renderer/transfer_function.h"

#include "renderer/mesh/dataset.h"
#include "renderer/text_file.h"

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

glm::dvec3 colour_of(const glm::vec4& p) { return {p.y, p.z, p.w}; }

bool unit(float v) { return v >= 0.0f && v <= 1.0f; }  // false for NaN

void check(const TransferFunction& tf, const std::string& where) {
    Space space;
    if (!parse_space(tf.color_space, space)) throw InputError(bad_space(where, tf.color_space));
    if (tf.rgb.empty()) throw InputError(where + ": the colour map has no RGBPoints");
    if (tf.opacity.empty()) throw InputError(where + ": the colour map has no opacity Points");
    if (!unit(tf.nan_color.r) || !unit(tf.nan_color.g) || !unit(tf.nan_color.b))
        throw InputError(where + ": NanColor's r, g and b must lie within [0, 1]");
    for (size_t i = 0; i < tf.rgb.size(); ++i) {
        const glm::vec4& p = tf.rgb[i];
        std::string point = where + ": RGBPoints point " + std::to_string(i + 1);
        if (!std::isfinite(p.x)) throw InputError(point + " has an x that is not a finite float");
        if (!unit(p.y) || !unit(p.z) || !unit(p.w)) throw InputError(point + " has r, g or b outside [0, 1]");
        if (i > 0 && p.x < tf.rgb[i - 1].x) throw InputError(where + ": RGBPoints are not sorted by x");
    }
    for (size_t i = 0; i < tf.opacity.size(); ++i) {
        const OpacityPoint& p = tf.opacity[i];
        std::string point = where + ": opacity Points point " + std::to_string(i + 1);
        if (!std::isfinite(p.x)) throw InputError(point + " has an x that is not a finite float");
        if (!unit(p.y)) throw InputError(point + " has an opacity outside [0, 1]");
        if (!unit(p.midpoint) || !unit(p.sharpness)) throw InputError(point + " has a midpoint or sharpness outside [0, 1]");
        if (i > 0 && p.x < tf.opacity[i - 1].x) throw InputError(where + ": opacity Points are not sorted by x");
    }
}

// The shortest decimal that reads back as the same float, so that written files say 0.865, not
// 0.86500000953674316.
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
    for (const glm::vec4& p : tf.rgb)
        for (float v : {p.x, p.y, p.z, p.w}) rgb.push_back(shortest(v));
    for (const OpacityPoint& p : tf.opacity)
        for (float v : {p.x, p.y, p.midpoint, p.sharpness}) points.push_back(shortest(v));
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
    std::vector<float> rgb;  // x, r, g, b on the preset's own x range
};

const std::vector<Preset>& presets() {
    static const std::vector<Preset> all = {
        {"Cool to Warm", "Diverging", {1, 1, 0},
         {0, 0.23137254902f, 0.298039215686f, 0.752941176471f, 0.5f, 0.865f, 0.865f, 0.865f,
          1, 0.705882352941f, 0.0156862745098f, 0.149019607843f}},
        {"Viridis (matplotlib)", "Diverging", {1, 0, 0},
         {0, 0.267004f, 0.004874f, 0.329415f, 0.031373f, 0.277018f, 0.050344f, 0.375715f,
          0.062745f, 0.282327f, 0.094955f, 0.417331f, 0.094118f, 0.282884f, 0.13592f, 0.453427f,
          0.12549f, 0.278826f, 0.17549f, 0.483397f, 0.156863f, 0.270595f, 0.214069f, 0.507052f,
          0.188235f, 0.258965f, 0.251537f, 0.524736f, 0.219608f, 0.244972f, 0.287675f, 0.53726f,
          0.25098f, 0.229739f, 0.322361f, 0.545706f, 0.282353f, 0.214298f, 0.355619f, 0.551184f,
          0.313725f, 0.19943f, 0.387607f, 0.554642f, 0.345098f, 0.185556f, 0.41857f, 0.556753f,
          0.376471f, 0.172719f, 0.448791f, 0.557885f, 0.407843f, 0.160665f, 0.47854f, 0.558115f,
          0.439216f, 0.149039f, 0.508051f, 0.55725f, 0.470588f, 0.13777f, 0.537492f, 0.554906f,
          0.501961f, 0.127568f, 0.566949f, 0.550556f, 0.529412f, 0.121148f, 0.592739f, 0.544641f,
          0.545098f, 0.119512f, 0.607464f, 0.540218f, 0.54902f, 0.119423f, 0.611141f, 0.538982f,
          0.560784f, 0.120081f, 0.622161f, 0.534946f, 0.592157f, 0.130067f, 0.651384f, 0.521608f,
          0.623529f, 0.153894f, 0.680203f, 0.504172f, 0.654902f, 0.19109f, 0.708366f, 0.482284f,
          0.686275f, 0.239374f, 0.735588f, 0.455688f, 0.717647f, 0.296479f, 0.761561f, 0.424223f,
          0.74902f, 0.360741f, 0.785964f, 0.387814f, 0.780392f, 0.430983f, 0.808473f, 0.346476f,
          0.811765f, 0.506271f, 0.828786f, 0.300362f, 0.843137f, 0.585678f, 0.846661f, 0.249897f,
          0.87451f, 0.668054f, 0.861999f, 0.196293f, 0.905882f, 0.751884f, 0.874951f, 0.143228f,
          0.937255f, 0.83527f, 0.886029f, 0.102646f, 0.968627f, 0.916242f, 0.896091f, 0.100717f,
          1, 0.993248f, 0.906157f, 0.143936f}},
        {"Inferno (matplotlib)", "Diverging", {0, 1, 0},
         {0, 0.001462f, 0.000466f, 0.013866f, 0.031373f, 0.013995f, 0.011225f, 0.071862f,
          0.062745f, 0.042253f, 0.028139f, 0.141141f, 0.094118f, 0.081962f, 0.043328f, 0.215289f,
          0.12549f, 0.129285f, 0.047293f, 0.290788f, 0.156863f, 0.183429f, 0.040329f, 0.354971f,
          0.188235f, 0.238273f, 0.036621f, 0.396353f, 0.219608f, 0.290763f, 0.045644f, 0.418637f,
          0.25098f, 0.3415f, 0.062325f, 0.429425f, 0.282353f, 0.391453f, 0.080927f, 0.433109f,
          0.313725f, 0.441207f, 0.099338f, 0.431594f, 0.345098f, 0.491022f, 0.117179f, 0.425552f,
          0.376471f, 0.54092f, 0.134729f, 0.415123f, 0.407843f, 0.590734f, 0.152563f, 0.40029f,
          0.439216f, 0.640135f, 0.171438f, 0.381065f, 0.470588f, 0.688653f, 0.192239f, 0.357603f,
          0.501961f, 0.735683f, 0.215906f, 0.330245f, 0.529412f, 0.775059f, 0.239667f, 0.303526f,
          0.560784f, 0.817341f, 0.270954f, 0.27039f, 0.592157f, 0.855992f, 0.307038f, 0.235133f,
          0.623529f, 0.890341f, 0.347957f, 0.198286f, 0.654902f, 0.919879f, 0.393389f, 0.16007f,
          0.686275f, 0.944285f, 0.442772f, 0.120354f, 0.717647f, 0.963387f, 0.495462f, 0.079073f,
          0.74902f, 0.977092f, 0.55085f, 0.03905f, 0.780392f, 0.985315f, 0.608422f, 0.024202f,
          0.811765f, 0.987945f, 0.667748f, 0.058329f, 0.843137f, 0.984865f, 0.728427f, 0.120785f,
          0.87451f, 0.976108f, 0.789974f, 0.196018f, 0.905882f, 0.962517f, 0.851476f, 0.285546f,
          0.937255f, 0.948683f, 0.910473f, 0.395289f, 0.968627f, 0.95174f, 0.960587f, 0.524203f,
          1, 0.988362f, 0.998364f, 0.644924f}},
        {"Grayscale", "RGB", {1, 0, 0}, {0, 0, 0, 0, 1, 1, 1, 1}},
        {"X Ray", "RGB", {1, 0, 0}, {0, 1, 1, 1, 1, 0, 0, 0}},
        // ParaView's Jet has no NanColor: applying it keeps the lookup table's default.
        {"Jet", "RGB", {1, 1, 0},
         {-1, 0, 0, 0.5625f, -0.777778f, 0, 0, 1, -0.269841f, 0, 1, 1, -0.015873f, 0.5f, 1, 0.5f,
          0.238095f, 1, 1, 0, 0.746032f, 1, 0, 0, 1, 0.5f, 0, 0}},
        {"Rainbow Desaturated", "RGB", {1, 1, 0},
         {0, 0.278431372549f, 0.278431372549f, 0.858823529412f, 0.143f, 0, 0, 0.360784313725f,
          0.285f, 0, 1, 1, 0.429f, 0, 0.501960784314f, 0, 0.571f, 1, 1, 0, 0.714f, 1, 0.380392156863f, 0,
          0.857f, 0.419607843137f, 0, 0, 1, 0.878431372549f, 0.301960784314f, 0.301960784314f}},
        {"Black-Body Radiation", "RGB", {0, 0.498039215686f, 1},
         {0, 0, 0, 0, 0.4f, 0.901960784314f, 0, 0, 0.8f, 0.901960784314f, 0.901960784314f, 0, 1, 1, 1, 1}},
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
            tf.opacity.push_back({float(op[i]), float(op[i + 1]), float(op[i + 2]), float(op[i + 3])});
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
    for (auto& p : out.rgb) p.x = float(lo + (p.x - a) * scale);
    for (auto& p : out.opacity) p.x = float(lo + (p.x - a) * scale);
    return out;
}

glm::vec4 evaluate(const TransferFunction& tf, double x) {
    if (std::isnan(x)) return {tf.nan_color, 0.0f};
    Space space;
    if (!parse_space(tf.color_space, space)) throw InputError(bad_space("transfer function '" + tf.name + "'", tf.color_space));
    glm::dvec3 c = piecewise(tf.rgb, x, colour_of, [&](const glm::vec4& a, const glm::vec4& b, double s) {
        return blend(space, colour_of(a), colour_of(b), s);
    });
    double a = piecewise(tf.opacity, x, [](const OpacityPoint& p) { return double(p.y); }, opacity_between);
    return {glm::vec3(c), float(a)};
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
