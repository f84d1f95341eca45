#include "app/render.h"

#include "app/image_io.h"
#include "app/output_files.h"
#include "app/session.h"
#include "app/camera.h"
#include "app/session_file.h"
#include "app/stats.h"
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
std::vector<int> frame_numbers(const RenderOptions& o) {
    std::vector<int> numbers = o.timesteps;
    for (int i = 0; i < o.orbit; ++i) numbers.push_back(i);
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
void check_outputs(const RenderOptions& o, int ranks) {
    Outputs files;
    if (!o.out.empty()) {
        std::vector<int> frames = frame_numbers(o);
        if (frames.empty()) files.emplace_back("--out", o.out);
        for (int n : frames) files.emplace_back("--out", frame_path(o.out, n));
    }
    for (const auto& [option, path] : {std::pair{"--out-raw", o.out_raw}, std::pair{"--stats", o.stats}, std::pair{"--error-heatmap", o.error_heatmap}})
        if (!path.empty()) files.emplace_back(option, path);
    for (const auto& [option, path] : files) check_output_path(option, path);
    if (!o.heatmap.empty()) check_heatmap(o.heatmap, ranks, files);
    check_distinct_outputs(files);
}

// What each option cannot tell alone: options that need another, and the outputs. Every rank
// checks them alike, before the mesh is read, so that a typo does not cost a long load and a
// mistake ends every rank the same way.
void check_options(RenderOptions& o, int ranks) {
    FrameChoices& f = o.frame;
    Shading& sh = f.shading;
    const Shading defaults;
    if (sh.ao_radius != defaults.ao_radius && sh.ao_rays == 0) throw InputError("--ao-radius: the occlusion rays' length; give --ao N too");
    if (sh.shadow_step != defaults.shadow_step && !sh.shadows && sh.ao_rays == 0)
        throw InputError("--shadow-step: the shadow and occlusion rays' sample spacing; give --shadows or --ao N too");
    if (sh.model == SM_SHADING_NONE && (sh.ambient != defaults.ambient || sh.diffuse != defaults.diffuse ||
                                        sh.specular != defaults.specular || sh.shininess != defaults.shininess))
        throw InputError("--phong: Phong's weights light samples only with --shading phong");
    if (!uses_light(sh) && (sh.light != defaults.light || sh.point_light))
        throw InputError("--light lights samples only with --shading phong or --shadows");
    if (lit(sh) && o.session.sampler == Sampler::PointQuery)
        throw InputError("--shading phong, --shadows, --ao: the point-query sampler does not light samples; leave out --sampler point-query");
    if (!o.timesteps.empty() && o.orbit) throw InputError("--timesteps and --orbit: one at a time");
    if (!o.timesteps.empty() || o.orbit) {
        const char* option = o.orbit ? "--orbit" : "--timesteps";
        if (o.out.empty() && !o.orbit) throw InputError("--timesteps: needs --out with a %d for the timestep");
        if (!o.out.empty()) check_frame_pattern(option, o.out);
        if (!o.out_raw.empty() || !o.heatmap.empty() || !o.error_heatmap.empty())
            throw InputError(std::string(option) + ": --out-raw, --heatmap and --error-heatmap are for one frame; leave them out");
    }
    check_outputs(o, ranks);
}

// --session: the frame its file describes, its field and its timestep, in place of the options
// it excludes.
void apply_session_file(RenderOptions& o) {
    SessionFile v = read_session_file(o.session_file);
    o.frame = frame_choices(v);
    o.session.load.values_field = v.field;
    o.session.load.values_timestep = v.timestep;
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
    if (!o.session.quiet)
        std::fprintf(stderr, "shellmarch: deep vs single-fragment: max L2 %.4f, mean %.5f, %llu pixels differ by more than 1/255\n",
                     most, sum / double(r.image.size()), (unsigned long long)visible);
    return {{"max_l2", most}, {"mean_l2", sum / double(r.image.size())}, {"pixels_over_1_255", visible}};
}

void print_frame(const RenderOptions& o, const nlohmann::json& f, const FrameResult& r, int ranks) {
    if (o.session.quiet) return;
    std::fprintf(stderr, "shellmarch: %ux%u, %d rank%s: integrate %.1f ms, exchange %.1f ms, composite %.1f ms, gather %.1f ms, %llu fragments\n",
                 r.width, r.height, ranks, ranks == 1 ? "" : "s", f["integrate_ms"].get<double>(), f["exchange_ms"].get<double>(),
                 f["composite_ms"].get<double>(), f["gather_ms"].get<double>(), (unsigned long long)f["fragments"].get<uint64_t>());
}

// Rank 0's side of a render: frames requested one after another, outputs written as they come.
void render_frames(const RenderOptions& o, Session& session, Progress& progress, std::chrono::steady_clock::time_point t_start,
                   StagedOutputs& outputs) {
    FrameRequest request;
    request.settings = frame_settings(o.frame, session.data, session.field);
    request.compositor = o.frame.compositor;
    if (!o.stats.empty()) request.extras |= SM_EXTRA_TIMED;
    if (!o.heatmap.empty()) request.extras |= SM_EXTRA_COUNTS;
    if (!o.error_heatmap.empty()) request.extras |= SM_EXTRA_OTHER;
    // The frames to render: a timestep each (a movie), a view each (an orbit), or one.
    struct Shot {
        int timestep, number;
        float yaw_deg;
    };
    std::vector<Shot> shots;
    for (int n : frame_numbers(o))
        shots.push_back(o.orbit ? Shot{session.timestep, n, 360.0f * float(n) / float(o.orbit)} : Shot{n, n, 0.0f});
    const bool sequence = !shots.empty();
    if (!sequence) shots.push_back({session.timestep, 0, 0.0f});
    const std::string& path = o.session.path;
    if (!o.timesteps.empty() && size_t(o.timesteps.back()) >= session.data.timesteps)
        throw InputError(path + ": --timesteps goes to " + std::to_string(o.timesteps.back()) + ", but the file has timesteps 0 to " +
                         std::to_string(session.data.timesteps - 1));
    const CameraPose start = request.settings.view;
    // An orbit keeps the eye's distance from the look-at point, so its first view stands for all.
    float least = smallest_dt(session.data.lo, session.data.hi, start.eye);
    // A session's dt is its file's, not an option's.
    const std::string dt = o.session_file.empty() ? path + ": --dt" : o.session_file + ": \"dt\"";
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
        if (!o.timesteps.empty()) {
            int next = i + 1 < shots.size() ? shots[i + 1].timestep : -1;
            values = request_values(session, session.field, shot.timestep, o.session.prefetch ? next : -1);
        }
        if (o.orbit) request.settings.view = orbit(start, shot.yaw_deg, 0.0f);
        last = request_frame(session, request);
        nlohmann::json f = frame_stats(last);
        f["total_ms"] = ms_since(t_start);
        if (!o.timesteps.empty()) {
            f["timestep"] = shot.timestep;
            f["values_stall_ms"] = values.stall_ms;
        }
        if (o.orbit) f["yaw_deg"] = shot.yaw_deg;
        if (sequence && !o.out.empty())
            stage_file(outputs, frame_path(o.out, shot.number), png_rgb(last.image, last.width, last.height, o.frame.background), "the PNG");
        if (sequence) progress.update(double(i + 1) / double(shots.size()));
        lost += f["lost_segments"].get<uint64_t>();
        empty += f["fragments"].get<uint64_t>() == 0;
        frames.push_back(f);
    }
    if (empty > 0) {
        std::string which = shots.size() == 1 ? "the frame shows" : std::to_string(empty) + " of " + std::to_string(shots.size()) + " frames show";
        Progress::warn(path + ": " + which + " nothing: " + why_empty(request.settings, field_range(session.data, session.field), session.field));
    }
    if (sequence) {
        progress.done();
    } else {
        if (!o.out.empty()) stage_file(outputs, o.out, png_rgb(last.image, last.width, last.height, o.frame.background), "the PNG");
        if (!o.out_raw.empty()) stage_file(outputs, o.out_raw, raw_rgba(last.image), "the raw image");
        if (!o.heatmap.empty()) write_heatmaps(outputs, o.heatmap, last.counts, last.width, last.height);
        if (!o.error_heatmap.empty()) error_stats = write_error_heatmap(outputs, o, last);
    }
    if (lost > 0)
        Progress::warn(path + ": " + std::to_string(lost) +
                       " ray segments lost their way through the mesh and were cut short; most likely its connectivity "
                       "is broken (cells that share no face with the neighbour their face names)");
    if (!o.stats.empty()) {
        MemoryReport memory;
        nlohmann::json j = {{"frames", frames},
                            {"ranks", rank_stats(last.ranks, memory)},
                            {"compositor", compositor_name(o.frame.compositor)},
                            {"device", session.device},
                            {"traversal", session.traversal},
                            {"sampler", sampler_name(o.session.sampler)},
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

int run_render(const RenderOptions& given, const MpiJob& job) {
    RenderOptions o = given;
    try {
        if (!o.session_file.empty()) apply_session_file(o);
        check_options(o, job.size);
        // Thesis 3.4: the effects march rays that leave a rank's clusters.
        const Shading& sh = o.frame.shading;
        if (lit(sh) && job.size > 1)
            throw InputError((!o.session_file.empty() ? o.session_file + ": \"shading\""
                              : sh.model != SM_SHADING_NONE ? "--shading phong" : sh.shadows ? "--shadows" : "--ao") +
                             ": lighting needs the whole mesh on one rank (thesis 3.4); run without mpirun, or with -np 1");
    } catch (const InputError& e) {
        throw OptionError(e.what());
    }
    auto t_start = std::chrono::steady_clock::now();
    Progress progress(!o.session.quiet && job.rank == 0);
    if (!o.timesteps.empty()) o.session.load.values_timestep = o.timesteps.front();
    Session session;
    if (!start_session(session, o.session, job, progress)) return 0;
    StagedOutputs outputs;
    try {
        render_frames(o, session, progress, t_start, outputs);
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
