#include "app/session.h"

#include "mpi/assignment.h"
#include "renderer/mesh/progress.h"
#include "renderer/mesh/vtk_io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>

namespace sm {
namespace {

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

// What one rank holds of the dataset once loaded.
struct RankPart {
    ClusterSurvey survey;    // rank 0 of several: the whole dataset's clusters
    std::vector<int> owner;  // several ranks: each cluster's rank
    std::vector<Cluster> clusters;
    std::vector<std::vector<double>> values;
    std::vector<Field> fields;  // with the ranges over what this rank read
    std::string field;
    glm::dvec3 origin{0.0};     // what the points are relative to, the same on every rank
};

void widen(std::vector<Field>& into, const std::vector<Field>& from) {
    for (const Field& f : from) {
        auto it = std::find_if(into.begin(), into.end(), [&](const Field& g) { return g.name == f.name; });
        if (it == into.end()) {
            into.push_back(f);
            continue;
        }
        it->range[0] = std::min(it->range[0], f.range[0]);
        it->range[1] = std::max(it->range[1], f.range[1]);
    }
}

// Rank 0 surveys the clusters and assigns them to the workers. A piece that is one cluster is
// read by its owner alone; a piece cut into several is read once, by rank 0, which sends each of
// its clusters to its owner, so that no worker reads a piece whole for a part of it.
RankPart load_rank_part(Session& s, LoadOptions load, Progress& progress) {
    const MpiJob& job = *s.job;
    const std::string& path = s.options.path;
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
        broadcast_value(part.survey.origin);
        load.origin = part.survey.origin;
        part.origin = part.survey.origin;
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
    part.fields = part.survey.fields;
    for (Field& f : part.fields) f.range[0] = INFINITY, f.range[1] = -INFINITY;
    auto load_some = [&](const LoadOptions& options) {
        Dataset ds = load_dataset(path, options, progress);
        part.field = ds.values_field;
        widen(part.fields, ds.fields);
        return ds;
    };
    auto any = [](const std::vector<bool>& v) { return std::find(v.begin(), v.end(), true) != v.end(); };
    if (job.size == 1 || any(load.keep)) {
        Dataset ds = load_some(load);
        part.origin = ds.origin;
        part.clusters = std::move(ds.clusters);
        part.values = std::move(ds.values);
        s.own = timestep_source(ds, load, part.clusters);
    }
    if (job.rank == 0 && any(shipped)) {
        LoadOptions cut = load;
        cut.keep = shipped;
        Dataset ds = load_some(cut);
        progress.stage("sending clusters to their ranks");
        for (size_t c = 0, k = 0; c < shipped.size(); ++c) {
            if (!shipped[c]) continue;
            send_bytes(part.owner[c], serialize_cluster(ds.clusters[k], ds.values[k]));
            s.shipped_owner.push_back(part.owner[c]);
            ++k;
        }
        s.shipped = timestep_source(ds, load, ds.clusters);
        progress.done();
        return part;
    }
    for (size_t c = 0; c < shipped.size(); ++c) {
        if (!shipped[c] || part.owner[c] != job.rank) continue;
        part.clusters.emplace_back();
        part.values.emplace_back();
        deserialize_cluster(receive_bytes(0), part.clusters.back(), part.values.back());
        ++s.base.received_clusters;
    }
    return part;
}

// Field names in rank 0's order, and each one's range over every rank.
std::vector<FieldRange> reduce_fields(const std::vector<Field>& mine) {
    std::string names;
    for (const Field& f : mine) names += f.name + '\n';
    broadcast_text(names);
    std::vector<FieldRange> fields;
    std::string name;
    for (char c : names) {
        if (c != '\n') {
            name += c;
            continue;
        }
        FieldRange f{name, {INFINITY, -INFINITY}};
        auto it = std::find_if(mine.begin(), mine.end(), [&](const Field& g) { return g.name == name; });
        if (it != mine.end()) f.range[0] = it->range[0], f.range[1] = it->range[1];
        reduce_range(f.range);
        if (f.range[0] > f.range[1]) f.range[0] = f.range[1] = 0.0;  // no finite value on any rank
        fields.push_back(f);
        name.clear();
    }
    return fields;
}

Histogram histogram(const Session& s) {
    Histogram h{};
    const FieldRange& f = field_range(s.data, s.field);
    double lo = f.range[0], span = f.range[1] - f.range[0];
    const ValueMap& m = s.scene.value_map;
    for (const std::vector<float>& values : s.scene.scalars)
        for (float v : values) {
            if (!std::isfinite(v)) continue;
            double u = span > 0 ? (v * m.scale + m.offset - lo) / span : 0.0;
            h[std::min<size_t>(SM_HISTOGRAM_BINS - 1, size_t(std::clamp(u, 0.0, 1.0) * SM_HISTOGRAM_BINS))]++;
        }
    return h;
}

// Rank 0 sends each cluster it cut its values; the owners take theirs after their own.
std::vector<std::vector<float>> exchange_shipped(Session& s, const std::string& field, int timestep,
                                                 std::vector<std::vector<float>> own, const std::vector<std::vector<float>>& shipped) {
    if (s.job->rank == 0)
        for (size_t k = 0; k < shipped.size(); ++k) {
            const auto* bytes = reinterpret_cast<const uint8_t*>(shipped[k].data());
            send_bytes(s.shipped_owner[k], std::vector<uint8_t>(bytes, bytes + shipped[k].size() * sizeof(float)));
        }
    std::vector<std::vector<float>> values = std::move(own);
    for (size_t c = s.own.piece.size(); c < s.scene.clusters.size(); ++c) {
        std::vector<uint8_t> bytes = receive_bytes(0);
        size_t points = s.scene.clusters[c].points.size();
        if (bytes.size() != points * sizeof(float))
            throw std::runtime_error("rank 0 sent " + std::to_string(bytes.size()) + " bytes of " + field + " at timestep " +
                                     std::to_string(timestep) + " for a cluster of " + std::to_string(points) + " points");
        values.emplace_back(points);
        std::memcpy(values.back().data(), bytes.data(), bytes.size());
    }
    return values;
}

// The field's values as the scene stores them, with the map of its range over every rank.
ValueMap field_map(const Session& s, const std::string& field) {
    const FieldRange& f = field_range(s.data, field);
    return value_map(f.range[0], f.range[1]);
}

std::vector<std::vector<float>> read_stored(const Session& s, const TimestepSource& source, const std::string& field, int timestep) {
    return stored_values(read_values(source, field, size_t(timestep)), field_map(s, field));
}

// Reads ahead on a thread of its own. A rank whose clusters are all its own stages them
// straight into the renderer (stage_values); one with received clusters stages at SetValues,
// when rank 0 sends their values.
void start_prefetch(Session& s, const std::string& field, int timestep) {
    Prefetch& p = s.prefetch;
    p.field = field;
    p.timestep = timestep;
    p.staged = false;
    p.done = std::async(std::launch::async, [&s, &p, field, timestep] {
        p.own = read_stored(s, s.own, field, timestep);
        if (!s.scene.clusters.empty() && p.own.size() == s.scene.clusters.size()) {
            stage_values(s.renderer, std::move(p.own));
            p.staged = true;
        }
        p.shipped = read_stored(s, s.shipped, field, timestep);
    });
}

struct ValuesReport {
    double stall_ms = 0.0;
    uint32_t prefetched = 1;
    Histogram histogram{};
};

// Gathered on rank 0.
std::vector<ValuesReport> serve_values(Session& s, const FrameRequest& r) {
    auto t0 = std::chrono::steady_clock::now();
    const std::string field = r.field;
    Prefetch& p = s.prefetch;
    const bool hit = p.timestep == r.timestep && p.field == field;
    if (p.timestep >= 0) {
        p.done.get();  // an exception on the reading thread surfaces here
        p.timestep = -1;
    }
    // The values already shown need no reading: only the read-ahead below.
    const bool shown = !hit && field == s.field && r.timestep == s.timestep;
    if (!shown) {
        std::vector<std::vector<float>> own = hit ? std::move(p.own) : read_stored(s, s.own, field, r.timestep);
        std::vector<std::vector<float>> shipped = hit ? std::move(p.shipped) : read_stored(s, s.shipped, field, r.timestep);
        std::vector<std::vector<float>> values = exchange_shipped(s, field, r.timestep, std::move(own), shipped);
        if (!s.scene.clusters.empty()) {
            if (!(hit && p.staged)) stage_values(s.renderer, std::move(values));
            swap_values(s.renderer, s.scene);
            s.scene.value_map = field_map(s, field);
        }
    }
    s.field = field;
    s.timestep = r.timestep;
    ValuesReport mine{ms_since(t0), hit || shown ? 1u : 0u, histogram(s)};
    if (r.prefetch >= 0 && size_t(r.prefetch) < s.data.timesteps) start_prefetch(s, field, r.prefetch);
    return gather(mine);
}

FrameResult frame_result(const FrameRequest& r) {
    FrameResult out;
    out.width = r.settings.width;
    out.height = r.settings.height;
    out.level = r.level;
    out.list_mode = r.settings.list_mode;
    return out;
}

// A job of one rank, whose own lists are the whole frame: composited on its device where the
// marcher left them (render_rank_image), with nothing to exchange.
FrameResult serve_render_alone(Session& s, const FrameRequest& r) {
    RankStats mine = s.base;
    auto t0 = std::chrono::steady_clock::now();
    GpuImage image = render_rank_image(s.renderer, s.scene, r.settings, mine.times);
    mine.exchange.composite_ms = mine.times.composite_ms;
    mine.fragments = std::accumulate(image.counts.begin(), image.counts.end(), uint64_t(0));
    mine.lost_segments = image.lost_segments;
    FrameResult out = frame_result(r);
    out.image = std::move(image.rgba);
    out.frame_ms = ms_since(t0);
    if (r.extras & SM_EXTRA_COUNTS) out.counts = gather_counts(*s.job, image.counts);
    out.ranks = gather(mine);
    return out;
}

FrameResult serve_render(Session& s, const FrameRequest& r) {
    const MpiJob& job = *s.job;
    if (job.size == 1 && s.renderer.ctx && !s.scene.clusters.empty() && r.compositor == Compositor::Deep && !(r.extras & SM_EXTRA_OTHER))
        return serve_render_alone(s, r);
    const bool timed = (r.extras & SM_EXTRA_TIMED) && job.size > 1;
    const FrameSettings& fs = r.settings;
    RankStats mine = s.base;
    if (timed) barrier();
    auto t0 = std::chrono::steady_clock::now();
    FragmentLists lists;
    if (!s.scene.clusters.empty()) {
        lists = render_rank(s.renderer, s.scene, fs, mine.times);
    } else {
        lists.width = fs.width;
        lists.height = fs.height;
        lists.counts.assign(size_t(fs.width) * fs.height, 0);
        lists.offsets.assign(lists.counts.size(), 0);
    }
    mine.fragments = lists.total();
    mine.lost_segments = lists.lost_segments;
    if (timed) barrier();
    Regions regions = make_regions(fs.width, fs.height, uint(job.size));
    const bool single = r.compositor == Compositor::Single;
    // A rank with a device composites its region there; one without (--reference, or no
    // clusters of its own) on the CPU.
    RegionCompositor compositor = [&](uint senders, uint64_t pixels, const std::vector<uint>& counts,
                                      const std::vector<Fragment>& fragments) {
        return s.renderer.ctx ? composite_on_device(*s.renderer.ctx, s.renderer.marcher.lists, senders, pixels, counts, fragments, fs.termination)
                              : composite_region(senders, pixels, counts, fragments, fs.termination);
    };
    FrameResult out = frame_result(r);
    out.image = deep_composite(job, single ? flatten(lists) : lists, regions, compositor, &mine.exchange);
    out.frame_ms = ms_since(t0);
    if (r.extras & SM_EXTRA_OTHER) out.other = deep_composite(job, single ? lists : flatten(lists), regions, compositor, nullptr);
    if (r.extras & SM_EXTRA_COUNTS) out.counts = gather_counts(job, lists.counts);
    out.ranks = gather(mine);
    return out;
}

FrameRequest values_request(const std::string& field, int timestep, int prefetch) {
    FrameRequest r;
    r.command = Command::SetValues;
    if (field.size() >= sizeof r.field) throw InputError("the field name '" + field + "' is longer than 255 bytes");
    std::copy(field.begin(), field.end(), r.field);
    r.timestep = timestep;
    r.prefetch = prefetch;
    return r;
}

}  // namespace

void open_session(Session& s, const SessionOptions& options, const MpiJob& job, Progress& progress) {
    if (options.reference && options.sampler == Sampler::PointQuery)
        throw InputError("--sampler point-query: the CPU reference only marches; leave out --reference");
    s.job = &job;
    s.options = options;
    s.timestep = int(options.load.values_timestep);
    // Before loading, so that a device that is not there costs no wait.
    std::optional<DeviceDescription> device;
    if ((job.size == 1 || job.rank != 0) && !options.reference) device = pick_device(job.local_rank, options.device);
    RankPart part = load_rank_part(s, options.load, progress);
    // A worker given only clusters rank 0 cut has read no file: the field is rank 0's word.
    s.field = part.field;
    broadcast_text(s.field);
    s.data.fields = reduce_fields(part.fields);
    const bool whole = job.size == 1;
    if (!part.clusters.empty()) {
        progress.stage("connectivity and shells");
        ValueMap map = field_map(s, s.field);
        s.scene = make_scene(std::move(part.clusters), stored_values(part.values, map), part.origin, map);
        progress.done();
    }
    for (size_t i = 0; i < s.scene.clusters.size(); ++i) {
        s.base.memory += memory_report(s.scene.clusters[i], s.scene.topology[i]);
        s.base.cells += s.scene.clusters[i].cell_count();
    }
    s.base.clusters = s.scene.clusters.size();
    if (job.rank == 0) {
        s.data.lo = whole ? s.scene.lo : part.origin + glm::dvec3(part.survey.lo);
        s.data.hi = whole ? s.scene.hi : part.origin + glm::dvec3(part.survey.hi);
        s.data.cells = whole ? s.base.cells : std::accumulate(part.survey.cells.begin(), part.survey.cells.end(), uint64_t(0));
        s.data.timesteps = whole ? s.own.series ? s.own.series->times.size() : 1 : part.survey.times.size();
        if (whole) {
            s.owner_lines.push_back("rank 0 renders " + std::to_string(s.scene.clusters.size()) + " cluster" +
                                    (s.scene.clusters.size() == 1 ? "" : "s") + " (" + std::to_string(s.data.cells) + " cells)");
        } else {
            s.owner_lines.push_back(std::to_string(part.owner.size()) + " clusters over " + std::to_string(job.size) +
                                    " ranks; rank 0 displays");
            for (int r = 1; r < job.size; ++r) {
                uint64_t n = 0;
                std::string list = cluster_list(part.owner, r, n, part.survey.cells);
                s.owner_lines.push_back("rank " + std::to_string(r) + " renders clusters " + list + " (" + std::to_string(n) + " cells)");
            }
        }
    }
    broadcast_value(s.data.lo);
    broadcast_value(s.data.hi);
    broadcast_value(s.data.cells);
    broadcast_value(s.data.timesteps);
    if (!s.scene.clusters.empty()) {
        create_rank_renderer(s.renderer, s.scene, device ? &*device : nullptr, options.traversal, options.sampler);
        copy_text(s.renderer.device, s.base.device);
        copy_text(traversal_in_use(s.renderer), s.base.traversal);
    }
    copy_text(job.host, s.base.host);
    s.base.memory.traversal = traversal_bytes(s.renderer);
    s.device = whole ? s.renderer.device : options.reference ? "CPU reference" : "Vulkan on each worker";
    // Rank 0 names what renders on each rank, in the line that says what the rank renders; the
    // traversal is the ranks' one, or "mixed" where their devices differ in it.
    std::vector<RankStats> ranks = gather(s.base);
    s.traversal = whole || options.reference ? traversal_in_use(s.renderer) : "";
    for (size_t r = 0; r < ranks.size(); ++r) {
        size_t line = whole ? 0 : r;
        if (!ranks[r].device[0] || line >= s.owner_lines.size()) continue;
        if (!whole) s.traversal = s.traversal.empty() || s.traversal == ranks[r].traversal ? ranks[r].traversal : "mixed";
        s.owner_lines[line] += std::string(" on ") + ranks[r].device + (whole ? "" : std::string(" (") + ranks[r].host + ")") +
                               ", shell traversal " + ranks[r].traversal;
    }
    if (s.traversal.empty()) s.traversal = traversal_name(options.traversal);  // no rank renders
}

bool start_session(Session& s, const SessionOptions& options, const MpiJob& job, Progress& progress) {
    open_session(s, options, job, progress);
    if (job.rank != 0) {
        serve_requests(s);
        return false;
    }
    if (!options.quiet)
        for (const std::string& line : s.owner_lines) std::fprintf(stderr, "shellmarch: %s\n", line.c_str());
    return true;
}

const FieldRange& field_range(const DatasetSummary& data, const std::string& field) {
    auto it = std::find_if(data.fields.begin(), data.fields.end(), [&](const FieldRange& f) { return f.name == field; });
    if (it == data.fields.end()) throw InputError("no field '" + field + "'");
    return *it;
}

FrameSettings default_settings(const DatasetSummary& data, const std::string& field) {
    const FieldRange& f = field_range(data, field);
    return default_settings(data.lo, data.hi, data.cells, f.range[0], f.range[1]);
}

FrameSettings frame_settings(const FrameChoices& c, const DatasetSummary& data, const std::string& field) {
    // One table a frame: the viewer's frames bring their function, so the default is not tabulated for them.
    FrameSettings s = default_frame(data.lo, data.hi, data.cells);
    if (c.camera) s.view = *c.camera;
    s.width = c.width;
    s.height = c.height;
    if (c.dt) s.dt = *c.dt;
    if (c.unit_distance) s.unit_distance = *c.unit_distance;
    s.list_mode = c.fragments.list_mode;
    s.capacity = c.fragments.capacity;
    s.shading = c.shading;
    const FieldRange& f = field_range(data, field);
    TransferFunction tf = c.tf ? *c.tf : default_transfer_function(f.range[0], f.range[1]);
    if (c.tf_range) tf = rescale(tf, c.tf_range->x, c.tf_range->y);
    s.tf = tabulate(tf);
    return s;
}

FrameTotals frame_totals(const std::vector<RankStats>& ranks) {
    FrameTotals t;
    RankStats& most = t.slowest;
    for (const RankStats& x : ranks) {
        most.times.integrate_ms = std::max(most.times.integrate_ms, x.times.integrate_ms);
        most.times.segment_search_ms = std::max(most.times.segment_search_ms, x.times.segment_search_ms);
        most.times.compact_ms = std::max(most.times.compact_ms, x.times.compact_ms);
        most.exchange.exchange_ms = std::max(most.exchange.exchange_ms, x.exchange.exchange_ms);
        most.exchange.composite_ms = std::max(most.exchange.composite_ms, x.exchange.composite_ms);
        most.exchange.gather_ms = std::max(most.exchange.gather_ms, x.exchange.gather_ms);
        t.fragments += x.fragments;
        t.lost_segments += x.lost_segments;
        t.bytes_sent += x.exchange.bytes_sent;
    }
    return t;
}

FrameResult request_frame(Session& s, const FrameRequest& request) {
    FrameRequest r = request;
    r.command = Command::Render;
    broadcast_value(r);
    return serve_render(s, r);
}

ValuesResult request_values(Session& s, const std::string& field, int timestep, int prefetch) {
    FrameRequest r = values_request(field, timestep, prefetch);
    broadcast_value(r);
    ValuesResult out;
    for (const ValuesReport& v : serve_values(s, r)) {
        out.stall_ms = std::max(out.stall_ms, v.stall_ms);
        out.prefetched = out.prefetched && v.prefetched;
        for (size_t b = 0; b < SM_HISTOGRAM_BINS; ++b) out.histogram[b] += v.histogram[b];
    }
    return out;
}

void serve_requests(Session& s) {
    for (;;) {
        FrameRequest r;
        broadcast_value(r);
        if (r.command == Command::Quit) break;
        if (r.command == Command::Render) serve_render(s, r);
        else serve_values(s, r);
    }
    close_session(s);
}

void close_session(Session& s) {
    if (s.job->rank == 0) {
        FrameRequest quit;
        quit.command = Command::Quit;
        broadcast_value(quit);
    }
    if (s.prefetch.timestep >= 0) {
        s.prefetch.done.wait();
        s.prefetch.timestep = -1;
    }
    destroy_rank_renderer(s.renderer);
}

}  // namespace sm
