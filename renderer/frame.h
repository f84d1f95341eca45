// One rank's frame, renderer-independent: the scene it renders, the settings of a frame, and the
// fragment lists every renderer (GPU marcher, CPU reference) returns.
#pragma once

#include "renderer/mesh/topology.h"
#include "renderer/transfer_function.h"
#include "shaders/shared/abi.h"

#include <glm/ext/vector_double3.hpp>
#include <glm/vec4.hpp>

namespace sm {

// The GPU ABI as scalar block layout lays it out (offsets of 8-byte references stay 8-aligned).
static_assert(sizeof(Camera) == 64, "Camera");
static_assert(sizeof(ClusterRecord) == 136, "ClusterRecord: 12 buffer references, then 10 uints");
static_assert(sizeof(Fragment) == 20, "Fragment: premultiplied RGBA and a depth");
static_assert(sizeof(FrameParams) == 264, "FrameParams");
static_assert(sizeof(BvhNode) == 32 && sizeof(BvhTriangle) == 48 && sizeof(BvhElement) == 12, "BVH nodes, triangles, elements");
static_assert(sizeof(ScanParams) == 32, "ScanParams: three references, then n and phase");
static_assert(sizeof(CompactParams) == 48, "CompactParams: five references, then pixels and capacity");
static_assert(sizeof(CompositeParams) == 48, "CompositeParams: four references, then pixels, lists and termination");

// How a field's values (user units, double) are stored as floats: (value - offset) / scale, so
// that a field riding on a large offset (pressure near 1e5 varying by 0.01) keeps its detail and
// one spanning more than a float (+-1.8e38) still fits. ParaView shifts and scales alike.
struct ValueMap {
    double offset = 0.0, scale = 1.0;
};
// Over the field's range lo..hi (every rank, every timestep): its centre and half its span.
ValueMap value_map(double lo, double hi);
std::vector<std::vector<float>> stored_values(const std::vector<std::vector<double>>& values, ValueMap map);

// The clusters a rank renders, with connectivity, shells and one field at one timestep. Points
// are relative to origin, as Cluster's are: the camera and a point light are moved by it.
struct Scene {
    std::vector<Cluster> clusters;
    std::vector<ClusterTopology> topology;
    std::vector<std::vector<float>> scalars;  // per cluster, per point, stored as value_map says
    ValueMap value_map;
    std::vector<std::vector<uint>> hull;      // per cluster: its shell triangles on the hull of every shell (hull.h)
    glm::dvec3 lo{0.0}, hi{0.0};              // bounds of every point, the file's units
    glm::dvec3 origin{0.0};                   // Dataset::origin
};

Scene make_scene(std::vector<Cluster> clusters, std::vector<std::vector<float>> scalars, glm::dvec3 origin = glm::dvec3(0.0),
                 ValueMap value_map = {});
// A whole dataset as one rank's scene: its kept values (LoadOptions::values_*) mapped over
// their field's range.
Scene dataset_scene(Dataset ds);

// A cluster's ClusterRecord without its buffer addresses, which each renderer fills in: sizes, the
// shell layout and Δ of thesis 3.2 (entries closer than this to their exit are rejected).
ClusterRecord cluster_record(const Cluster& cluster, const ClusterTopology& topology);

// In the file's units, in double: a camera near a mesh far from zero must keep its place.
struct CameraPose {
    glm::dvec3 eye{0.0}, look{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};
    float fovy_deg = 30.0f;
};

// Looks at the centre of the bounds (world units) from far enough away that they fill most of the height.
CameraPose default_pose(glm::dvec3 lo, glm::dvec3 hi);

// How samples are lit (thesis 3.4); none and no shadows: emission and absorption only.
struct Shading {
    uint model = SM_SHADING_NONE;  // SM_SHADING_*
    float ambient = 0.3f, diffuse = 0.7f, specular = 0.2f, shininess = 10.0f;  // Phong's weights and exponent
    // point_light: a point light at light (world units); else a directional light toward light
    // (world space, any length), zero for a headlight.
    glm::dvec3 light{0.0};
    bool point_light = false;
    bool shadows = false;  // each sample gets only the light the volume lets through to it (thesis 3.4.2)
    uint ao_rays = 0;          // ambient occlusion's rays per sample (thesis 3.4.3), 0 to SM_MAX_AO_RAYS; 0: none
    float ao_radius = 0.0f;    // their length, world units; 0: a 20th of the bounds' diagonal
    float shadow_step = 1.0f;  // shadow and occlusion rays' sample spacing, in dt, 1 to SM_MAX_SHADOW_STEP
};

// Whether a frame with these settings lights its samples, and so needs the whole mesh on one rank.
bool lit(const Shading& s);
// Whether they use the light (Phong or shadows; occlusion alone does not).
bool uses_light(const Shading& s);
// Ambient occlusion's radius where none is given: a 20th of the bounds' diagonal, world units.
float default_ao_radius(glm::dvec3 lo, glm::dvec3 hi);

struct FrameSettings {
    CameraPose view;
    uint width = 512, height = 512;
    float dt = 0.0f;              // world units
    float unit_distance = 1.0f;   // world units
    float termination = 0.99f;
    uint list_mode = SM_LISTS_FIXED_MERGE;
    uint capacity = 8;            // fixed modes: fragments per pixel
    uint max_segments = 1024;     // per pixel
    Shading shading;
    TransferTable tf;
};

// What a frame of a dataset starts from: framed on the bounds (world units), dt a 500th of their
// diagonal, ParaView's default unit distance (the size of an average cell), cool to warm with an
// opacity ramp over the field's range [value_lo, value_hi].
FrameSettings default_settings(glm::dvec3 lo, glm::dvec3 hi, uint64_t cells, double value_lo, double value_hi);
// The same without its transfer function (FrameSettings::tf left empty), for a frame that brings its own.
FrameSettings default_frame(glm::dvec3 lo, glm::dvec3 hi, uint64_t cells);

// Samples a ray may take through the bounds: 200 times the default's.
constexpr float SAMPLE_BUDGET = float(SM_RAY_SAMPLES);

// The smallest sample spacing (world units) for bounds lo..hi seen from eye: a ray takes at most
// SAMPLE_BUDGET samples through the bounds, and the sample index t / dt stays below 2^24, where a
// float still counts it exactly. Below it a frame would take hours, or never end.
float smallest_dt(glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 eye);

// A frame's phases on one rank, in milliseconds, as the renderer measures them.
struct FrameTimes {
    double integrate_ms = 0.0;       // marching; both passes in two-pass mode
    double segment_search_ms = 0.0;  // two-pass mode: the first pass, the shell traversal alone
    double compact_ms = 0.0;         // prefix sum and compaction on the device, and reading the lists back
    double composite_ms = 0.0;       // a job of one rank: compositing on the device, and reading the image back
};

// Pixel p's fragments are fragments[offsets[p] .. offsets[p] + counts[p]), p = row * width + column,
// row 0 at the top.
struct FragmentLists {
    uint width = 0, height = 0;
    std::vector<uint> counts, offsets;
    std::vector<Fragment> fragments;
    uint lost_segments = 0;  // segments cut short where the march lost its way: a broken mesh
    uint element_steps = 0;  // elements marched; the CPU reference counts them, the GPU does not
    float termination = 1.0f;  // the opacity their rays stopped at (FrameSettings::termination): compositing stops there too
    uint64_t total() const;
};

// The frame's parameters for the shared marcher, without the buffer addresses.
FrameParams frame_params(const Scene& scene, const FrameSettings& settings);

// The table the marcher reads (FrameParams::tf): settings.tf with each opacity a (per unit
// distance) made the opacity of one sample, 1 - (1 - a)^(dt / unit_distance), as the rendering
// contract says. Once per frame here instead of a pow per sample.
std::array<glm::vec4, SM_TF_SIZE> sample_table(const FrameSettings& settings);

// Exclusive prefix sum of the counts: where each pixel's list starts, and the total.
uint64_t prefix_offsets(const std::vector<uint>& counts, std::vector<uint>& offsets);

// One pixel's fragments, sorted by depth (stably: equal depths keep their order) and blended
// front to back into premultiplied RGBA until the opacity reaches termination, as the ray that
// made them stops there. Every CPU compositor blends through this.
glm::vec4 composite_pixel(std::vector<Fragment>& list, float termination);

// Composites each pixel's fragments front to back in depth order (equal depths: the order they
// are listed in) up to lists.termination, premultiplied RGBA. The local step of the deep compositor.
std::vector<glm::vec4> composite(const FragmentLists& lists);

}  // namespace sm
