#include "renderer/frame.h"

#include "renderer/hull.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace sm {

ValueMap value_map(double lo, double hi) {
    ValueMap m;
    m.offset = 0.5 * lo + 0.5 * hi;
    double half = 0.5 * hi - 0.5 * lo;
    if (half > 0.0 && std::isfinite(half)) m.scale = half;
    return m;
}

std::vector<std::vector<float>> stored_values(const std::vector<std::vector<double>>& values, ValueMap map) {
    std::vector<std::vector<float>> out(values.size());
    for (size_t c = 0; c < values.size(); ++c) {
        out[c].resize(values[c].size());
        for (size_t k = 0; k < values[c].size(); ++k) out[c][k] = float((values[c][k] - map.offset) / map.scale);
    }
    return out;
}

Scene make_scene(std::vector<Cluster> clusters, std::vector<std::vector<float>> scalars, glm::dvec3 origin, ValueMap value_map) {
    Scene s;
    s.origin = origin;
    s.value_map = value_map;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (Cluster& c : clusters) {
        for (const glm::vec3& p : c.points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        s.topology.push_back(build_topology(c));
    }
    s.lo = origin + glm::dvec3(lo);
    s.hi = origin + glm::dvec3(hi);
    s.hull = hull_triangles(clusters, s.topology);
    s.clusters = std::move(clusters);
    s.scalars = std::move(scalars);
    return s;
}

Scene dataset_scene(Dataset ds) {
    auto f = std::find_if(ds.fields.begin(), ds.fields.end(), [&](const Field& g) { return g.name == ds.values_field; });
    ValueMap map = f == ds.fields.end() ? ValueMap{} : value_map(f->range[0], f->range[1]);
    return make_scene(std::move(ds.clusters), stored_values(ds.values, map), ds.origin, map);
}

ClusterRecord cluster_record(const Cluster& cluster, const ClusterTopology& topology) {
    ClusterRecord g{};
    glm::vec3 lo = cluster.points.front(), hi = lo;
    for (const glm::vec3& p : cluster.points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    // The cracks that folded and overlapping cells open inside real meshes are thinner than this
    // (motorBike: 3e-4 of 22); a real segment so thin holds at most a sample.
    g.min_segment = 1e-4f * glm::length(hi - lo);
    g.shell_quad_triangles = topology.shell_quad_triangles;
    g.point_count = uint(cluster.points.size());
    g.shell_count = uint(topology.shell.size());
    for (uint k = 0; k < SM_ELEMENT_TYPES; ++k) g.element_count[k] = cluster.cell_count(k);
    return g;
}

CameraPose default_pose(glm::dvec3 lo, glm::dvec3 hi) {
    CameraPose v;
    glm::dvec3 centre = 0.5 * (lo + hi);
    double radius = 0.5 * glm::length(hi - lo);
    v.look = centre;
    v.fovy_deg = 30.0f;
    double distance = radius / std::sin(glm::radians(double(v.fovy_deg)) * 0.5);
    v.eye = centre + distance * glm::normalize(glm::dvec3(0.6, 0.35, 1.0));
    v.up = glm::dvec3(0.0, 1.0, 0.0);
    return v;
}

FrameSettings default_settings(glm::dvec3 lo, glm::dvec3 hi, uint64_t cells, double value_lo, double value_hi) {
    FrameSettings s = default_frame(lo, hi, cells);
    s.tf = tabulate(default_transfer_function(value_lo, value_hi));
    return s;
}

FrameSettings default_frame(glm::dvec3 lo, glm::dvec3 hi, uint64_t cells) {
    FrameSettings s;
    s.view = default_pose(lo, hi);
    float diagonal = float(glm::length(hi - lo));
    s.dt = diagonal / 500.0f;
    s.unit_distance = diagonal / float(std::cbrt(double(std::max<uint64_t>(cells, 1))));
    return s;
}

float smallest_dt(glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 eye) {
    double diagonal = glm::length(hi - lo);
    double farthest = glm::length(eye - 0.5 * (lo + hi)) + 0.5 * diagonal;
    return float(std::max(diagonal / SAMPLE_BUDGET, farthest / 16777216.0));
}

uint64_t FragmentLists::total() const {
    uint64_t n = 0;
    for (uint c : counts) n += c;
    return n;
}

std::array<glm::vec4, SM_TF_SIZE> sample_table(const FrameSettings& s) {
    std::array<glm::vec4, SM_TF_SIZE> table = s.tf.entries;
    const double exponent = double(s.dt) / double(s.unit_distance);
    for (glm::vec4& e : table) e.w = float(1.0 - std::pow(std::max(1.0 - double(e.w), 0.0), exponent));
    return table;
}

FrameParams frame_params(const Scene& scene, const FrameSettings& s) {
    FrameParams f{};
    glm::dvec3 forward = glm::normalize(s.view.look - s.view.eye);
    glm::dvec3 right = glm::normalize(glm::cross(forward, s.view.up));
    f.camera.eye = glm::vec3(s.view.eye - scene.origin);
    f.camera.forward = glm::vec3(forward);
    f.camera.right = glm::vec3(right);
    f.camera.up = glm::vec3(glm::cross(right, forward));
    f.camera.tan_half_fovy = std::tan(glm::radians(s.view.fovy_deg) * 0.5f);
    f.camera.aspect = float(s.width) / float(s.height);
    f.width = s.width;
    f.height = s.height;
    f.dt = s.dt;
    // In double, then clamped: a table far narrower than the field's span, or far off it, maps
    // every value to one of its ends either way.
    const ValueMap& m = scene.value_map;
    double span = s.tf.hi - s.tf.lo;
    f.tf_scale = float(std::clamp(m.scale / span, -1e30, 1e30));
    f.tf_bias = float(std::clamp((m.offset - s.tf.lo) / span, -1e30, 1e30));
    f.termination = s.termination;
    f.list_mode = s.list_mode;
    f.capacity = s.capacity;
    f.max_segments = s.max_segments;
    // A segment cannot visit more elements than its cluster has without going round in circles.
    uint64_t most_cells = 0;
    for (const Cluster& c : scene.clusters) most_cells = std::max(most_cells, c.cell_count());
    f.max_steps = uint(std::min<uint64_t>(most_cells + 16, UINT32_MAX));
    f.cluster_count = uint(scene.clusters.size());
    f.shading = s.shading.model;
    f.phong = {s.shading.ambient, s.shading.diffuse, s.shading.specular, s.shading.shininess};
    const Shading& sh = s.shading;
    f.light_kind = sh.point_light ? SM_LIGHT_POINT : sh.light == glm::dvec3(0.0) ? SM_LIGHT_HEADLIGHT : SM_LIGHT_DIRECTIONAL;
    f.light = glm::vec3(f.light_kind == SM_LIGHT_DIRECTIONAL ? glm::normalize(sh.light) : sh.light - scene.origin);
    f.shadows = sh.shadows ? 1u : 0u;
    // From any point in the bounds, this far toward the light is outside them.
    f.light_reach = float(1.01 * glm::length(scene.hi - scene.lo)) + 1e-6f;
    f.ao_rays = std::min(sh.ao_rays, SM_MAX_AO_RAYS);
    f.ao_radius = sh.ao_radius > 0.0f ? sh.ao_radius : default_ao_radius(scene.lo, scene.hi);
    f.shadow_step = std::clamp(sh.shadow_step, 1.0f, SM_MAX_SHADOW_STEP);
    // Central differences over a sample spacing: the finest detail the samples resolve.
    f.gradient_step = s.dt;
    return f;
}

bool lit(const Shading& s) { return uses_light(s) || s.ao_rays > 0; }

bool uses_light(const Shading& s) { return s.model != SM_SHADING_NONE || s.shadows; }

float default_ao_radius(glm::dvec3 lo, glm::dvec3 hi) { return float(glm::length(hi - lo) / 20.0); }

uint64_t prefix_offsets(const std::vector<uint>& counts, std::vector<uint>& offsets) {
    offsets.resize(counts.size());
    uint64_t sum = 0;
    for (size_t i = 0; i < counts.size(); ++i) {
        offsets[i] = uint(sum);
        sum += counts[i];
    }
    return sum;
}

glm::vec4 composite_pixel(std::vector<Fragment>& list, float termination) {
    std::stable_sort(list.begin(), list.end(), [](const Fragment& a, const Fragment& b) { return a.depth < b.depth; });
    glm::vec4 acc(0.0f);
    for (const Fragment& f : list) {
        if (acc.w >= termination) break;
        acc = sm_blend_under(acc, f.rgba);
    }
    return acc;
}

std::vector<glm::vec4> composite(const FragmentLists& lists) {
    std::vector<glm::vec4> image(size_t(lists.width) * lists.height, glm::vec4(0.0f));
    std::vector<Fragment> f;
    for (size_t p = 0; p < image.size(); ++p) {
        f.assign(lists.fragments.begin() + lists.offsets[p], lists.fragments.begin() + lists.offsets[p] + lists.counts[p]);
        image[p] = composite_pixel(f, lists.termination);
    }
    return image;
}

}  // namespace sm
