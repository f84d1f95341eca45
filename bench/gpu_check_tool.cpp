// The arithmetic of gpu-check.sh (scripts/gpu-check.sh), for GPU nodes without python or jq:
// the standard library and nlohmann-json only, shipped in the bundle (scripts/bundle.sh).
//
//   gpu_check_tool compare A.raw B.raw   the largest difference of any channel of any pixel between
//                                        two --out-raw images (float32 RGBA), the pixels that differ
//                                        by more than 1/255 in some channel and all pixels; exit 0 if
//                                        at most 1 in 10,000 does, 1 if more do, 2 if the files cannot
//                                        be compared
//   gpu_check_tool median STATS.json     the median frame_ms of a --stats file's frames, leaving out
//                                        the first (a warm-up) where there are two or more
//   gpu_check_tool device STATS.json     the stats file's device name
//   gpu_check_tool report ROWS.tsv OUT.json OUT.md
//                                        the results table; ROWS.tsv holds "#key<TAB>value" lines
//                                        (written into the JSON as they are) and rows of mesh, size,
//                                        traversal, median ms, max error, result (pass, fail,
//                                        skipped), note; exit 0 if no row failed, else 1
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

const double TOLERANCE = 1.0 / 255.0;
// A ray that grazes an edge can leave by another face on the CPU than on the device (the same
// test, rounded otherwise), and that pixel differs by what the segment carries: lavapipe's
// blunt fin at 512x512 has one such pixel, the same on every traversal.
const size_t GRAZING_PIXELS_PER = 10000;

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<float> read_raw(const std::string& path) {
    std::string bytes = read_file(path);
    if (bytes.empty() || bytes.size() % (4 * sizeof(float)) != 0)
        throw std::runtime_error(path + ": " + std::to_string(bytes.size()) + " bytes is not a float32 RGBA image");
    std::vector<float> v(bytes.size() / sizeof(float));
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(v.data()));
    return v;
}

int compare(const std::string& a_path, const std::string& b_path) {
    std::vector<float> a = read_raw(a_path), b = read_raw(b_path);
    if (a.size() != b.size())
        throw std::runtime_error(a_path + " and " + b_path + " differ in size (" + std::to_string(a.size() / 4) + " and " +
                                 std::to_string(b.size() / 4) + " pixels)");
    double most = 0.0;
    size_t over = 0;
    for (size_t p = 0; p < a.size(); p += 4) {
        double pixel = 0.0;
        for (size_t i = p; i < p + 4; ++i) {
            double d = std::fabs(double(a[i]) - double(b[i]));
            if (!(d <= pixel)) pixel = std::isnan(d) ? INFINITY : d;  // a NaN on either side fails
        }
        most = std::max(most, pixel);
        over += pixel > TOLERANCE;
    }
    std::printf("%.6g %zu %zu\n", most, over, a.size() / 4);
    return over * GRAZING_PIXELS_PER <= a.size() / 4 ? 0 : 1;
}

nlohmann::json read_json(const std::string& path) {
    try {
        return nlohmann::json::parse(read_file(path));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path + ": " + e.what());
    }
}

int median(const std::string& path) {
    nlohmann::json stats = read_json(path);
    std::vector<double> ms;
    for (const auto& f : stats.at("frames")) ms.push_back(f.at("frame_ms").get<double>());
    if (ms.empty()) throw std::runtime_error(path + ": no frames");
    if (ms.size() > 1) ms.erase(ms.begin());
    std::sort(ms.begin(), ms.end());
    size_t n = ms.size();
    std::printf("%.3f\n", n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]));
    return 0;
}

std::vector<std::string> split_tabs(const std::string& line) {
    std::vector<std::string> fields;
    std::string::size_type from = 0, tab;
    while ((tab = line.find('\t', from)) != std::string::npos) {
        fields.push_back(line.substr(from, tab - from));
        from = tab + 1;
    }
    fields.push_back(line.substr(from));
    return fields;
}

std::string cell(const std::string& s) { return s.empty() ? "—" : s; }

int report(const std::string& rows_path, const std::string& json_path, const std::string& md_path) {
    std::istringstream in(read_file(rows_path));
    nlohmann::json out = {{"tolerance", TOLERANCE}, {"rows", nlohmann::json::array()}};
    std::ostringstream table;
    table << "| mesh | size | traversal | median ms | max error vs reference | result |\n"
          << "|---|---|---|---|---|---|\n";
    bool failed = false;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::vector<std::string> f = split_tabs(line);
        if (line[0] == '#') {
            out[f[0].substr(1)] = f.size() > 1 ? f[1] : "";
            continue;
        }
        if (f.size() != 7) throw std::runtime_error(rows_path + ": expected 7 fields, not " + std::to_string(f.size()) + ": " + line);
        nlohmann::json row = {{"mesh", f[0]}, {"size", f[1]}, {"traversal", f[2]}, {"result", f[5]}, {"note", f[6]}};
        row["median_ms"] = f[3].empty() ? nlohmann::json() : nlohmann::json(std::stod(f[3]));
        row["max_error"] = f[4].empty() ? nlohmann::json() : nlohmann::json(std::stod(f[4]));
        out["rows"].push_back(row);
        failed |= f[5] == "fail";
        table << "| " << f[0] << " | " << f[1] << " | " << f[2] << " | " << cell(f[3]) << " | " << cell(f[4]) << " | " << f[5]
              << (f[6].empty() ? "" : " (" + f[6] + ")") << " |\n";
    }
    out["passed"] = !failed;
    std::ofstream json(json_path), md(md_path);
    json << out.dump(2) << "\n";
    md << "# gpu-check\n\n";
    for (const char* key : {"device", "devices", "version", "date", "mode", "validation"})
        if (out.contains(key)) md << "- " << key << ": " << out[key].get<std::string>() << "\n";
    md << "\n" << table.str() << "\nResult: " << (failed ? "FAIL" : "pass") << " (within 1/255 per channel of the CPU reference in all but 1 in "
       << GRAZING_PIXELS_PER << " pixels)\n";
    if (!json || !md) throw std::runtime_error("cannot write " + json_path + " or " + md_path);
    return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> a(argv + 1, argv + argc);
    try {
        if (a.size() == 3 && a[0] == "compare") return compare(a[1], a[2]);
        if (a.size() == 2 && a[0] == "median") return median(a[1]);
        if (a.size() == 2 && a[0] == "device") {
            std::printf("%s\n", read_json(a[1]).at("device").get<std::string>().c_str());
            return 0;
        }
        if (a.size() == 4 && a[0] == "report") return report(a[1], a[2], a[3]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpu_check_tool: %s\n", e.what());
        return 2;
    }
    std::fprintf(stderr, "usage: gpu_check_tool compare A.raw B.raw | median STATS.json | device STATS.json | "
                         "report ROWS.tsv OUT.json OUT.md\n");
    return 2;
}
