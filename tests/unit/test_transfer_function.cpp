// Transfer functions against VTK's own: vtkPiecewiseFunction for opacity (midpoint and sharpness
// included) and vtkColorTransferFunction for colour in each colour space; ParaView's JSON written
// and read back; the presets against ParaView 5.11's published points; bad files.
#include "renderer/mesh/dataset.h"
#include "renderer/transfer_function.h"

#include <vtkColorTransferFunction.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

using namespace sm;

namespace {

std::string temp_dir() {
    char pattern[] = "/tmp/shellmarch-tf-XXXXXX";
    const char* dir = mkdtemp(pattern);
    if (!dir) throw std::runtime_error("mkdtemp failed");
    return dir;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Every field a ParaView colour map carries, none at its default.
TransferFunction everything() {
    TransferFunction tf;
    tf.name = "Everything";
    tf.color_space = "HSV";
    tf.nan_color = {0.25f, 0.5f, 0.75f};
    tf.rgb = {{-2.5, 0.1, 0.2, 0.3}, {0.125, 0.9, 0.05, 0.0}, {7.0, 1.0, 1.0, 0.6}};
    tf.opacity = {{-3.0, 0.0f, 0.3f, 0.0f}, {1.5, 0.37f, 0.5f, 0.8f}, {7.0, 0.91f, 0.5f, 0.0f}};
    return tf;
}

void expect_same(const TransferFunction& a, const TransferFunction& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.color_space, b.color_space);
    EXPECT_EQ(a.nan_color, b.nan_color);
    EXPECT_EQ(a.rgb, b.rgb);
    ASSERT_EQ(a.opacity.size(), b.opacity.size());
    for (size_t i = 0; i < a.opacity.size(); ++i) {
        EXPECT_EQ(a.opacity[i].x, b.opacity[i].x) << i;
        EXPECT_EQ(a.opacity[i].y, b.opacity[i].y) << i;
        EXPECT_EQ(a.opacity[i].midpoint, b.opacity[i].midpoint) << i;
        EXPECT_EQ(a.opacity[i].sharpness, b.opacity[i].sharpness) << i;
    }
}

// evaluate() against VTK at many x, before, among and after the points.
void expect_vtk_colours(const TransferFunction& tf, const std::string& what) {
    vtkNew<vtkColorTransferFunction> ctf;
    ctf->AllowDuplicateScalarsOn();
    if (tf.color_space == "Diverging") ctf->SetColorSpaceToDiverging();
    if (tf.color_space == "Lab") ctf->SetColorSpaceToLab();
    if (tf.color_space == "HSV") ctf->SetColorSpaceToHSV();
    for (const glm::dvec4& p : tf.rgb) ctf->AddRGBPoint(p.x, p.y, p.z, p.w);
    double lo = tf.rgb.front().x, hi = tf.rgb.back().x, margin = 0.1 * (hi - lo);
    for (int i = 0; i <= 4000; ++i) {
        double x = lo - margin + (hi - lo + 2 * margin) * i / 4000.0, want[3];
        ctf->GetColor(x, want);
        glm::vec4 got = evaluate(tf, x);
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(got[k], want[k], 2e-6) << what << " channel " << k << " at x " << x;
    }
}

void expect_vtk_opacity(const std::vector<OpacityPoint>& points, const std::string& what) {
    TransferFunction tf = default_transfer_function(0, 1);
    tf.opacity = points;
    vtkNew<vtkPiecewiseFunction> pwf;
    pwf->AllowDuplicateScalarsOn();
    for (const OpacityPoint& p : points) pwf->AddPoint(p.x, p.y, p.midpoint, p.sharpness);
    double lo = points.front().x, hi = points.back().x;
    for (int i = 0; i <= 4000; ++i) {
        double x = lo - 0.5 + (hi - lo + 1.0) * i / 4000.0;
        ASSERT_NEAR(evaluate(tf, x).a, pwf->GetValue(x), 1e-6) << what << " at x " << x;
    }
}

// The message of the InputError that f throws, or "" if it throws none.
template <class F>
std::string input_error(F f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(TransferFunctionJson, WriteThenReadKeepsEverything) {
    std::string path = temp_dir() + "/everything.json";
    write_transfer_function(everything(), path);
    expect_same(read_transfer_function(path), everything());
    expect_same(parse_transfer_function(nlohmann::json::parse(transfer_function_json(everything())), "text"), everything());
    for (const std::string& name : preset_names()) {
        write_transfer_function(preset(name, -3.5, 1e4), path);
        expect_same(read_transfer_function(path), preset(name, -3.5, 1e4));
    }
}

TEST(TransferFunctionJson, WritesOneParaViewMapWithOpacityOnlyInPoints) {
    nlohmann::json j = nlohmann::json::parse(transfer_function_json(everything()));
    ASSERT_TRUE(j.is_array());
    ASSERT_EQ(j.size(), 1u);
    const nlohmann::json& map = j[0];
    std::vector<std::string> keys;
    for (const auto& item : map.items()) keys.push_back(item.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"ColorSpace", "Name", "NanColor", "Points", "RGBPoints"}));
    EXPECT_EQ(map["Name"], "Everything");
    EXPECT_EQ(map["ColorSpace"], "HSV");
    EXPECT_EQ(map["NanColor"], (std::vector<double>{0.25, 0.5, 0.75}));
    // Written as the shortest decimals that read back as the same doubles (RGBPoints, x) and floats.
    EXPECT_EQ(map["RGBPoints"], (std::vector<double>{-2.5, 0.1, 0.2, 0.3, 0.125, 0.9, 0.05, 0, 7, 1, 1, 0.6}));
    EXPECT_EQ(map["Points"], (std::vector<double>{-3, 0, 0.3, 0, 1.5, 0.37, 0.5, 0.8, 7, 0.91, 0.5, 0}));
}

TEST(TransferFunctionJson, ReadsOneMapOrTheFirstOfManyWithParaViewDefaults) {
    nlohmann::json map = {{"RGBPoints", {0, 0, 0, 1, 2, 1, 0, 0}}, {"Creator", "ParaView"}};
    for (const nlohmann::json& j : {map, nlohmann::json::array({map, {{"Name", "second"}}})}) {
        TransferFunction tf = parse_transfer_function(j, "session.json: tf");
        EXPECT_EQ(tf.color_space, "RGB");
        EXPECT_EQ(tf.nan_color, glm::vec3(1, 1, 0));
        EXPECT_EQ(tf.rgb, (std::vector<glm::dvec4>{{0, 0, 0, 1}, {2, 1, 0, 0}}));
        // No Points: a linear ramp over the colour range.
        ASSERT_EQ(tf.opacity.size(), 2u);
        EXPECT_EQ(evaluate(tf, 0.5).a, 0.25f);
    }
}

TEST(TransferFunctionJson, BadMapsNameTheFileAndTheProblem) {
    std::string dir = temp_dir();
    auto rejects = [&](const std::string& file, const std::string& text, const std::string& problem) {
        std::string path = dir + "/" + file;
        write_text(path, text);
        std::string message = input_error([&] { read_transfer_function(path); });
        EXPECT_NE(message.find(path), std::string::npos) << file << ": " << message;
        EXPECT_NE(message.find(problem), std::string::npos) << file << ": " << message;
    };
    rejects("truncated.json", R"([{"RGBPoints":[0,0,0,)", "not valid JSON");
    rejects("empty.json", "[]", "no colour map");
    rejects("no_rgb.json", R"({"Points":[0,0,0.5,0]})", "no RGBPoints");
    rejects("triples.json", R"({"RGBPoints":[0,0,0,1, 1,1,0]})", "RGBPoints must hold x, r, g, b quadruples");
    rejects("strings.json", R"({"RGBPoints":[0,"red",0,1]})", "RGBPoints must be an array of numbers");
    rejects("bright.json", R"({"RGBPoints":[0,0,0,1, 1,1.5,0,0]})", "RGBPoints point 2 has r, g or b outside [0, 1]");
    rejects("infinite.json", R"({"RGBPoints":[0,0,0,1, 1e39,1,0,0]})", "RGBPoints point 2 has an x that is not a finite float");
    rejects("unsorted.json", R"({"RGBPoints":[1,0,0,1, 0,1,0,0]})", "RGBPoints are not sorted");
    rejects("pairs.json", R"({"RGBPoints":[0,0,0,1],"Points":[0,0, 1,1, 2,2]})", "Points must hold x, a, midpoint, sharpness");
    rejects("opaque.json", R"({"RGBPoints":[0,0,0,1],"Points":[0,2,0.5,0]})", "opacity Points point 1 has an opacity outside [0, 1]");
    rejects("midpoint.json", R"({"RGBPoints":[0,0,0,1],"Points":[0,1,1.5,0]})", "midpoint or sharpness outside [0, 1]");
    rejects("nan_pair.json", R"({"RGBPoints":[0,0,0,1],"NanColor":[1,0]})", "NanColor must hold r, g, b");
    rejects("nan_bright.json", R"({"RGBPoints":[0,0,0,1],"NanColor":[1,0,-1]})", "NanColor's r, g and b");
    rejects("step.json", R"({"RGBPoints":[0,0,0,1],"ColorSpace":"Step"})", "ColorSpace 'Step' is not one of");
    rejects("name.json", R"({"RGBPoints":[0,0,0,1],"Name":7})", "Name must be a string");
    rejects("nested.json", std::string(200000, '[') + std::string(200000, ']'), "nested deeper than 64 levels");
    std::string missing = dir + "/missing.json";
    EXPECT_NE(input_error([&] { read_transfer_function(missing); }).find(missing + ": no such file"), std::string::npos);
    // A folder, and a FIFO, which would block a reader forever.
    EXPECT_NE(input_error([&] { read_transfer_function(dir); }).find(dir + ": not a regular file"), std::string::npos);
    std::string fifo = dir + "/fifo.json";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_NE(input_error([&] { read_transfer_function(fifo); }).find(fifo + ": not a regular file"), std::string::npos);

    TransferFunction bad = everything();
    bad.opacity[1].y = 1.5f;
    std::string path = dir + "/bad_write.json";
    EXPECT_NE(input_error([&] { write_transfer_function(bad, path); }).find(path + ": opacity Points point 2"), std::string::npos);
    bad = everything();
    bad.color_space = "Lab/CIEDE2000";
    EXPECT_NE(input_error([&] { evaluate(bad, 0.0); }).find("'Lab/CIEDE2000' is not one of"), std::string::npos);
}

// The text is smaller than the stream's buffer, so only the close can find the disk full.
TEST(TransferFunctionJson, AWriteThatFailsAtTheCloseSaysWhy) {
    EXPECT_NE(input_error([&] { write_transfer_function(everything(), "/dev/full"); })
                  .find("/dev/full: cannot write the transfer function: the disk is full"),
              std::string::npos);
}

TEST(TransferFunctionPresets, AreParaViewsPointsRescaledToTheRange) {
    struct Published {
        const char* name;
        const char* color_space;
        glm::vec3 nan_color, first, last;  // from ParaView 5.11's presets
    };
    const Published published[] = {
        {"Cool to Warm", "Diverging", {1, 1, 0}, {0.23137254902f, 0.298039215686f, 0.752941176471f}, {0.705882352941f, 0.0156862745098f, 0.149019607843f}},
        {"Viridis (matplotlib)", "Diverging", {1, 0, 0}, {0.267004f, 0.004874f, 0.329415f}, {0.993248f, 0.906157f, 0.143936f}},
        {"Inferno (matplotlib)", "Diverging", {0, 1, 0}, {0.001462f, 0.000466f, 0.013866f}, {0.988362f, 0.998364f, 0.644924f}},
        {"Grayscale", "RGB", {1, 0, 0}, {0, 0, 0}, {1, 1, 1}},
        {"Jet", "RGB", {1, 1, 0}, {0, 0, 0.5625f}, {0.5f, 0, 0}},
        {"Rainbow Desaturated", "RGB", {1, 1, 0}, {0.278431372549f, 0.278431372549f, 0.858823529412f}, {0.878431372549f, 0.301960784314f, 0.301960784314f}},
    };
    for (const Published& p : published) {
        TransferFunction tf = preset(p.name, 250.0, 350.0);
        EXPECT_EQ(tf.name, p.name);
        EXPECT_EQ(tf.color_space, p.color_space) << p.name;
        EXPECT_EQ(tf.nan_color, p.nan_color) << p.name;
        EXPECT_EQ(glm::vec4(tf.rgb.front()), glm::vec4(250.0f, p.first)) << p.name;
        EXPECT_EQ(glm::vec4(tf.rgb.back()), glm::vec4(350.0f, p.last)) << p.name;
        EXPECT_EQ(glm::vec3(evaluate(tf, 0.0)), p.first) << p.name;
        EXPECT_EQ(glm::vec3(evaluate(tf, 1e6)), p.last) << p.name;
        ASSERT_EQ(tf.opacity.size(), 2u);
        EXPECT_EQ(evaluate(tf, 250.0).a, 0.0f);
        EXPECT_EQ(evaluate(tf, 350.0).a, 1.0f);
        EXPECT_NEAR(evaluate(tf, 275.0).a, 0.25f, 1e-6);
    }
    // Jet is defined on [-1, 1]: its point at -0.015873 lands 49.2% of the way along.
    EXPECT_NEAR(preset("Jet", 250.0, 350.0).rgb[3].x, 250.0 + 100.0 * (1 - 0.015873) / 2, 1e-4);
    EXPECT_EQ(glm::vec4(preset("Jet", 250.0, 350.0).rgb[3]), glm::vec4(float(preset("Jet", 250.0, 350.0).rgb[3].x), 0.5f, 1, 0.5f));
    // A range of one value: a unit range from it, as default_transfer_function always did.
    EXPECT_EQ(preset("Grayscale", 5.0, 5.0).rgb.back().x, 6.0f);

    std::string message = input_error([] { preset("viridis", 0, 1); });
    EXPECT_NE(message.find("unknown colour map 'viridis'"), std::string::npos) << message;
    for (const std::string& name : preset_names()) EXPECT_NE(message.find("'" + name + "'"), std::string::npos) << message;
}

TEST(TransferFunctionPresets, DefaultIsCoolToWarmInRgb) {
    TransferFunction tf = default_transfer_function(-1.0, 3.0);
    EXPECT_EQ(tf.color_space, "RGB");
    EXPECT_EQ(tf.rgb, preset("Cool to Warm", -1.0, 3.0).rgb);
    EXPECT_EQ(tf.rgb[1].x, 1.0f);
    EXPECT_NEAR(evaluate(tf, 2.0).r, (0.865 + 0.705882352941) / 2, 1e-6);
    EXPECT_NEAR(evaluate(tf, 2.0).a, 0.75, 1e-6);
}

TEST(TransferFunctionOpacity, MatchesVtkPiecewiseFunction) {
    // Midpoint 0.5 and sharpness 0 are linear.
    TransferFunction tf = default_transfer_function(0, 1);
    tf.opacity = {{0.0f, 0.2f}, {4.0f, 1.0f}};
    for (double x : {0.0, 0.5, 1.0, 2.5, 4.0}) EXPECT_NEAR(evaluate(tf, x).a, 0.2 + 0.2 * x, 1e-6) << x;
    // A midpoint of 0.25 reaches halfway a quarter of the way along, linearly on either side.
    tf.opacity[0].midpoint = 0.25f;
    EXPECT_NEAR(evaluate(tf, 1.0).a, 0.6, 1e-6);
    EXPECT_NEAR(evaluate(tf, 0.5).a, 0.4, 1e-6);
    EXPECT_NEAR(evaluate(tf, 2.5).a, 0.8, 1e-6);
    expect_vtk_opacity(tf.opacity, "midpoint 0.25");

    for (float midpoint : {0.0f, 0.1f, 0.5f, 0.77f, 1.0f})
        for (float sharpness : {0.0f, 0.005f, 0.2f, 0.5f, 0.9f, 0.995f, 1.0f})
            expect_vtk_opacity({{-1.0f, 0.1f, midpoint, sharpness}, {0.5f, 0.9f, 1.0f - midpoint, sharpness},
                                {2.0f, 0.3f, midpoint, 1.0f - sharpness}, {2.0f, 0.6f, 0.5f, sharpness},
                                {3.5f, 0.6f, midpoint, sharpness}, {6.0f, 0.0f}},
                               "midpoint " + std::to_string(midpoint) + ", sharpness " + std::to_string(sharpness));
}

TEST(TransferFunctionColour, MatchesVtkColorTransferFunctionInEachSpace) {
    TransferFunction tf = everything();
    // Hues that wrap and that do not, saturated and grey ends, a repeated x.
    tf.rgb = {{-1.0f, 0.9f, 0.1f, 0.2f}, {0.0f, 0.2f, 0.1f, 0.95f}, {0.5f, 0.5f, 0.5f, 0.5f}, {1.5f, 0.1f, 0.8f, 0.3f},
              {1.5f, 0.95f, 0.9f, 0.05f}, {2.0f, 0.0f, 0.0f, 0.0f}, {3.0f, 1.0f, 0.0f, 0.6f}, {4.0f, 1.0f, 1.0f, 1.0f},
              {4.5f, 0.05f, 0.6f, 0.95f}, {5.0f, 0.99f, 0.2f, 0.1f}};
    for (const char* space : {"RGB", "Diverging", "Lab", "HSV"}) {
        tf.color_space = space;
        expect_vtk_colours(tf, space);
    }
    for (const std::string& name : preset_names()) {
        TransferFunction p = preset(name, -20.0, 80.0);
        expect_vtk_colours(p, name);
        p.color_space = "RGB";
        expect_vtk_colours(p, name + " in RGB");
    }
}

TEST(TransferFunctionColour, NanIsNanColorAndTransparent) {
    glm::vec4 c = evaluate(everything(), std::nan(""));
    EXPECT_EQ(c, glm::vec4(0.25f, 0.5f, 0.75f, 0.0f));
}

TEST(TransferFunctionTable, SamplesEvaluateOverBothRanges) {
    TransferFunction tf = everything();
    TransferTable t = tabulate(tf);
    EXPECT_EQ(t.lo, -3.0f);
    EXPECT_EQ(t.hi, 7.0f);
    for (unsigned i = 0; i < SM_TF_SIZE; i += 97)
        EXPECT_EQ(t.entries[i], evaluate(tf, t.lo + (double(t.hi) - t.lo) * i / (SM_TF_SIZE - 1))) << i;
}
