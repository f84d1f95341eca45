#include "app/render.h"

#include "app/image_io.h"
#include "app/memory_json.h"
#include "app/output_files.h"
#include "app/session.h"
#include "app/camera.h"
#include "app/session_file.h"
#include "renderer/mesh/progress.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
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

CameraPose parse_camera(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ':')) parts.push_back(item);
    if (parts.size() != 4) throw InputError("--camera: expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got '" + text + "'");
    CameraPose v;
    auto e = numbers("--camera eye", parts[0], ',', 3), l = numbers("--camera look-at", parts[1], ',', 3),
         u = numbers("--camera up", parts[2], ',', 3);
    v.eye = {e[0], e[1], e[2]};
    v.look = {l[0], l[1], l[2]};
    v.up = {u[0], u[1], u[2]};
    v.fovy_deg = numbers("--camera fovy", parts[3], ',', 1)[0];
    check_view(v, "--camera");
    return v;
}

// The options as a frame needs them, every one checked before the mesh is read: a typo should
// not cost a long load. Every rank checks them alike, so a mistake ends every rank the same way.
struct CheckedOptions {
    FrameSettings settings;
    std::vector<double> tf_range;  // empty, or lo, hi
    glm::vec3 background{0.0f};
    std::optional<TransferFunction> tf;
    std::vector<int> timesteps;  // --timesteps a:b[:step], inclusive; empty: --timestep alone
    int orbit = 0;               // --orbit N: frames turning 360/N degrees each; 0: one view
};

// a:b[:step], a <= b, both ends included.
std::vector<int> parse_timesteps(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ':')) parts.push_back(item);
    std::vector<long> v;
    for (const std::string& p : parts) {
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
        throw InputError("--timesteps: expected a:b or a:b:step with 0 <= a <= b and step >= 1, got '" + text + "'");
    std::vector<int> steps;
    for (long t = v[0]; t <= v[1]; t += v.size() == 3 ? v[2] : 1) steps.push_back(int(t));
    return steps;
}

// The file of one movie frame: the pattern's one %d (or %0Nd) replaced by the timestep.
std::string frame_path(const std::string& pattern, int timestep) {
    char buffer[4096];
    std::snprintf(buffer, sizeof buffer, pattern.c_str(), timestep);
    return buffer;
}

void check_frame_pattern(const std::string& option, const std::string& pattern) {
    size_t at = pattern.find('%');
    size_t end = at == std::string::npos ? at : pattern.find_first_not_of("0123456789", at + 1);
    bool one = at != std::string::npos && end != std::string::npos && pattern[end] == 'd' && end - at <= 4 &&
               pattern.find('%', end) == std::string::npos && pattern.size() < 4000;
    if (!one)
        throw InputError("--out: with " + option + ", expected a file name with one %d or %0Nd for the frame, such as "
                         "'frames/frame_%04d.png', got '" + pattern + "'");
}

// The numbers of a movie's or an orbit's frames, for their files; none for one frame.
std::vector<int> frame_numbers(const CheckedOptions& c) {
    std::vector<int> numbers = c.timesteps;
    for (int i = 0; i < c.orbit; ++i) numbers.push_back(i);
    return numbers;
}

// --heatmap DIR's PNGs: one a rank, then all ranks together.
std::vector<std::string> heatmap_files(const std::string& dir, size_t ranks) {
    std::vector<std::string> files;
    for (size_t r = 0; r < ranks; ++r) files.push_back(dir + "/fragments_rank" + std::to_string(r) + ".png");
    files.push_back(dir + "/fragments_all.png");
    return files;
}

using Outputs = std::vector<std::pair<std::string, std::string>>;  // (option, path)

// --heatmap DIR: the folder it will make, or, where it is there already, each of its files.
void check_heatmap(const std::string& dir, int ranks, Outputs& files) {
    std::error_code ec;
    const bool there = std::filesystem::is_directory(dir, ec);
    if (!there && std::filesystem::exists(dir, ec)) throw InputError("--heatmap " + dir + ": not a folder; give a folder for the heatmap PNGs");
    if (!there) check_output_path("--heatmap", dir);
    for (const std::string& file : heatmap_files(dir, size_t(ranks))) {
        if (there) check_output_path("--heatmap", file);
        files.emplace_back("--heatmap", file);
    }
}

// Every file the run will write, each movie frame and heatmap among them, checked now and told
// apart, so that none fails, or overwrites another, after a long render.
void check_outputs(const RenderOptions& o, const CheckedOptions& c, int ranks) {
    Outputs files;
    if (!o.out.empty()) {
        std::vector<int> frames = frame_numbers(c);
        if (frames.empty()) files.emplace_back("--out", o.out);
        for (int n : frames) files.emplace_back("--out", frame_path(o.out, n));
    }
    for (const auto& [option, path] : {std::pair{"--out-raw", o.out_raw}, std::pair{"--stats", o.stats}, std::pair{"--error-heatmap", o.error_heatmap}})
        if (!path.empty()) files.emplace_back(option, path);
    for (const auto& [option, path] : files) check_output_path(option, path);
    if (!o.heatmap.empty()) check_heatmap(o.heatmap, ranks, files);
    check_distinct_outputs(files);
}

CheckedOptions check_options(const RenderOptions& o, int ranks) {
    CheckedOptions c;
    FrameSettings& s = c.settings;
    auto size = numbers("--size", o.size, 'x', 2);
    if (size[0] < 1 || size[1] < 1 || size[0] > 16384 || size[1] > 16384 || size[0] != std::floor(size[0]) ||
        size[1] != std::floor(size[1]))
        throw InputError("--size: expected WxH with whole numbers from 1 to 16384, got '" + o.size + "'");
    s.width = uint(size[0]);
    s.height = uint(size[1]);
    if (o.camera) s.view = parse_camera(*o.camera);
    for (const auto& [option, value] : {std::pair{"--dt", o.dt}, std::pair{"--unit-distance", o.unit_distance}})
        if (value) checked_length(*value, option);
    parse_fragments(o.fragments, s, "--fragments");
    if (o.shading != "none" && o.shading != "phong") throw InputError("--shading: expected none or phong, got '" + o.shading + "'");
    s.shading.model = o.shading == "phong" ? SM_SHADING_PHONG : SM_SHADING_NONE;
    auto phong = numbers("--phong", o.phong, ',', 4);
    s.shading.ambient = checked_phong(phong[0], 1.0, "--phong ambient");
    s.shading.diffuse = checked_phong(phong[1], 1.0, "--phong diffuse");
    s.shading.specular = checked_phong(phong[2], 1.0, "--phong specular");
    s.shading.shininess = checked_phong(phong[3], 1000.0, "--phong shininess");
    s.shading.shadows = o.shadows;
    s.shading.ao_rays = checked_ao_rays(o.ao, "--ao");
    if (o.ao_radius) {
        s.shading.ao_radius = checked_length(*o.ao_radius, "--ao-radius");
        if (o.ao == 0) throw InputError("--ao-radius: the occlusion rays' length; give --ao N too");
    }
    if (o.shadow_step) {
        s.shading.shadow_step = checked_shadow_step(*o.shadow_step, "--shadow-step");
        if (!o.shadows && o.ao == 0) throw InputError("--shadow-step: the shadow and occlusion rays' sample spacing; give --shadows or --ao N too");
    }
    parse_light(o.light, s.shading, "--light");
    const Shading defaults;
    if (s.shading.model == SM_SHADING_NONE && (s.shading.ambient != defaults.ambient || s.shading.diffuse != defaults.diffuse ||
                                               s.shading.specular != defaults.specular || s.shading.shininess != defaults.shininess))
        throw InputError("--phong: Phong's weights light samples only with --shading phong");
    if (!uses_light(s.shading) && (s.shading.light != defaults.light || s.shading.point_light))
        throw InputError("--light lights samples only with --shading phong or --shadows");
    if (lit(s.shading) && o.sampler == Sampler::PointQuery)
        throw InputError("--shading phong, --shadows, --ao: the point-query sampler does not light samples; leave out --sampler point-query");
    if (!o.tf_range.empty()) {
        c.tf_range = numbers("--tf-range", o.tf_range, ',', 2);
        if (!(c.tf_range[1] > c.tf_range[0])) throw InputError("--tf-range: expected lo,hi with lo < hi");
        if (std::max(-c.tf_range[0], c.tf_range[1]) > double(std::numeric_limits<float>::max()))
            throw InputError("--tf-range: lo and hi must lie within a float's range, +-3.4e38");
    }
    auto bg = numbers("--background", o.background, ',', 3);
    c.background = {bg[0], bg[1], bg[2]};
    check_background(c.background, "--background");
    if (o.compositor != "deep" && o.compositor != "single")
        throw InputError("--compositor: expected deep or single, got '" + o.compositor + "'");
    if (!o.tf.empty()) c.tf = read_transfer_function(o.tf);
    if (!o.timesteps.empty() && o.orbit) throw InputError("--timesteps and --orbit: one at a time");
    if (o.orbit && (*o.orbit < 1 || *o.orbit > 100000)) throw InputError("--orbit: expected 1 to 100000 frames");
    if (!o.timesteps.empty() || o.orbit) {
        const char* option = o.orbit ? "--orbit" : "--timesteps";
        if (!o.timesteps.empty()) c.timesteps = parse_timesteps(o.timesteps);
        if (o.orbit) c.orbit = *o.orbit;
        if (o.out.empty() && !o.orbit) throw InputError("--timesteps: needs --out with a %d for the timestep");
        if (!o.out.empty()) check_frame_pattern(option, o.out);
        if (!o.out_raw.empty() || !o.heatmap.empty() || !o.error_heatmap.empty())
            throw InputError(std::string(option) + ": --out-raw, --heatmap and --error-heatmap are for one frame; leave them out");
    }
    check_outputs(o, c, ranks);
    return c;
}

// --session: the options its file sets, as if given on the command line, and its transfer function.
RenderOptions with_session(const RenderOptions& given, std::optional<TransferFunction>& tf) {
    if (given.session.empty()) return given;
    SessionFile v = read_session_file(given.session);
    RenderOptions o = given;
    char camera[512];
    std::snprintf(camera, sizeof camera, "%.17g,%.17g,%.17g:%.17g,%.17g,%.17g:%.17g,%.17g,%.17g:%.9g", v.view.eye.x, v.view.eye.y,
                  v.view.eye.z, v.view.look.x, v.view.look.y, v.view.look.z, v.view.up.x, v.view.up.y, v.view.up.z,
                  v.view.fovy_deg);
    o.camera = camera;
    o.field = v.field;
    o.timestep = v.timestep;
    o.size = std::to_string(v.width) + "x" + std::to_string(v.height);
    o.dt = v.dt;
    o.unit_distance = v.unit_distance;
    o.fragments = v.fragments;
    o.compositor = v.compositor;
    char background[128];
    std::snprintf(background, sizeof background, "%.9g,%.9g,%.9g", v.background.x, v.background.y, v.background.z);
    o.background = background;
    if (v.shading.model == SM_SHADING_PHONG) {  // an unlit session's Phong settings light nothing
        o.shading = "phong";
        char phong[128];
        std::snprintf(phong, sizeof phong, "%.9g,%.9g,%.9g,%.9g", v.shading.ambient, v.shading.diffuse, v.shading.specular,
                      v.shading.shininess);
        o.phong = phong;
    }
    o.shadows = v.shading.shadows;
    o.ao = int(v.shading.ao_rays);
    if (v.shading.ao_rays > 0 && v.shading.ao_radius > 0.0f) o.ao_radius = v.shading.ao_radius;
    if ((v.shading.shadows || v.shading.ao_rays > 0) && v.shading.shadow_step != Shading{}.shadow_step) o.shadow_step = v.shading.shadow_step;
    if (uses_light(v.shading)) {  // nor does an unlit session's light
        char light[128];
        std::snprintf(light, sizeof light, "%s%.17g,%.17g,%.17g", v.shading.point_light ? "point:" : "", v.shading.light.x,
                      v.shading.light.y, v.shading.light.z);
        o.light = !v.shading.point_light && v.shading.light == glm::dvec3(0.0) ? "headlight" : light;
    }
    tf = shown_transfer_function(v);
    return o;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void write_heatmaps(StagedOutputs& outputs, const std::string& dir, const std::vector<std::vector<uint>>& counts, uint width,
                    uint height) {
    stage_folder(outputs, "--heatmap", dir);
    std::vector<float> all = sum_counts(counts);
    float most = *std::max_element(all.begin(), all.end());
    std::vector<std::string> files = heatmap_files(dir, counts.size());
    for (size_t r = 0; r < counts.size(); ++r) {
        std::vector<float> v(counts[r].begin(), counts[r].end());
        stage_file(outputs, files[r], heatmap_png(v, width, height, most), "a heatmap");
    }
    stage_file(outputs, files.back(), heatmap_png(all, width, height, most), "a heatmap");
}

// Why a frame shows nothing, for its warning: the transfer function over the field's values, or
// else the view.
std::string why_empty(const FrameSettings& s, const FieldRange& f, const std::string& field) {
    const TransferTable& tf = s.tf;
    auto entry = [&](double x) {
        double u = (x - tf.lo) / std::max(double(tf.hi) - double(tf.lo), 1e-30);
        return size_t(std::clamp(u, 0.0, 1.0) * double(SM_TF_SIZE - 1) + 0.5);
    };
    float most = 0.0f;
    for (size_t i = entry(f.range[0]); i <= entry(f.range[1]); ++i) most = std::max(most, tf.entries[i].w);
    std::string values = f.range[0] == f.range[1] ? "'" + field + "', constant at " + shortest(f.range[0])
                                                  : "'" + field + "' over its range [" + shortest(f.range[0]) + ", " + shortest(f.range[1]) + "]";
    if (most <= 0.0f) return "the transfer function's opacity is 0 for " + values + " (see --tf, --tf-range)";
    return "no ray meets a cell that the transfer function shows: check --camera (is the mesh in view?) and the opacity of --tf";
}

// The first frame's settings: the options over the session's defaults.
FrameSettings frame_settings(const CheckedOptions& c, const RenderOptions& o, const Session& session) {
    FrameSettings s = c.settings;
    FrameSettings d = default_settings(session.data, session.field);
    if (!o.camera) s.view = d.view;
    s.dt = o.dt ? float(*o.dt) : d.dt;
    s.unit_distance = o.unit_distance ? float(*o.unit_distance) : d.unit_distance;
    const FieldRange& f = field_range(session.data, session.field);
    TransferFunction tf = c.tf ? *c.tf : default_transfer_function(f.range[0], f.range[1]);
    if (!c.tf_range.empty()) tf = rescale(tf, c.tf_range[0], c.tf_range[1]);
    s.tf = tabulate(tf);
    return s;
}

// One frame's entry in --stats: the slowest rank in each phase, the sums over ranks.
nlohmann::json frame_json(const FrameResult& r, const FrameRequest& request, double total_ms) {
    FrameTotals t = frame_totals(r.ranks);
    const RankStats& most = t.slowest;
    nlohmann::json j = {{"integrate_ms", most.integrate_ms},
                        {"compact_ms", most.compact_ms},
                        {"exchange_ms", most.exchange.exchange_ms},
                        {"composite_ms", most.exchange.composite_ms},
                        {"gather_ms", most.exchange.gather_ms},
                        {"frame_ms", r.frame_ms},
                        {"compositing_share", r.frame_ms > 0.0 ? std::max(0.0, 1.0 - most.integrate_ms / r.frame_ms) : 0.0},
                        {"total_ms", total_ms},
                        {"fragments", t.fragments},
                        {"lost_segments", t.lost_segments},
                        {"bytes_exchanged", t.bytes_sent},
                        {"level", r.level}};
    // Two-pass frames run the shell traversal alone first: the cost of the segment search.
    if (request.settings.list_mode == SM_LISTS_STORE) j["segment_search_ms"] = most.segment_search_ms;
    return j;
}

nlohmann::json ranks_json(const std::vector<RankStats>& ranks, MemoryReport& memory) {
    nlohmann::json per_rank = nlohmann::json::array();
    for (size_t r = 0; r < ranks.size(); ++r) {
        const RankStats& x = ranks[r];
        memory += x.memory;
        per_rank.push_back({{"rank", r},
                            {"clusters", x.clusters},
                            {"clusters_from_rank0", x.received_clusters},
                            {"cells", x.cells},
                            {"fragments", x.fragments},
                            {"integrate_ms", x.integrate_ms},
                            {"compact_ms", x.compact_ms},
                            {"exchange_ms", x.exchange.exchange_ms},
                            {"composite_ms", x.exchange.composite_ms},
                            {"gather_ms", x.exchange.gather_ms},
                            {"bytes_sent", x.exchange.bytes_sent},
                            {"device", x.device},
                            {"traversal", x.traversal},
                            {"host", x.host}});
    }
    return per_rank;
}

// --error-heatmap: where the two compositors' images differ.
nlohmann::json write_error_heatmap(StagedOutputs& outputs, const RenderOptions& o, const FrameResult& r) {
    std::vector<float> error(r.image.size());
    double sum = 0.0;
    uint64_t visible = 0;
    for (size_t p = 0; p < r.image.size(); ++p) {
        error[p] = glm::length(r.image[p] - r.other[p]);
        sum += error[p];
        visible += error[p] > 1.0f / 255.0f;
    }
    float most = *std::max_element(error.begin(), error.end());
    stage_file(outputs, o.error_heatmap, heatmap_png(error, r.width, r.height, most), "the error heatmap");
    if (!o.quiet)
        std::fprintf(stderr, "shellmarch: deep vs single-fragment: max L2 %.4f, mean %.5f, %llu pixels differ by more than 1/255\n",
                     most, sum / double(r.image.size()), (unsigned long long)visible);
    return {{"max_l2", most}, {"mean_l2", sum / double(r.image.size())}, {"pixels_over_1_255", visible}};
}

void print_frame(const RenderOptions& o, const nlohmann::json& f, const FrameResult& r, int ranks) {
    if (o.quiet) return;
    std::fprintf(stderr, "shellmarch: %ux%u, %d rank%s: integrate %.1f ms, exchange %.1f ms, composite %.1f ms, gather %.1f ms, %llu fragments\n",
                 r.width, r.height, ranks, ranks == 1 ? "" : "s", f["integrate_ms"].get<double>(), f["exchange_ms"].get<double>(),
                 f["composite_ms"].get<double>(), f["gather_ms"].get<double>(), (unsigned long long)f["fragments"].get<uint64_t>());
}

// Rank 0's side of a render: frames requested one after another, outputs written as they come.
void render_frames(const RenderOptions& o, const CheckedOptions& c, Session& session, Progress& progress,
                   std::chrono::steady_clock::time_point t_start, StagedOutputs& outputs) {
    FrameRequest request;
    request.settings = frame_settings(c, o, session);
    request.compositor = o.compositor == "single" ? Compositor::Single : Compositor::Deep;
    if (!o.stats.empty()) request.extras |= SM_EXTRA_TIMED;
    if (!o.heatmap.empty()) request.extras |= SM_EXTRA_COUNTS;
    if (!o.error_heatmap.empty()) request.extras |= SM_EXTRA_OTHER;
    // The frames to render: a timestep each (a movie), a view each (an orbit), or one.
    struct Shot {
        int timestep, number;
        float yaw_deg;
    };
    std::vector<Shot> shots;
    for (int n : frame_numbers(c))
        shots.push_back(c.orbit ? Shot{session.timestep, n, 360.0f * float(n) / float(c.orbit)} : Shot{n, n, 0.0f});
    const bool sequence = !shots.empty();
    if (!sequence) shots.push_back({session.timestep, 0, 0.0f});
    if (!c.timesteps.empty() && size_t(c.timesteps.back()) >= session.data.timesteps)
        throw InputError(o.path + ": --timesteps goes to " + std::to_string(c.timesteps.back()) + ", but the file has timesteps 0 to " +
                         std::to_string(session.data.timesteps - 1));
    const CameraPose start = request.settings.view;
    // An orbit keeps the eye's distance from the look-at point, so its first view stands for all.
    float least = smallest_dt(session.data.lo, session.data.hi, start.eye);
    // A session's dt is its file's, not an option's.
    const std::string dt = o.session.empty() ? o.path + ": --dt" : o.session + ": \"dt\"";
    if (request.settings.dt < least)
        throw InputError(dt + " " + shortest(request.settings.dt) + " would take more than " +
                         shortest(SAMPLE_BUDGET) + " samples a ray; the smallest dt for this mesh and camera is " + shortest(least));
    nlohmann::json frames = nlohmann::json::array(), error_stats;
    FrameResult last;
    uint64_t lost = 0, empty = 0;
    if (sequence) progress.stage("rendering " + std::to_string(shots.size()) + " frames");
    for (size_t i = 0; i < shots.size(); ++i) {
        const Shot& shot = shots[i];
        ValuesResult values;
        if (!c.timesteps.empty()) {
            int next = i + 1 < shots.size() ? shots[i + 1].timestep : -1;
            values = request_values(session, session.field, shot.timestep, o.no_prefetch ? -1 : next);
        }
        if (c.orbit) request.settings.view = orbit(start, shot.yaw_deg, 0.0f);
        last = request_frame(session, request);
        nlohmann::json f = frame_json(last, request, ms_since(t_start));
        if (!c.timesteps.empty()) {
            f["timestep"] = shot.timestep;
            f["values_stall_ms"] = values.stall_ms;
        }
        if (c.orbit) f["yaw_deg"] = shot.yaw_deg;
        if (sequence && !o.out.empty())
            stage_file(outputs, frame_path(o.out, shot.number), png_rgb(last.image, last.width, last.height, c.background), "the PNG");
        if (sequence) progress.update(double(i + 1) / double(shots.size()));
        lost += f["lost_segments"].get<uint64_t>();
        empty += f["fragments"].get<uint64_t>() == 0;
        frames.push_back(f);
    }
    if (empty > 0) {
        std::string which = shots.size() == 1 ? "the frame shows" : std::to_string(empty) + " of " + std::to_string(shots.size()) + " frames show";
        Progress::warn(o.path + ": " + which + " nothing: " + why_empty(request.settings, field_range(session.data, session.field), session.field));
    }
    if (sequence) {
        progress.done();
    } else {
        if (!o.out.empty()) stage_file(outputs, o.out, png_rgb(last.image, last.width, last.height, c.background), "the PNG");
        if (!o.out_raw.empty()) stage_file(outputs, o.out_raw, raw_rgba(last.image), "the raw image");
        if (!o.heatmap.empty()) write_heatmaps(outputs, o.heatmap, last.counts, last.width, last.height);
        if (!o.error_heatmap.empty()) error_stats = write_error_heatmap(outputs, o, last);
    }
    if (lost > 0)
        Progress::warn(o.path + ": " + std::to_string(lost) +
                       " ray segments lost their way through the mesh and were cut short; most likely its connectivity "
                       "is broken (cells that share no face with the neighbour their face names)");
    if (!o.stats.empty()) {
        MemoryReport memory;
        nlohmann::json j = {{"frames", frames},
                            {"ranks", ranks_json(last.ranks, memory)},
                            {"compositor", o.compositor},
                            {"device", session.device},
                            {"traversal", session.traversal},
                            {"sampler", sampler_name(o.sampler)},
                            {"field", session.field},
                            {"size", {last.width, last.height}},
                            {"dt", request.settings.dt},
                            {"unit_distance", request.settings.unit_distance}};
        j["memory"] = memory_json(memory);
        j["memory"]["traversal_bytes"] = memory.traversal;
        if (!error_stats.is_null()) j["error_heatmap"] = error_stats;
        stage_file(outputs, o.stats, j.dump(2) + "\n", "the statistics");
    }
    print_frame(o, frames.back(), last, session.job->size);
}

}  // namespace

void parse_light(const std::string& text, Shading& s, const std::string& what) {
    glm::dvec3 light(0.0);
    const bool point = text.rfind("point:", 0) == 0;
    if (text != "headlight") {
        auto l = numbers(what, point ? text.substr(6) : text, ',', 3);
        light = {l[0], l[1], l[2]};
        if (!point && light == glm::dvec3(0.0)) throw InputError(what + ": expected headlight, x,y,z toward the light or point:x,y,z, not 0,0,0");
    }
    s.light = light;  // only once it is known good: a viewer's light stays as it was on a bad script line
    s.point_light = point;
}

int run_render(const RenderOptions& given, const MpiJob& job) {
    CheckedOptions checked;
    RenderOptions o;
    try {
        std::optional<TransferFunction> session_tf;
        o = with_session(given, session_tf);
        checked = check_options(o, job.size);
        if (session_tf) checked.tf = session_tf;
        // Thesis 3.4: the effects march rays that leave a rank's clusters.
        const Shading& sh = checked.settings.shading;
        if (lit(sh) && job.size > 1)
            throw InputError((!o.session.empty() ? o.session + ": \"shading\""
                              : sh.model != SM_SHADING_NONE ? "--shading phong" : sh.shadows ? "--shadows" : "--ao") +
                             ": lighting needs the whole mesh on one rank (thesis 3.4); run without mpirun, or with -np 1");
    } catch (const InputError& e) {
        throw OptionError(e.what());
    }
    auto t_start = std::chrono::steady_clock::now();
    Progress progress(!o.quiet && job.rank == 0);
    SessionOptions so;
    so.path = o.path;
    so.load = o.load;
    so.load.values_field = o.field;
    so.load.values_timestep = checked.timesteps.empty() ? o.timestep : checked.timesteps.front();
    so.reference = o.reference;
    so.traversal = o.traversal;
    so.sampler = o.sampler;
    so.device = o.device;
    so.quiet = o.quiet;
    Session session;
    if (!start_session(session, so, job, progress)) return 0;
    StagedOutputs outputs;
    try {
        render_frames(o, checked, session, progress, t_start, outputs);
        commit_outputs(outputs);
    } catch (const InputError& e) {
        // An option that only the loaded mesh shows wrong: the workers are let go, and rank 0
        // alone reports it, as it reports any other mistake in the options.
        close_session(session);
        throw OptionError(e.what());
    }
    close_session(session);
    return 0;
}

}  // namespace sm
