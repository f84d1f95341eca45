// A loaded volume dataset: its clusters (topology and points), its fields and its timesteps.
#pragma once

#include "core/errors.h"
#include "renderer/mesh/derived_points.h"
#include "shaders/shared/elements.h"

#include <glm/vec3.hpp>
#include <glm/ext/vector_double3.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sm {

class Progress;
struct Series;
enum class FoamCase;

// The cells one BLAS will cover. Clusters need not be convex or connected.
struct Cluster {
    std::string name;                                     // where it came from, for messages
    std::vector<glm::vec3> points;                        // less the dataset's origin; only those its cells use
    std::array<std::vector<uint>, SM_ELEMENT_TYPES> cells;  // vertex ids in VTK order, per type
    uint piece = 0;                                       // the input piece its points come from
    std::vector<uint> piece_points;                       // per point: its index in that piece

    uint cell_count(uint type) const { return uint(cells[type].size() / SM_VERTEX_COUNT[type]); }
    uint64_t cell_count() const;
};

enum class FieldSource { Point, Cell };

struct Field {
    std::string name;     // what --field takes
    std::string array;    // the VTK array it is computed from
    FieldSource source;   // cell data are offered converted to point data
    int components = 1;   // more than one: the field is the vector's magnitude
    double range[2] = {0, 0};  // over every timestep and every point of the input; finite values only
    uint64_t non_finite = 0;   // NaN or infinite values met, over every timestep; they render transparent
};

// What the readers met that did not stop them.
struct InputReport {
    uint64_t skipped_cells = 0;     // 0-D, 1-D and 2-D cells
    uint64_t quadratic_cells = 0;   // cut into linear cells along their nodes (renderer/mesh/quadratic.h)
    uint64_t polyhedra = 0;         // cut around their centres (renderer/mesh/derived_points.h)
    std::array<uint64_t, SM_ELEMENT_TYPES> polyhedron_cells{};  // what the polyhedra became, per type
    uint64_t derived_points = 0;    // points made for the polyhedra and the serendipity cells
    uint64_t duplicate_points = 0;  // points at the same position as an earlier point of a piece
};

struct Dataset {
    std::string path;
    // Subtracted from every point in double before it becomes a float, so that a small mesh far
    // from zero (UTM coordinates) keeps its cells apart: the centre of the first piece's bounds,
    // or zero where those are near zero.
    glm::dvec3 origin{0.0};
    std::vector<double> times;          // one per timestep
    std::vector<Field> fields;
    std::vector<Cluster> clusters;
    uint piece_count = 0;               // native pieces or blocks in the input
    InputReport report;
    std::string values_field;           // LoadOptions::values_*: the field kept, and its values
    std::vector<std::vector<double>> values;  // per cluster, per cluster point
    std::vector<DerivedPoints> derived;       // per piece read: the points its polyhedra and serendipity cells add
};

struct LoadOptions {
    std::string cluster_array;  // a cell array of partition ids: one cluster per value
    int partition = 0;          // > 1: split each piece into this many clusters with METIS
    std::string field;          // when set, the only field listed; an error if it is missing
    long values_timestep = -1;  // >= 0: keep values_field at this timestep in Dataset::values
    std::string values_field;   // default: the first field
    // A part of the dataset, as a rank loads it: keep flags clusters in the survey's numbering
    // and cluster_pieces is the survey's ClusterSurvey::piece. Both empty: every cluster.
    std::vector<bool> keep;
    std::vector<uint> cluster_pieces;
    std::optional<glm::dvec3> origin;  // the survey's, for a part; default: Dataset::origin's rule
    FoamCase foam_case{};              // an OpenFOAM case: decomposed (the default) or reconstructed
};

// Reads the file's first timestep for topology, scans every timestep for field ranges and
// checks that the topology stays the same. With LoadOptions::keep, reads only the pieces that
// hold the kept clusters, and the field ranges are theirs alone. Throws InputError on bad input.
Dataset load_dataset(const std::string& path, const LoadOptions& options, Progress& progress);

// A cluster and its values (one field, one timestep) as bytes, for the rank that renders it, and
// back. Throws std::runtime_error on bytes that are not such a cluster.
std::vector<uint8_t> serialize_cluster(const Cluster& cluster, const std::vector<double>& values);
void deserialize_cluster(const std::vector<uint8_t>& bytes, Cluster& cluster, std::vector<double>& values);

// What assigning clusters to ranks needs before any rank loads them, in load_dataset's cluster order.
struct ClusterSurvey {
    std::vector<uint> piece;       // per cluster: the input piece it is cut from
    std::vector<uint64_t> cells;   // per cluster
    glm::dvec3 origin{0.0};        // as Dataset::origin: what every part is loaded relative to
    glm::vec3 lo{0.0f}, hi{0.0f};  // bounds of every cluster's points, less the origin
    std::string values_field;      // LoadOptions::values_*: the field that will be kept
    std::vector<Field> fields;     // without ranges: those need every timestep read
    std::vector<double> times;     // one per timestep
};

// Reads timestep 0 one piece at a time (a single-file format is read whole first) and cuts each
// into clusters as load_dataset does, keeping only their sizes and bounds; checks the field and
// timestep that LoadOptions asks for.
ClusterSurvey survey_clusters(const std::string& path, const LoadOptions& options, Progress& progress);

}  // namespace sm

namespace sm {

// One field's values at any timestep for a fixed list of clusters, for a session that shows
// many: the series is opened once, and only the pieces those clusters are cut from are read.
struct TimestepSource {
    std::string path;
    std::shared_ptr<const Series> series;
    std::vector<Field> fields;
    std::vector<bool> wanted;                     // per piece: one of the clusters is cut from it
    std::vector<uint> piece;                      // per cluster
    std::vector<std::vector<uint>> piece_points;  // per cluster, per point: its index in the piece
    std::vector<DerivedPoints> derived;           // per piece, as load_dataset made them: each timestep's values take them
};

// Takes each cluster's piece_points (the clusters no longer need them once loaded) and the
// dataset's derived points. The series is opened as load_dataset opened it, with options.foam_case.
TimestepSource timestep_source(Dataset& ds, const LoadOptions& options, std::vector<Cluster>& clusters);
// Per cluster, per point, as the file has them (in double: the renderer maps them onto floats
// with the field's range, ValueMap). Throws InputError naming the file on a missing field or timestep.
std::vector<std::vector<double>> read_values(const TimestepSource& source, const std::string& field, size_t step);

}  // namespace sm
