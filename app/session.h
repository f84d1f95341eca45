// A session: every rank opens the dataset once, keeps its scene, renderer and frame targets, and
// serves rank 0's requests until rank 0 says quit. `render` (one frame, a movie, an orbit) and
// `view` (the window) are clients of the same loop; workers only ever act on a FrameRequest.
#pragma once

#include "app/options.h"
#include "mpi/exchange.h"
#include "renderer/rank_renderer.h"

#include <array>
#include <future>

namespace sm {

class Progress;

constexpr uint32_t SM_HISTOGRAM_BINS = 128;
using Histogram = std::array<uint64_t, SM_HISTOGRAM_BINS>;  // counts of point values over the field's range

enum class Command : uint32_t {
    Render,     // a frame at FrameRequest::settings
    SetValues,  // set_timestep and set_field alike: show `field` at `timestep`
    Quit,
};

// Render extras, as bits.
constexpr uint32_t SM_EXTRA_TIMED = 1;       // barriers around the phases, so their times are each rank's own
constexpr uint32_t SM_EXTRA_COUNTS = 2;      // every rank's per-pixel fragment counts, for heatmaps
constexpr uint32_t SM_EXTRA_OTHER = 4;       // the other compositor's image too, for the error heatmap

// Rank 0 to every rank: plain data, the same for headless and viewer frames.
struct FrameRequest {
    uint64_t id = 0;  // rank 0 numbers its requests
    Command command = Command::Render;
    // Render:
    FrameSettings settings;  // as every rank renders this frame, already reduced at level > 0
    uint32_t level = 0;      // 0: full resolution; k: 1/2^k of it each way
    Compositor compositor = Compositor::Deep;
    uint32_t extras = 0;     // SM_EXTRA_*
    // SetValues:
    int32_t timestep = 0;
    int32_t prefetch = -1;   // the timestep to read in the background afterwards; -1: none
    char field[256] = {};    // NUL-terminated
};
static_assert(std::is_trivially_copyable_v<FrameRequest>);

// What a rank reports of its part of a frame, gathered on rank 0.
struct RankStats {
    uint64_t clusters = 0, cells = 0, fragments = 0;
    uint64_t received_clusters = 0;  // cut from a shared piece and sent by rank 0
    uint64_t lost_segments = 0;      // marches cut short where they lost their way: a broken mesh
    FrameTimes times;                // the renderer's phases on this rank
    ExchangeStats exchange;          // the deep compositor's, and a job of one rank's compositing on the device
    MemoryReport memory;
    char device[256] = {};    // what renders this rank's clusters, NUL-terminated; "" on a rank with none
    char traversal[16] = {};  // how it finds shell entries and exits, as --traversal names it
    char host[64] = {};       // the node it runs on
};

struct FieldRange {
    std::string name;
    double range[2] = {0.0, 0.0};  // over every rank, every timestep
};

// What every rank knows of the whole dataset once the session is open.
struct DatasetSummary {
    glm::dvec3 lo{0.0}, hi{0.0};  // bounds of every point, the file's units
    uint64_t cells = 0;
    std::vector<FieldRange> fields;
    size_t timesteps = 1;
};

// Values read ahead on a thread of its own while frames render.
struct Prefetch {
    std::future<void> done;
    std::string field;
    int timestep = -1;  // -1: none in flight
    // Filled by the reading thread; read only after done.
    std::vector<std::vector<float>> own;      // this rank's own clusters, unless already staged
    std::vector<std::vector<float>> shipped;  // rank 0: the clusters it sends
    bool staged = false;                      // own went straight to the renderer's spare buffers
};

struct Session {
    const MpiJob* job = nullptr;  // not owned
    SessionOptions options;
    DatasetSummary data;
    Scene scene;
    RankRenderer renderer;
    std::string device;        // rank 0: the renderer of one rank, or a word for several
    std::string traversal;     // rank 0: how the ranks find shell entries and exits (as --traversal names it), or "mixed"
    TimestepSource own;        // the clusters this rank read itself: the scene's first own.piece.size()
    TimestepSource shipped;    // rank 0: clusters it cut from shared pieces; received by shipped_owner
    std::vector<int> shipped_owner;
    std::string field;         // what the scene shows
    int timestep = 0;
    Prefetch prefetch;
    RankStats base;            // load-time counts every frame's stats start from
    std::vector<std::string> owner_lines;  // rank 0: which rank renders which clusters, for the log
};

// Collective: loads each rank's part, builds its scene and renderer.
void open_session(Session& s, const SessionOptions& options, const MpiJob& job, Progress& progress);
// open_session, then every rank but 0 serves requests until rank 0 closes the session, and
// returns false; rank 0 says who renders what (unless quiet) and returns true, to drive it.
bool start_session(Session& s, const SessionOptions& options, const MpiJob& job, Progress& progress);

// renderer/frame.h's defaults for the whole dataset and the field's range over every rank.
FrameSettings default_settings(const DatasetSummary& data, const std::string& field);
// A frame's settings, from the options, a session file or the viewer: the choices made, over
// default_settings where they leave one out.
FrameSettings frame_settings(const FrameChoices& c, const DatasetSummary& data, const std::string& field);
const FieldRange& field_range(const DatasetSummary& data, const std::string& field);

// Rank 0's results.
struct FrameResult {
    uint32_t width = 0, height = 0, level = 0;
    uint32_t list_mode = 0;                     // the frame's FrameSettings::list_mode
    std::vector<glm::vec4> image;               // premultiplied RGBA, rows from the top
    std::vector<glm::vec4> other;               // SM_EXTRA_OTHER: the other compositor's
    std::vector<std::vector<uint>> counts;      // SM_EXTRA_COUNTS: per rank, per pixel
    std::vector<RankStats> ranks;
    double frame_ms = 0.0;                      // rank 0's wall time for the whole request
};
struct ValuesResult {
    Histogram histogram{};   // of the shown values over the field's range, every rank's
    double stall_ms = 0.0;   // the slowest rank's wait for the values
    bool prefetched = true;  // every rank had them read ahead
};

// A frame's phases as its slowest rank took each, and its counts summed over the ranks.
struct FrameTotals {
    RankStats slowest;
    uint64_t fragments = 0, lost_segments = 0, bytes_sent = 0;
};
FrameTotals frame_totals(const std::vector<RankStats>& ranks);

// Rank 0: the request goes to every rank, and every rank serves it.
FrameResult request_frame(Session& s, const FrameRequest& request);
ValuesResult request_values(Session& s, const std::string& field, int timestep, int prefetch);
// Rank 0: tells every rank to quit. Every rank: frees the renderer (throws on validation errors).
void close_session(Session& s);

// Every rank but 0: serves requests until rank 0 closes the session.
void serve_requests(Session& s);

}  // namespace sm
