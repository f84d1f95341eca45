// The VTK oracle's image of one frame, for bench/run.sh's error columns: VTK's own cell location
// and interpolation at shellmarch's sample points (tests/oracle/vtk_oracle.h has the contract).
//
//   bench_oracle_image MESH FIELD WxH CAMERA TF_JSON DT UNIT_DISTANCE OUT.raw
//
// CAMERA is shellmarch's ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy; TF_JSON a ParaView colour-map file
// ([{"RGBPoints": [x, r, g, b, ...], "Points": [x, a, mid, sharp, ...]}], RGB interpolation);
// MESH a .vtu, .pvtu, legacy .vtk, or .pvd (its first timestep). OUT.raw gets W*H*4 float32
// (premultiplied r, g, b, a; row 0 the top row; no background), as render --out-raw writes.
// Prints one line of JSON with the time it took. The bench_oracle_image target: this file linked
// with shellmarch_vtk_oracle (tests/CMakeLists.txt) and nlohmann_json.
#include "tests/oracle/vtk_oracle.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::vector<double> numbers(const std::string& text, char sep) {
    std::vector<double> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, sep);) out.push_back(std::stod(item));
    return out;
}

oracle::Camera parse_camera(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
    if (parts.size() != 4) throw std::runtime_error("camera: expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got " + text);
    oracle::Camera c;
    std::array<double, 3>* vectors[3] = {&c.eye, &c.look, &c.up};
    for (int k = 0; k < 3; ++k) {
        std::vector<double> v = numbers(parts[k], ',');
        if (v.size() != 3) throw std::runtime_error("camera: expected three numbers in " + parts[k]);
        *vectors[k] = {v[0], v[1], v[2]};
    }
    c.fovy_deg = std::stod(parts[3]);
    return c;
}

oracle::TransferFunction parse_tf(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    nlohmann::json j = nlohmann::json::parse(in);
    if (j.is_array()) j = j.at(0);
    std::vector<double> rgb = j.at("RGBPoints").get<std::vector<double>>();
    std::vector<double> opacity = j.at("Points").get<std::vector<double>>();
    if (rgb.size() % 4 || opacity.size() % 4) throw std::runtime_error(path + ": RGBPoints or Points not in fours");
    oracle::TransferFunction tf;
    for (size_t i = 0; i < rgb.size(); i += 4) tf.rgb.push_back({rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]});
    for (size_t i = 0; i < opacity.size(); i += 4) tf.opacity.push_back({opacity[i], opacity[i + 1]});
    return tf;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 9) {
        std::fprintf(stderr, "usage: %s MESH FIELD WxH CAMERA TF_JSON DT UNIT_DISTANCE OUT.raw\n", argv[0]);
        return 2;
    }
    try {
        const std::string mesh = argv[1], size = argv[3], out = argv[8];
        oracle::Params p;
        p.field = argv[2];
        const auto x = size.find('x');
        if (x == std::string::npos) throw std::runtime_error("size: expected WxH, got " + size);
        p.width = std::stoi(size.substr(0, x));
        p.height = std::stoi(size.substr(x + 1));
        p.dt = std::stod(argv[6]);
        p.unit_distance = std::stod(argv[7]);
        const oracle::Camera camera = parse_camera(argv[4]);
        const oracle::TransferFunction tf = parse_tf(argv[5]);

        const auto t0 = std::chrono::steady_clock::now();
        const std::vector<float> image = oracle::render(mesh, p, camera, tf);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

        std::ofstream f(out, std::ios::binary);
        f.write(reinterpret_cast<const char*>(image.data()), std::streamsize(image.size() * sizeof(float)));
        if (!f) throw std::runtime_error(out + ": cannot write");
        std::printf("%s\n", nlohmann::json({{"mesh", mesh}, {"size", {p.width, p.height}}, {"dt", p.dt},
                                            {"unit_distance", p.unit_distance}, {"total_ms", ms}, {"out", out}})
                                .dump()
                                .c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_oracle_image: %s\n", e.what());
        return 1;
    }
    return 0;
}
