#include "app/render.h"

#include "app/image_io.h"
#include "app/memory_json.h"
#include "mpi/assignment.h"
#include "mpi/exchange.h"
#include "renderer/mesh/progress.h"
#include "renderer/reference/cpu_marcher.h"
#include "renderer/vk/gpu_marcher.h"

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

std::vector<float> numbers(const std::string& option, const std::string& text, char sep, size_t count) {
    std::vector<float> v;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, sep)) {
        float x = 0.0f;
        try {
            size_t used = 0;
            x = std::stof(item, &used);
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

View parse_camera(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ':')) parts.push_back(item);
    if (parts.size() != 4) throw InputError("--camera: expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got '" + text + "'");
    View v;
    auto e = numbers("--camera eye", parts[0], ',', 3), l = numbers("--camera look-at", parts[1], ',', 3),
         u = numbers("--camera up", parts[2], ',', 3);
    v.eye = {e[0], e[1], e[2]};
    v.look = {l[0], l[1], l[2]};
    v.up = {u[0], u[1], u[2]};
    v.fovy_deg = numbers("--camera fovy", parts[3], ',', 1)[0];
    if (!(v.fovy_deg > 0.0f && v.fovy_deg < 180.0f)) throw InputError("--camera: fovy must be between 0 and 180 degrees");
    glm::vec3 f = v.look - v.eye;
    if (glm::length(f) == 0.0f) throw InputError("--camera: the eye and the look-at point are the same");
    if (glm::length(glm::cross(f, v.up)) == 0.0f) throw InputError("--camera: the up vector is parallel to the view direction");
    return v;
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

// What a rank reports of its part of a frame, gathered on rank 0 for --stats.
struct RankStats {
    uint64_t clusters = 0, cells = 0, fragments = 0;
    uint64_t received_clusters = 0;  // cut from a shared piece and sent by rank 0
    uint64_t lost_segments = 0;      // marches cut short where they lost their way: a broken mesh
    double integrate_ms = 0.0, segment_search_ms = 0.0;
    double compact_ms = 0.0;  // prefix sum and compaction on the device (step 1)
    ExchangeStats exchange;
    MemoryReport memory;
};

// The options as a frame needs them, every one checked before the mesh is read: a typo should
// not cost a long load. Every rank checks them alike, so a mistake ends every rank the same way.
struct CheckedOptions {
    FrameSettings settings;
    std::vector<float> tf_range;  // empty, or lo, hi
    glm::vec3 background{0.0f};
    std::optional<TransferFunction> tf;
};

CheckedOptions check_options(const RenderOptions& o) {
    CheckedOptions c;
    FrameSettings& s = c.settings;
    auto size = numbers("--size", o.size, 'x', 2);
    if (size[0] < 1 || size[1] < 1 || size[0] > 16384 || size[1] > 16384 || size[0] != std::floor(size[0]) ||
        size[1] != std::floor(size[1]))
        throw InputError("--size: expected WxH with whole numbers from 1 to 16384, got '" + o.size + "'");
    s.width = uint(size[0]);
    s.height = uint(size[1]);
    if (o.camera) s.view = parse_camera(*o.camera);
    if (o.dt && !(std::isfinite(*o.dt) && *o.dt > 0)) throw InputError("--dt: must be a positive number of world units");
    if (o.unit_distance && !(std::isfinite(*o.unit_distance) && *o.unit_distance > 0))
        throw InputError("--unit-distance: must be a positive number of world units");
    parse_fragments(o.fragments, s);
    if (!o.tf_range.empty()) {
        c.tf_range = numbers("--tf-range", o.tf_range, ',', 2);
        if (!(c.tf_range[1] > c.tf_range[0])) throw InputError("--tf-range: expected lo,hi with lo < hi");
    }
    auto bg = numbers("--background", o.background, ',', 3);
    for (float x : bg)
        if (x < 0.0f || x > 1.0f) throw InputError("--background: each of r,g,b must be between 0 and 1");
    c.background = {bg[0], bg[1], bg[2]};
    if (o.compositor != "deep" && o.compositor != "single")
        throw InputError("--compositor: expected deep or single, got '" + o.compositor + "'");
    if (!o.tf.empty()) c.tf = read_transfer_function(o.tf);
    return c;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string cluster_list(const std::vector<int>& owner, int rank, uint64_t& cells, const std::vector<uint64_t>& sizes) {
    std::string list;
    cells = 0;
    for (size_t c = 0; c < owner.size(); ++c) {
        if (owner[c] != rank) continue;
        list += (list.empty() ? "" : ", ") + std::to_string(c);
        cells += sizes[c];
    }
    return list.empty() ? "none" : list;
}

// What renders this rank's clusters: the GPU marcher, or the CPU reference. Built before the
// frame so that frame timings leave out BVH builds and pipeline compilation.
struct RankRenderer {
    std::optional<VulkanContext> ctx;
    GpuMarcher marcher;
    std::string device = "CPU reference";
};

void create_renderer(RankRenderer& r, const Scene& scene, bool reference) {
    if (reference) return;
    r.ctx = create_context(validation_requested());
    r.device = r.ctx->device_name;
    r.marcher = create_gpu_marcher(*r.ctx, scene);
}

FragmentLists render_lists(RankRenderer& r, const Scene& scene, const FrameSettings& s, RankStats& stats) {
    if (!r.ctx) {
        auto t0 = std::chrono::steady_clock::now();
        FragmentLists lists = render_cpu(scene, s);
        stats.integrate_ms = ms_since(t0);
        return lists;
    }
    GpuFrameTimes times;
    FragmentLists lists = render_gpu(r.marcher, scene, s, &times);
    stats.integrate_ms = times.integrate_ms;
    if (s.list_mode == SM_LISTS_STORE) stats.segment_search_ms = times.count_ms;
    stats.compact_ms = times.compact_ms;
    return lists;
}

void destroy_renderer(RankRenderer& r) {
    if (!r.ctx) return;
    destroy_gpu_marcher(r.marcher);
    uint32_t errors = *r.ctx->validation_errors;
    destroy_context(*r.ctx);
    r.ctx.reset();
    if (errors) throw VulkanError(std::to_string(errors) + " Vulkan validation errors (printed above)");
}

// What one rank holds of the dataset, and what rank 0 learnt assigning it.
struct RankPart {
    ClusterSurvey survey;     // rank 0 of several: the whole dataset's clusters
    std::vector<int> owner;   // several ranks: each cluster's rank
    std::vector<Cluster> clusters;
    std::vector<std::vector<float>> values;
    std::string field;
    double range[2] = {INFINITY, -INFINITY};  // the field's, over what this rank read
};

// Rank 0 surveys the clusters and assigns them to the workers. A piece that is one cluster is
// read by its owner alone; a piece cut into several is read once, by rank 0, which sends each of
// its clusters to its owner, so that no worker reads a piece whole for a part of it.
RankPart load_rank_part(const std::string& path, LoadOptions load, const MpiJob& job, Progress& progress, RankStats& stats) {
    RankPart part;
    std::vector<bool> shipped;  // per cluster: rank 0 sends it
    if (job.size > 1) {
        if (job.rank == 0) {
            part.survey = survey_clusters(path, load, progress);
            part.owner = assign_clusters(part.survey.cells, job.size - 1);
            for (int& r : part.owner) ++r;  // rank 0 displays
        }
        broadcast(part.owner);
        broadcast(part.survey.piece);
        const std::vector<uint>& pieces = part.survey.piece;
        std::map<uint, size_t> clusters_of;
        for (uint p : pieces) ++clusters_of[p];
        load.cluster_pieces = pieces;
        load.keep.resize(pieces.size());
        shipped.resize(pieces.size());
        for (size_t c = 0; c < pieces.size(); ++c) {
            shipped[c] = clusters_of[pieces[c]] > 1;
            load.keep[c] = part.owner[c] == job.rank && !shipped[c];
        }
    }
    part.field = part.survey.values_field;
    auto load_some = [&](const LoadOptions& options) {
        Dataset ds = load_dataset(path, options, progress);
        part.field = ds.values_field;
        auto fit = std::find_if(ds.fields.begin(), ds.fields.end(), [&](const Field& f) { return f.name == part.field; });
        part.range[0] = std::min(part.range[0], fit->range[0]);
        part.range[1] = std::max(part.range[1], fit->range[1]);
        return ds;
    };
    auto any = [](const std::vector<bool>& v) { return std::find(v.begin(), v.end(), true) != v.end(); };
    if (job.size == 1 || any(load.keep)) {
        Dataset ds = load_some(load);
        part.clusters = std::move(ds.clusters);
        part.values = std::move(ds.values);
    }
    if (job.rank == 0 && any(shipped)) {
        LoadOptions cut = load;
        cut.keep = shipped;
        Dataset ds = load_some(cut);
        progress.stage("sending clusters to their ranks");
        for (size_t c = 0, k = 0; c < shipped.size(); ++c) {
            if (!shipped[c]) continue;
            send_bytes(part.owner[c], serialize_cluster(ds.clusters[k], ds.values[k]));
            ++k;
        }
        progress.done();
        return part;
    }
    for (size_t c = 0; c < shipped.size(); ++c) {
        if (!shipped[c] || part.owner[c] != job.rank) continue;
        part.clusters.emplace_back();
        part.values.emplace_back();
        deserialize_cluster(receive_bytes(0), part.clusters.back(), part.values.back());
        ++stats.received_clusters;
    }
    return part;
}

void write_heatmaps(const std::string& dir, const std::vector<std::vector<uint>>& counts, uint width, uint height) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir)) throw InputError(dir + ": cannot create the heatmap folder");
    std::vector<float> all(counts[0].size(), 0.0f);
    for (const auto& c : counts)
        for (size_t p = 0; p < c.size(); ++p) all[p] += float(c[p]);
    float most = *std::max_element(all.begin(), all.end());
    for (size_t r = 0; r < counts.size(); ++r) {
        std::vector<float> v(counts[r].begin(), counts[r].end());
        write_heatmap(dir + "/fragments_rank" + std::to_string(r) + ".png", v, width, height, most);
    }
    write_heatmap(dir + "/fragments_all.png", all, width, height, most);
}

}  // namespace

int run_render(const RenderOptions& o, const MpiJob& job) {
    CheckedOptions checked;
    try {
        checked = check_options(o);
    } catch (const InputError& e) {
        throw OptionError(e.what());
    }
    FrameSettings s = checked.settings;
    const bool whole = job.size == 1;  // one rank renders everything: no survey, no exchange partners
    const bool talk = !o.quiet && job.rank == 0;
    Progress progress(talk);
    auto t_start = std::chrono::steady_clock::now();
    LoadOptions load = o.load;
    load.values_field = o.field;
    load.values_timestep = o.timestep;

    RankStats mine;
    RankPart part = load_rank_part(o.path, load, job, progress, mine);
    const ClusterSurvey& survey = part.survey;
    const std::vector<int>& owner = part.owner;
    std::string field = part.field;
    double* range = part.range;
    reduce_range(range);
    const bool has_clusters = !part.clusters.empty();
    Scene scene;
    if (has_clusters) {
        progress.stage("connectivity and shells");
        scene = make_scene(std::move(part.clusters), std::move(part.values));
        progress.done();
    }

    for (size_t i = 0; i < scene.clusters.size(); ++i) {
        mine.memory += memory_report(scene.clusters[i], scene.topology[i]);
        mine.cells += scene.clusters[i].cell_count();
    }
    mine.clusters = scene.clusters.size();
    if (job.rank == 0) {
        glm::vec3 lo = whole ? scene.lo : survey.lo, hi = whole ? scene.hi : survey.hi;
        uint64_t cells = whole ? mine.cells : std::accumulate(survey.cells.begin(), survey.cells.end(), uint64_t(0));
        if (talk && whole) {
            std::fprintf(stderr, "shellmarch: rank 0 renders %zu cluster%s (%llu cells)\n", scene.clusters.size(),
                         scene.clusters.size() == 1 ? "" : "s", (unsigned long long)cells);
        } else if (talk) {
            std::fprintf(stderr, "shellmarch: %zu clusters over %d ranks; rank 0 displays\n", owner.size(), job.size);
            for (int r = 1; r < job.size; ++r) {
                uint64_t n = 0;
                std::string list = cluster_list(owner, r, n, survey.cells);
                std::fprintf(stderr, "shellmarch: rank %d renders clusters %s (%llu cells)\n", r, list.c_str(), (unsigned long long)n);
            }
        }
        if (!o.camera) s.view = default_view(lo, hi);
        float diagonal = glm::length(hi - lo);
        s.dt = o.dt ? float(*o.dt) : diagonal / 500.0f;
        // ParaView's default unit distance: the size of an average cell.
        s.unit_distance = o.unit_distance ? float(*o.unit_distance)
                                          : diagonal / float(std::cbrt(double(std::max<uint64_t>(cells, 1))));
        TransferFunction tf = checked.tf ? *checked.tf : default_transfer_function(range[0], range[1]);
        if (!checked.tf_range.empty()) tf = rescale(tf, checked.tf_range[0], checked.tf_range[1]);
        s.tf = tabulate(tf);
    }
    int timestep = o.timestep;
    broadcast_frame(s, field, timestep);

    RankRenderer renderer;
    if (has_clusters) create_renderer(renderer, scene, o.reference);
    // Barriers only where the timings need them: the frame starts when every rank is ready, and
    // the exchange is not timed waiting for the slowest renderer.
    if (!o.stats.empty() && !whole) barrier();
    auto t_frame = std::chrono::steady_clock::now();
    FragmentLists lists;
    if (has_clusters) {
        lists = render_lists(renderer, scene, s, mine);
    } else {
        lists.width = s.width;
        lists.height = s.height;
        lists.counts.assign(size_t(s.width) * s.height, 0);
        lists.offsets.assign(lists.counts.size(), 0);
    }
    mine.fragments = lists.total();
    mine.lost_segments = lists.lost_segments;
    if (!o.stats.empty() && !whole) barrier();
    Regions regions = make_regions(s.width, s.height, uint(job.size));
    const bool single = o.compositor == "single";
    // A rank with a device composites its region there; one without (--reference, or no clusters
    // of its own) on the CPU.
    RegionCompositor compositor = composite_region;
    if (renderer.ctx)
        compositor = [&](uint senders, uint64_t pixels, const std::vector<uint>& counts, const std::vector<Fragment>& fragments) {
            return composite_on_device(*renderer.ctx, renderer.marcher.lists, senders, pixels, counts, fragments);
        };
    std::vector<glm::vec4> image = deep_composite(job, single ? flatten(lists) : lists, regions, compositor, &mine.exchange);
    double frame_ms = ms_since(t_frame);
    std::vector<glm::vec4> other;  // the other compositor's image, for --error-heatmap
    if (!o.error_heatmap.empty()) other = deep_composite(job, single ? lists : flatten(lists), regions, compositor, nullptr);
    destroy_renderer(renderer);
    std::vector<std::vector<uint>> counts;
    if (!o.heatmap.empty()) counts = gather_counts(job, lists.counts);
    std::vector<RankStats> ranks = gather(mine);
    if (job.rank != 0) return 0;
    double total_ms = ms_since(t_start);

    if (!o.out.empty()) write_png(o.out, image, s.width, s.height, checked.background);
    if (!o.out_raw.empty()) write_raw(o.out_raw, image);
    if (!o.heatmap.empty()) write_heatmaps(o.heatmap, counts, s.width, s.height);
    nlohmann::json error_stats;
    if (!o.error_heatmap.empty()) {
        std::vector<float> error(image.size());
        double sum = 0.0;
        uint64_t visible = 0;
        for (size_t p = 0; p < image.size(); ++p) {
            error[p] = glm::length(image[p] - other[p]);
            sum += error[p];
            visible += error[p] > 1.0f / 255.0f;
        }
        float most = *std::max_element(error.begin(), error.end());
        write_heatmap(o.error_heatmap, error, s.width, s.height, most);
        error_stats = {{"max_l2", most}, {"mean_l2", sum / double(image.size())}, {"pixels_over_1_255", visible}};
        if (!o.quiet)
            std::fprintf(stderr, "shellmarch: deep vs single-fragment: max L2 %.4f, mean %.5f, %llu pixels differ by more than 1/255\n",
                         most, sum / double(image.size()), (unsigned long long)visible);
    }

    RankStats most;  // the slowest rank in each phase
    uint64_t fragments = 0, bytes = 0, lost = 0;
    MemoryReport memory;
    nlohmann::json per_rank = nlohmann::json::array();
    for (size_t r = 0; r < ranks.size(); ++r) {
        const RankStats& x = ranks[r];
        most.integrate_ms = std::max(most.integrate_ms, x.integrate_ms);
        most.segment_search_ms = std::max(most.segment_search_ms, x.segment_search_ms);
        most.compact_ms = std::max(most.compact_ms, x.compact_ms);
        most.exchange.exchange_ms = std::max(most.exchange.exchange_ms, x.exchange.exchange_ms);
        most.exchange.composite_ms = std::max(most.exchange.composite_ms, x.exchange.composite_ms);
        most.exchange.gather_ms = std::max(most.exchange.gather_ms, x.exchange.gather_ms);
        fragments += x.fragments;
        lost += x.lost_segments;
        bytes += x.exchange.bytes_sent;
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
                            {"bytes_sent", x.exchange.bytes_sent}});
    }
    if (lost > 0)
        Progress::warn(o.path + ": " + std::to_string(lost) +
                       " ray segments lost their way through the mesh and were cut short; its connectivity is broken "
                       "(cells that share no face with the neighbour their face names)");
    if (!o.stats.empty()) {
        nlohmann::json frame = {{"integrate_ms", most.integrate_ms},
                                {"compact_ms", most.compact_ms},
                                {"exchange_ms", most.exchange.exchange_ms},
                                {"composite_ms", most.exchange.composite_ms},
                                {"gather_ms", most.exchange.gather_ms},
                                {"frame_ms", frame_ms},
                                {"compositing_share", frame_ms > 0.0 ? std::max(0.0, 1.0 - most.integrate_ms / frame_ms) : 0.0},
                                {"total_ms", total_ms},
                                {"fragments", fragments},
                                {"lost_segments", lost},
                                {"bytes_exchanged", bytes}};
        // Two-pass frames run the shell traversal alone first: the cost of the segment search.
        if (s.list_mode == SM_LISTS_STORE && !o.reference) frame["segment_search_ms"] = most.segment_search_ms;
        nlohmann::json j = {{"frames", {frame}},
                            {"ranks", per_rank},
                            {"compositor", o.compositor},
                            {"memory", memory_json(memory)},
                            {"device", whole ? renderer.device : o.reference ? "CPU reference" : "Vulkan on each worker"},
                            {"field", field},
                            {"size", {s.width, s.height}},
                            {"dt", s.dt},
                            {"unit_distance", s.unit_distance}};
        if (!error_stats.is_null()) j["error_heatmap"] = error_stats;
        std::ofstream out(o.stats);
        out << j.dump(2) << "\n";
        if (!out) throw InputError(o.stats + ": cannot write the statistics");
    }
    if (!o.quiet)
        std::fprintf(stderr, "shellmarch: %ux%u, %d rank%s: integrate %.1f ms, exchange %.1f ms, composite %.1f ms, gather %.1f ms, %llu fragments\n",
                     s.width, s.height, job.size, job.size == 1 ? "" : "s", most.integrate_ms, most.exchange.exchange_ms,
                     most.exchange.composite_ms, most.exchange.gather_ms, (unsigned long long)fragments);
    return 0;
}

}  // namespace sm
