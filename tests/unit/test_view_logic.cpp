// The viewer's logic without a window: camera moves, the script reader and session files.
#include "app/camera.h"
#include "app/view/script.h"
#include "app/session_file.h"
#include "renderer/mesh/dataset.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <iterator>

#include <tuple>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace sm;

namespace {

CameraPose start() {
    CameraPose v;
    v.eye = {3.0f, 1.0f, 4.0f};
    v.look = {0.5f, -0.5f, 0.25f};
    v.up = {0.0f, 1.0f, 0.0f};
    return v;
}

std::string temp_path(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

TEST(Camera, OrbitKeepsTheDistanceAndComesBackAfterAFullTurn) {
    CameraPose v = start();
    float distance = glm::length(v.eye - v.look);
    CameraPose turned = v;
    for (int i = 0; i < 36; ++i) {
        turned = orbit(turned, 10.0f, 0.0f);
        EXPECT_NEAR(glm::length(turned.eye - turned.look), distance, 1e-4f * distance);
        EXPECT_EQ(turned.look, v.look);
    }
    EXPECT_LT(glm::length(turned.eye - v.eye), 1e-3f * distance);
    // A quarter turn of yaw about the up axis (y): the offset's horizontal part turns by 90 degrees.
    CameraPose quarter = orbit(v, 90.0f, 0.0f);
    auto horizontal = [](glm::vec3 o) { return glm::normalize(glm::vec3(o.x, 0.0f, o.z)); };
    EXPECT_NEAR(glm::dot(horizontal(quarter.eye - v.look), horizontal(v.eye - v.look)), 0.0f, 1e-4f);
    EXPECT_NEAR(quarter.eye.y, v.eye.y, 1e-4f);
}

TEST(Camera, PitchStopsShortOfThePoles) {
    CameraPose v = start();
    for (int i = 0; i < 100; ++i) {
        v = orbit(v, 0.0f, 5.0f);
        float c = glm::dot(glm::normalize(v.eye - v.look), glm::normalize(v.up));
        ASSERT_LT(std::abs(c), std::cos(glm::radians(0.99f))) << "step " << i;
    }
}

TEST(Camera, PanMovesEyeAndLookAlikeAndZoomDividesTheDistance) {
    CameraPose v = start();
    CameraPose p = pan(v, 0.25f, -0.5f);
    EXPECT_LT(glm::length((p.eye - v.eye) - (p.look - v.look)), 1e-5f);
    EXPECT_GT(glm::length(p.eye - v.eye), 0.0f);
    CameraPose z = zoom(v, 2.0f);
    EXPECT_NEAR(glm::length(z.eye - z.look), 0.5f * glm::length(v.eye - v.look), 1e-5f);
    EXPECT_LT(glm::length(glm::normalize(z.eye - z.look) - glm::normalize(v.eye - v.look)), 1e-5f);
}

// Issue 35: 28 zooms of 2 put the eye on a look-at point at 0.5 and the next orbit made it NaN.
TEST(Camera, ZoomNeverPutsTheEyeOnTheLookAtPointNorAtInfinity) {
    for (float factor : {2.0f, 0.5f}) {
        CameraPose v = start();
        v.look = glm::dvec3(0.5);
        for (int i = 0; i < 1100; ++i) v = zoom(v, factor);  // 2^1100 is past a double either way
        double d = glm::length(v.eye - v.look);
        EXPECT_GT(d, 0.0) << factor;
        EXPECT_TRUE(std::isfinite(d)) << factor;
        CameraPose o = pan(orbit(v, 10.0f, 5.0f), 0.1f, 0.1f);
        EXPECT_TRUE(std::isfinite(o.eye.x) && std::isfinite(o.eye.y) && std::isfinite(o.eye.z)) << factor;
    }
}

TEST(Script, ReadsEveryActionAndKeepsTheRestOfALine) {
    std::string path = temp_path("shellmarch_script_ok.txt");
    std::ofstream(path) << "# a comment\nwait-frame\norbit 10 -5\npreset Viridis (matplotlib)   \n\nplay on # trailing\nquit\n";
    std::vector<ScriptAction> a = read_script(path);
    ASSERT_EQ(a.size(), 5u);
    EXPECT_EQ(a[1].verb, "orbit");
    EXPECT_DOUBLE_EQ(a[1].number(1), -5.0);
    EXPECT_EQ(a[2].words.at(0), "Viridis (matplotlib)");
    EXPECT_EQ(a[3].words.at(0), "on");
    EXPECT_EQ(a[3].line, 6);
}

TEST(Script, MistakesNameTheFileAndLine) {
    std::string path = temp_path("shellmarch_script_bad.txt");
    for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
             {"orbit 10\n", ":1: orbit: missing an argument"},
             {"wait-frame\nzoom x\n", ":2: zoom: 'x' is not a number"},
             {"play maybe\n", "expected on or off"},
             {"quit now\n", "unexpected 'now'"},
             {"compositor icet\n", "deep or single"},
             {"zoom nan\n", "is not a number"},
             {"dance\n", "unknown action 'dance'"}}) {
        std::ofstream(path) << text;
        try {
            read_script(path);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(read_script(temp_path("shellmarch_no_such_script.txt")), InputError);
}

TEST(SessionFile, RoundTripsThroughASessionFile) {
    SessionFile s;
    s.view = start();
    s.view.fovy_deg = 42.5f;
    s.field = "T";
    s.timestep = 7;
    s.width = 640;
    s.height = 360;
    s.dt = 0.0123f;
    s.unit_distance = 0.5f;
    s.fragments = {SM_LISTS_STORE, 8};
    s.compositor = Compositor::Single;
    s.background = {0.1f, 0.2f, 0.3f};
    s.opacity_scale = 2.5f;
    s.shading = {SM_SHADING_PHONG, 0.25f, 0.5f, 0.125f, 32.0f, {0.0f, 1.0f, 2.0f}, true, true, 12u, 0.375f, 2.5f};
    s.tfs["T"] = preset("Inferno (matplotlib)", 250.0, 600.0);
    s.tfs["p"] = default_transfer_function(-1.0, 1.0);
    std::string path = temp_path("shellmarch_session_roundtrip.json");
    write_session_file(s, path);
    SessionFile r = read_session_file(path);
    EXPECT_EQ(r.view.eye, s.view.eye);
    EXPECT_EQ(r.view.look, s.view.look);
    EXPECT_EQ(r.view.fovy_deg, s.view.fovy_deg);
    EXPECT_EQ(r.field, "T");
    EXPECT_EQ(r.timestep, 7);
    EXPECT_EQ(r.width, 640u);
    EXPECT_EQ(r.height, 360u);
    EXPECT_EQ(r.dt, s.dt);
    EXPECT_EQ(fragments_name(r.fragments), "two-pass");
    EXPECT_EQ(r.compositor, Compositor::Single);
    EXPECT_EQ(r.background, s.background);
    EXPECT_EQ(r.shading.model, SM_SHADING_PHONG);
    EXPECT_EQ(r.shading.ambient, 0.25f);
    EXPECT_EQ(r.shading.diffuse, 0.5f);
    EXPECT_EQ(r.shading.specular, 0.125f);
    EXPECT_EQ(r.shading.shininess, 32.0f);
    EXPECT_EQ(r.shading.light, s.shading.light);
    EXPECT_TRUE(r.shading.point_light);
    EXPECT_TRUE(r.shading.shadows);
    EXPECT_EQ(r.shading.ao_rays, 12u);
    EXPECT_EQ(r.shading.ao_radius, 0.375f);
    EXPECT_EQ(r.shading.shadow_step, 2.5f);
    ASSERT_EQ(r.tfs.size(), 2u);
    EXPECT_EQ(r.tfs["T"].name, "Inferno (matplotlib)");
    EXPECT_EQ(r.tfs["T"].rgb.size(), s.tfs["T"].rgb.size());
    TransferFunction shown = shown_transfer_function(r);
    EXPECT_FLOAT_EQ(shown.opacity.back().y, 1.0f) << "scaled opacities stay at most 1";
    EXPECT_FLOAT_EQ(shown.opacity[shown.opacity.size() / 2].y, std::min(1.0f, 2.5f * s.tfs["T"].opacity[shown.opacity.size() / 2].y));
}

TEST(SessionFile, BadSessionFilesNameTheFileAndTheProblem) {
    std::string path = temp_path("shellmarch_session_bad.json");
    for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
             {"{", "not valid JSON"},
             {"[]", "not a shellmarch session file"},
             {R"({"shellmarch_session": 1})", "\"camera\": missing"},
         }) {
        std::ofstream(path) << text;
        try {
            read_session_file(path);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    SessionFile s;
    s.field = "T";
    s.dt = 0.1f;
    s.tfs["T"] = default_transfer_function(0, 1);
    s.fragments = {SM_LISTS_FIXED_MERGE, 0};  // written as fixed:0:merge
    write_session_file(s, path);
    EXPECT_THROW(read_session_file(path), InputError);
    s.fragments = {SM_LISTS_FIXED_MERGE, 8};
    s.tfs.clear();
    s.tfs["p"] = default_transfer_function(0, 1);
    write_session_file(s, path);
    EXPECT_THROW(read_session_file(path), InputError);

    // Numbers that do not fit where they go (converting them was undefined; fuzz_session found it).
    s.tfs.clear();
    s.tfs["T"] = default_transfer_function(0, 1);
    write_session_file(s, path);
    std::ifstream in(path);
    const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& [key, value, what] : std::vector<std::tuple<std::string, std::string, std::string>>{
             {"\"timestep\": ", "2e47", "\"timestep\": must be a whole number that fits"},
             {"\"timestep\": ", "1.5", "\"timestep\": must be a whole number"},
             {"\"dt\": ", "1e300", "\"dt\": must be a positive number of world units that a float holds"},
             {"\"shadow_step\": ", "0.5", "\"shading\".\"shadow_step\": expected 1 to 64 sample spacings"},
             {"\"ao_rays\": ", "65", "\"shading\".\"ao_rays\": expected 0 to 64 rays, got 65"},
             {"\"ao_radius\": ", "-1", "\"shading\".\"ao_radius\" (0: the default): must be a positive number of world units"}}) {
        SCOPED_TRACE(key + value);
        std::string text = good;
        size_t at = text.find(key);
        ASSERT_NE(at, std::string::npos) << good;
        at += key.size();
        text.replace(at, text.find_first_of(",\n", at) - at, value);
        std::ofstream(path) << text;
        std::string message;
        EXPECT_THROW(
            {
                try {
                    read_session_file(path);
                } catch (const InputError& e) {
                    message = e.what();
                    throw;
                }
            },
            InputError);
        EXPECT_NE(message.find(what), std::string::npos) << message;
    }
}

// Every mistake in a session file names the file and its JSON key, whichever command reads it
// (render --session named --camera, --dt, --fragments and --background for some).
TEST(SessionFile, EveryErrorNamesTheFileAndTheKey) {
    SessionFile s;
    s.view = start();
    s.field = "T";
    s.dt = 0.1f;
    s.tfs["T"] = default_transfer_function(0, 1);
    std::string path = temp_path("shellmarch_session_keys.json");
    write_session_file(s, path);
    std::ifstream in(path);
    const nlohmann::json good = nlohmann::json::parse(in);
    using Edit = std::function<void(nlohmann::json&)>;
    for (const auto& [edit, key] : std::vector<std::pair<Edit, std::string>>{
             {[](nlohmann::json& j) { j["camera"]["look_at"] = j["camera"]["eye"]; }, "\"camera\": the eye and the look-at point"},
             {[](nlohmann::json& j) { j["camera"]["fovy_deg"] = 200; }, "\"camera\": fovy must be between"},
             {[](nlohmann::json& j) { j["camera"]["up"] = "up"; }, "\"camera\".\"up\": expected three numbers"},
             {[](nlohmann::json& j) { j["dt"] = 1e-40; }, "\"dt\": must be a positive number"},
             {[](nlohmann::json& j) { j.erase("unit_distance"); }, "\"unit_distance\": missing"},
             {[](nlohmann::json& j) { j["background"] = {2, 0, 0}; }, "\"background\": each of r, g, b must be between 0 and 1"},
             {[](nlohmann::json& j) { j["fragments"] = "fixed:0:merge"; }, "\"fragments\": expected two-pass or fixed:K"},
             {[](nlohmann::json& j) { j["field"] = 5; }, "\"field\": must be a string"},
             {[](nlohmann::json& j) { j["size"] = {0, 10}; }, "\"size\": must be 1 to 16384 each way"},
             {[](nlohmann::json& j) { j["compositor"] = "icet"; }, "\"compositor\": must be deep or single"},
             {[](nlohmann::json& j) { j["shading"]["ambient"] = 2; }, "\"shading\".\"ambient\": must be between 0 and 1"},
             {[](nlohmann::json& j) { j["shading"]["ao_rays"] = "x"; }, "\"shading\".\"ao_rays\": must be a number"},
             {[](nlohmann::json& j) { j["shading"]["shadows"] = 3; }, "\"shading\".\"shadows\": must be true or false"},
         }) {
        nlohmann::json j = good;
        edit(j);
        SCOPED_TRACE(j.dump());
        std::ofstream(path) << j.dump(2);
        std::string message;
        try {
            read_session_file(path);
        } catch (const InputError& e) {
            message = e.what();
        }
        EXPECT_NE(message.find(path + ": " + key), std::string::npos) << message;
        EXPECT_EQ(message.find("--"), std::string::npos) << message;
    }
}

// The text is smaller than the stream's buffer, so only the close can find the disk full.
TEST(SessionFile, AWriteThatFailsAtTheCloseSaysWhy) {
    SessionFile s;
    s.field = "T";
    s.dt = 0.1f;
    s.tfs["T"] = default_transfer_function(0, 1);
    std::string message;
    try {
        write_session_file(s, "/dev/full");
    } catch (const InputError& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("/dev/full: cannot write the session file: the disk is full"), std::string::npos) << message;
}

}  // namespace
