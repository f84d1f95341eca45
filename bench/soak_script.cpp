// Writes a random viewer script for bench/soak.sh to stdout (app/view/random_script.h):
//   bench_soak_script SEED ACTIONS DIR RANKS TIMESTEPS FIELD:LO:HI...
// DIR takes the session, transfer-function and screenshot round trips; RANKS above 1 leaves out
// the actions only one rank can run.
#include "app/view/random_script.h"

#include <cstdio>
#include <iostream>
#include <random>
#include <string>

int main(int argc, char** argv) {
    if (argc < 7) {
        std::fprintf(stderr, "usage: %s SEED ACTIONS DIR RANKS TIMESTEPS FIELD:LO:HI...\n", argv[0]);
        return 2;
    }
    sm::ScriptDataset d;
    d.dir = argv[3];
    d.one_rank = std::stoi(argv[4]) == 1;
    d.timesteps = std::stoi(argv[5]);
    for (int i = 6; i < argc; ++i) {
        std::string f = argv[i];
        size_t a = f.rfind(':', f.rfind(':') - 1), b = f.rfind(':');
        d.fields.push_back(f.substr(0, a));
        d.ranges.push_back({std::stod(f.substr(a + 1, b - a - 1)), std::stod(f.substr(b + 1))});
    }
    std::mt19937 random(std::stoul(argv[1]));
    std::cout << sm::random_script(d, std::stoul(argv[2]), [&](uint32_t n) { return std::uniform_int_distribution<uint32_t>(0, n - 1)(random); });
}
