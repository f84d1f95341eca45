#include "app/info.h"

#include "app/stats.h"

#include "renderer/mesh/dataset.h"
#include "renderer/mesh/progress.h"
#include "renderer/mesh/topology.h"
#include "renderer/vk/context.h"
#include "mpi/exchange.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>

namespace sm {
namespace {

const char* const type_names[SM_ELEMENT_TYPES] = {"tetra", "pyramid", "wedge", "hexahedron"};

nlohmann::json cells_json(const std::array<uint64_t, SM_ELEMENT_TYPES>& cells) {
    nlohmann::json j;
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) j[type_names[t]] = cells[t];
    return j;
}

std::string bytes_text(uint64_t b) {
    char s[32];
    if (b >= (1ull << 20)) std::snprintf(s, sizeof s, "%.2f MiB", double(b) / double(1ull << 20));
    else std::snprintf(s, sizeof s, "%.1f KiB", double(b) / 1024.0);
    return s;
}

}  // namespace

int run_info(const InfoOptions& options) {
    Progress progress(!options.quiet);
    auto t0 = std::chrono::steady_clock::now();
    Dataset ds = load_dataset(options.path, options.load, progress);
    auto t1 = std::chrono::steady_clock::now();

    nlohmann::json clusters = nlohmann::json::array();
    MemoryReport total;
    std::array<uint64_t, SM_ELEMENT_TYPES> total_cells{}, rewound{};
    uint64_t total_points = 0, total_shell = 0, nonmanifold = 0, unorientable = 0, inverted = 0, degenerate = 0;
    for (size_t i = 0; i < ds.clusters.size(); ++i) {
        Cluster& c = ds.clusters[i];
        progress.stage("connectivity and shell, cluster " + std::to_string(i + 1) + " of " + std::to_string(ds.clusters.size()));
        ClusterTopology topo = build_topology(c);
        progress.update(double(i + 1) / double(ds.clusters.size()));
        MemoryReport m = memory_report(c, topo);
        total += m;
        std::array<uint64_t, SM_ELEMENT_TYPES> cells{};
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
            cells[t] = c.cell_count(t);
            total_cells[t] += cells[t];
            rewound[t] += topo.rewound[t];
        }
        total_points += c.points.size();
        total_shell += topo.shell.size();
        nonmanifold += topo.nonmanifold_faces;
        unorientable += topo.unorientable_cells;
        inverted += topo.inverted_cells;
        degenerate += topo.degenerate_cells;
        clusters.push_back({{"name", c.name},
                            {"cells", cells_json(cells)},
                            {"points", c.points.size()},
                            {"shell_triangles", topo.shell.size()},
                            {"shell_quad_triangles", topo.shell_quad_triangles},
                            {"nonmanifold_faces", topo.nonmanifold_faces},
                            {"rewound_cells", cells_json(topo.rewound)},
                            {"memory", memory_json(m)}});
    }
    progress.done();
    auto t2 = std::chrono::steady_clock::now();
    double load_s = std::chrono::duration<double>(t1 - t0).count();
    double topology_s = std::chrono::duration<double>(t2 - t1).count();

    nlohmann::json fields = nlohmann::json::array();
    for (const Field& f : ds.fields) {
        fields.push_back({{"name", f.name},
                          {"array", f.array},
                          {"source", f.source == FieldSource::Point ? "point" : "cell, converted to point"},
                          {"components", f.components},
                          {"magnitude", f.components > 1},
                          {"range", {f.range[0], f.range[1]}},
                          {"non_finite", f.non_finite}});
    }
    uint64_t cell_total = total_cells[0] + total_cells[1] + total_cells[2] + total_cells[3];
    glm::vec3 near(INFINITY), far(-INFINITY);  // less the origin, as the clusters hold them
    for (const Cluster& c : ds.clusters)
        for (const glm::vec3& p : c.points) {
            near = glm::min(near, p);
            far = glm::max(far, p);
        }
    glm::dvec3 lo = ds.origin + glm::dvec3(near), hi = ds.origin + glm::dvec3(far);
    nlohmann::json j = {{"file", ds.path},
                        {"pieces", ds.piece_count},
                        {"clusters", clusters},
                        {"cells", cells_json(total_cells)},
                        {"cell_count", cell_total},
                        {"points", total_points},
                        {"bounds", {lo.x, hi.x, lo.y, hi.y, lo.z, hi.z}},
                        {"shell_triangles", total_shell},
                        {"fields", fields},
                        {"timesteps", ds.times.size()},
                        {"times", ds.times},
                        {"skipped_cells", ds.report.skipped_cells},
                        {"quadratic_cells", ds.report.quadratic_cells},
                        {"polyhedra", ds.report.polyhedra},
                        {"polyhedron_cells", cells_json(ds.report.polyhedron_cells)},
                        {"derived_points", ds.report.derived_points},
                        {"nonmanifold_faces", nonmanifold},
                        {"rewound_cells", cells_json(rewound)},
                        {"unorientable_cells", unorientable},
                        {"inverted_cells", inverted},
                        {"degenerate_cells", degenerate},
                        {"duplicate_points", ds.report.duplicate_points},
                        {"memory", memory_json(total)},
                        {"timing", {{"load_s", load_s}, {"topology_s", topology_s}}}};
    if (options.json) {
        std::cout << j.dump(2) << "\n";
        return 0;
    }

    std::printf("%s\n", ds.path.c_str());
    std::printf("  pieces %u, clusters %zu, timesteps %zu", ds.piece_count, ds.clusters.size(), ds.times.size());
    if (ds.times.size() > 1) std::printf(" (t = %g to %g)", ds.times.front(), ds.times.back());
    std::printf("\n  cells %llu:", (unsigned long long)cell_total);
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
        if (total_cells[t]) std::printf(" %llu %s", (unsigned long long)total_cells[t], type_names[t]);
    if (ds.report.quadratic_cells)
        std::printf(" (from %llu quadratic cells, cut along their nodes)", (unsigned long long)ds.report.quadratic_cells);
    if (ds.report.polyhedra) {
        std::printf(" (from %llu %s, cut around %s into", (unsigned long long)ds.report.polyhedra,
                    ds.report.polyhedra == 1 ? "polyhedron" : "polyhedra", ds.report.polyhedra == 1 ? "its centre" : "their centres");
        const char* sep = " ";
        for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
            if (ds.report.polyhedron_cells[t]) {
                std::printf("%s%llu %s", sep, (unsigned long long)ds.report.polyhedron_cells[t], type_names[t]);
                sep = " and ";
            }
        std::printf(")");
    }
    if (ds.report.derived_points)
        std::printf("\n  derived points %llu (the centres those cells are cut around)", (unsigned long long)ds.report.derived_points);
    std::printf("\n  points %llu (summed over clusters), shell triangles %llu\n", (unsigned long long)total_points,
                (unsigned long long)total_shell);
    std::printf("  skipped 0-3D cells %llu, non-manifold faces %llu, inverted (folded) cells %llu, degenerate cells %llu, duplicate points %llu\n",
                (unsigned long long)ds.report.skipped_cells, (unsigned long long)nonmanifold, (unsigned long long)inverted,
                (unsigned long long)degenerate, (unsigned long long)ds.report.duplicate_points);
    uint64_t rewound_total = rewound[0] + rewound[1] + rewound[2] + rewound[3];
    std::printf("  re-wound to agree with their neighbours: %llu cells", (unsigned long long)rewound_total);
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t)
        if (rewound[t]) std::printf(", %llu %s", (unsigned long long)rewound[t], type_names[t]);
    std::printf("; on faces no winding makes agree: %llu cells\n", (unsigned long long)unorientable);
    std::printf("\nfields\n");
    for (const Field& f : ds.fields) {
        // Six digits, or as many as tell the ends apart: a pressure near 1e5 varying by 0.02.
        int digits = 6;
        char lo[32], hi[32];
        do {
            std::snprintf(lo, sizeof lo, "%.*g", digits, f.range[0]);
            std::snprintf(hi, sizeof hi, "%.*g", digits, f.range[1]);
        } while (f.range[0] != f.range[1] && std::strcmp(lo, hi) == 0 && ++digits <= 17);
        std::printf("  %-24s %-26s [%s, %s]", f.name.c_str(),
                    f.source == FieldSource::Point ? (f.components > 1 ? "point, vector magnitude" : "point")
                                                   : (f.components > 1 ? "cell->point, vector magnitude" : "cell->point"),
                    lo, hi);
        if (f.non_finite) std::printf(", %llu NaN or infinite", (unsigned long long)f.non_finite);
        std::printf("\n");
    }
    std::printf("\nclusters\n  %-40s %9s %9s %9s %9s %9s %10s\n", "name", "tetra", "pyramid", "wedge", "hexa", "points", "shell tris");
    for (const auto& c : clusters) {
        std::string name = c["name"];
        if (name.size() > 40) name = "..." + name.substr(name.size() - 37);
        std::printf("  %-40s %9llu %9llu %9llu %9llu %9llu %10llu\n", name.c_str(),
                    (unsigned long long)c["cells"]["tetra"], (unsigned long long)c["cells"]["pyramid"],
                    (unsigned long long)c["cells"]["wedge"], (unsigned long long)c["cells"]["hexahedron"],
                    (unsigned long long)c["points"], (unsigned long long)c["shell_triangles"]);
    }
    std::printf("\nmemory (device buffers; scalars for one field at one timestep)\n");
    std::printf("  vertices              %s\n", bytes_text(total.vertices).c_str());
    std::printf("  scalars               %s\n", bytes_text(total.scalars).c_str());
    std::printf("  connectivity          %s\n", bytes_text(total.connectivity).c_str());
    std::printf("  shell triangles       %s\n", bytes_text(total.shell).c_str());
    double saved = total.elements_uncompacted ? 100.0 * (1.0 - double(total.elements_compact) / double(total.elements_uncompacted)) : 0.0;
    std::printf("  elements, compacted   %s (%.1f%% smaller than uncompacted %s)\n", bytes_text(total.elements_compact).c_str(),
                saved, bytes_text(total.elements_uncompacted).c_str());
    std::printf("\npreprocessing: read %.2f s, connectivity+shell+compaction %.2f s (%.0f cells/s)\n", load_s, topology_s,
                topology_s > 0 ? double(cell_total) / topology_s : 0.0);
    return 0;
}

namespace {

// One rank's choice, gathered on rank 0.
struct RankDevice {
    char host[64] = {};
    int32_t local_rank = 0;
    uint32_t index = 0;
    char name[256] = {};
    char traversal[16] = {};  // what --traversal auto takes there
};

nlohmann::json device_json(const DeviceDescription& d) {
    return {{"index", d.index},     {"name", d.name},           {"type", kind_name(d.kind)},
            {"memory_bytes", d.memory}, {"traversals", traversals_text(d)}, {"lacks", d.missing}};
}

}  // namespace

int run_device_list(const std::string& wanted, bool json, const MpiJob& job) {
    std::vector<DeviceDescription> devices = describe_devices();
    const DeviceDescription& mine = devices[choose_device(devices, job.local_rank, wanted)];
    RankDevice r;
    copy_text(job.host, r.host);
    r.local_rank = job.local_rank;
    r.index = mine.index;
    copy_text(mine.name, r.name);
    copy_text(traversal_name(auto_traversal(mine)), r.traversal);
    std::vector<RankDevice> ranks = gather(r);
    if (job.rank != 0) return 0;
    if (json) {
        nlohmann::json j = {{"host", job.host}, {"devices", nlohmann::json::array()}, {"ranks", nlohmann::json::array()}};
        for (const DeviceDescription& d : devices) j["devices"].push_back(device_json(d));
        for (size_t k = 0; k < ranks.size(); ++k)
            j["ranks"].push_back({{"rank", k}, {"host", ranks[k].host}, {"local_rank", ranks[k].local_rank},
                                  {"device", ranks[k].index}, {"name", ranks[k].name}, {"auto_traversal", ranks[k].traversal}});
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("Vulkan devices on %s:\n%s", job.host.c_str(), devices_text(devices).c_str());
    for (size_t k = 0; k < ranks.size(); ++k)
        std::printf("rank %zu (%s, node-local rank %d) takes device %u, %s; --traversal auto is %s there\n", k, ranks[k].host,
                    ranks[k].local_rank, ranks[k].index, ranks[k].name, ranks[k].traversal);
    if (ranks.size() > 1) std::printf("(render and view: rank 0 displays and renders nothing; ranks 1 and up render)\n");
    return 0;
}

}  // namespace sm
