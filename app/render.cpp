#include "app/render.h"

#include "app/image_io.h"
#include "app/memory_json.h"
#include "renderer/mesh/progress.h"
#include "renderer/reference/cpu_marcher.h"
#include "renderer/vk/gpu_marcher.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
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

}  // namespace

int run_render(const RenderOptions& o) {
    // Every option is checked before the mesh is read: a typo should not cost a long load.
    FrameSettings s;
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
    std::vector<float> tf_range;
    if (!o.tf_range.empty()) {
        tf_range = numbers("--tf-range", o.tf_range, ',', 2);
        if (!(tf_range[1] > tf_range[0])) throw InputError("--tf-range: expected lo,hi with lo < hi");
    }
    auto bg = numbers("--background", o.background, ',', 3);
    for (float c : bg)
        if (c < 0.0f || c > 1.0f) throw InputError("--background: each of r,g,b must be between 0 and 1");
    TransferFunction tf;
    if (!o.tf.empty()) tf = read_transfer_function(o.tf);

    Progress progress(!o.quiet);
    auto t_start = std::chrono::steady_clock::now();
    LoadOptions load = o.load;
    load.values_field = o.field;
    load.values_timestep = o.timestep;
    Dataset ds = load_dataset(o.path, load, progress);
    const std::string field = ds.values_field;
    auto fit = std::find_if(ds.fields.begin(), ds.fields.end(), [&](const Field& f) { return f.name == field; });
    std::vector<std::vector<float>> scalars = std::move(ds.values);
    progress.stage("connectivity and shells");
    Scene scene = make_scene(std::move(ds.clusters), std::move(scalars));
    progress.done();

    if (!o.camera) s.view = default_view(scene);
    float diagonal = glm::length(scene.hi - scene.lo);
    uint64_t cells = 0;
    for (const Cluster& c : scene.clusters) cells += c.cell_count();
    s.dt = o.dt ? float(*o.dt) : diagonal / 500.0f;
    // ParaView's default unit distance: the size of an average cell.
    s.unit_distance =
        o.unit_distance ? float(*o.unit_distance) : diagonal / float(std::cbrt(double(std::max<uint64_t>(cells, 1))));
    if (o.tf.empty()) tf = default_transfer_function(fit->range[0], fit->range[1]);
    if (!tf_range.empty()) tf = rescale(tf, tf_range[0], tf_range[1]);
    s.tf = tabulate(tf, SM_TF_SIZE);

    FragmentLists lists;
    double integrate_ms = 0.0, count_ms = 0.0;
    std::string device = "CPU reference";
    MemoryReport memory;
    for (size_t i = 0; i < scene.clusters.size(); ++i) memory += memory_report(scene.clusters[i], scene.topology[i]);
    if (o.reference) {
        auto t0 = std::chrono::steady_clock::now();
        lists = render_cpu(scene, s);
        integrate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    } else {
        VulkanContext ctx = create_context(validation_requested());
        device = ctx.device_name;
        GpuMarcher marcher = create_gpu_marcher(ctx, scene);
        GpuFrameTimes times;
        lists = render_gpu(marcher, scene, s, &times);
        integrate_ms = times.integrate_ms;
        count_ms = times.count_ms;
        destroy_gpu_marcher(marcher);
        uint32_t errors = *ctx.validation_errors;
        destroy_context(ctx);
        if (errors) throw VulkanError(std::to_string(errors) + " Vulkan validation errors (printed above)");
    }
    auto t0 = std::chrono::steady_clock::now();
    std::vector<glm::vec4> image = composite(lists);
    double composite_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();

    if (!o.out.empty()) write_png(o.out, image, s.width, s.height, {bg[0], bg[1], bg[2]});
    if (!o.out_raw.empty()) write_raw(o.out_raw, image);
    if (!o.stats.empty()) {
        nlohmann::json frame = {{"integrate_ms", integrate_ms},
                                 {"composite_ms", composite_ms},
                                 {"total_ms", total_ms},
                                 {"fragments", lists.total()}};
        // Two-pass frames run the shell traversal alone first: the cost of the segment search.
        if (s.list_mode == SM_LISTS_STORE && !o.reference) frame["segment_search_ms"] = count_ms;
        nlohmann::json j = {{"frames", {frame}},
                            {"memory", memory_json(memory)},
                            {"device", device},
                            {"field", field},
                            {"size", {s.width, s.height}},
                            {"dt", s.dt},
                            {"unit_distance", s.unit_distance}};
        std::ofstream out(o.stats);
        out << j.dump(2) << "\n";
        if (!out) throw InputError(o.stats + ": cannot write the statistics");
    }
    if (!o.quiet)
        std::fprintf(stderr, "shellmarch: %ux%u on %s: integrate %.1f ms, composite %.1f ms, %llu fragments\n", s.width, s.height,
                     device.c_str(), integrate_ms, composite_ms, (unsigned long long)lists.total());
    return 0;
}

}  // namespace sm
