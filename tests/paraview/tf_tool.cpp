// shellmarch's side of tf_roundtrip.py:
//   tf_tool write-preset NAME LO HI OUT.json   writes a preset as ParaView JSON
//   tf_tool read IN.json                        prints the map as shellmarch reads it, with
//                                               "Samples": x, r, g, b, a at 101 x over its range
#include "renderer/transfer_function.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
    using namespace sm;
    std::string command = argc > 1 ? argv[1] : "";
    try {
        if (command == "write-preset" && argc == 6) {
            write_transfer_function(preset(argv[2], std::stod(argv[3]), std::stod(argv[4])), argv[5]);
            return 0;
        }
        if (command == "read" && argc == 3) {
            TransferFunction tf = read_transfer_function(argv[2]);
            nlohmann::json out = nlohmann::json::parse(transfer_function_json(tf))[0];
            double lo = std::min(tf.rgb.front().x, tf.opacity.front().x), hi = std::max(tf.rgb.back().x, tf.opacity.back().x);
            out["Samples"] = nlohmann::json::array();
            for (int i = 0; i <= 100; ++i) {
                double x = lo + (hi - lo) * i / 100.0;
                glm::vec4 c = evaluate(tf, x);
                out["Samples"].push_back({x, c.r, c.g, c.b, c.a});
            }
            std::cout << out.dump() << "\n";
            return 0;
        }
    } catch (const std::exception& e) {
        std::cerr << "tf_tool: " << e.what() << "\n";
        return 1;
    }
    std::cerr << "usage: tf_tool write-preset NAME LO HI OUT.json | tf_tool read IN.json\n";
    return 2;
}
