#include "app/view/random_script.h"

#include "renderer/transfer_function.h"

#include <cstdio>
#include <sstream>

namespace sm {

std::string random_script(const ScriptDataset& d, size_t actions, const Pick& pick) {
    // A number from lo to hi in a thousand steps, with the digits a small data range needs.
    auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * pick(1001) / 1000.0; };
    auto text = [](double x) {
        char t[32];
        std::snprintf(t, sizeof t, "%.9g", x);
        return std::string(t);
    };
    auto number = [&](double lo, double hi) { return text(uniform(lo, hi)); };
    auto on_off = [&] { return pick(2) ? "on" : "off"; };
    const std::vector<std::string> presets = preset_names();
    size_t field = 0;  // the shown field: ranges and opacity points are drawn in its units
    std::ostringstream s;
    s << "wait-frame\n";
    // The first lit frame compiles the lit marcher, which on a CPU device takes its memory for good
    // (lavapipe: 1.6 GB over half a minute): first, so that the soak's minute 1 has it.
    if (d.one_rank) s << "shading phong\nwait-frame\nshading none\nwait-frame\n";
    for (size_t i = 0, since_wait = 0; i < actions; ++i) {
        double lo = d.ranges[field][0], hi = d.ranges[field][1], span = hi - lo;
        switch (pick(d.one_rank ? 25 : 23)) {
        case 0: s << "orbit " << number(-180, 180) << ' ' << number(-90, 90); break;
        case 1: s << "spin " << number(-90, 90) << ' ' << number(0, 2); break;
        case 2: s << "pan " << number(-0.5, 0.5) << ' ' << number(-0.5, 0.5); break;
        case 3: s << "zoom " << number(0.5, 2); break;
        case 4: s << "reset-view"; break;
        case 5:
            field = pick(uint32_t(d.fields.size()));
            s << "field " << d.fields[field];
            break;
        case 6: s << "timestep " << pick(uint32_t(d.timesteps)); break;
        case 7: s << "play " << on_off(); break;
        case 8: s << "rate " << number(0.5, 20); break;
        case 9: s << "preset " << presets[pick(uint32_t(presets.size()))]; break;
        case 10: s << "opacity-point " << number(lo - 0.1 * span, hi + 0.1 * span) << ' ' << number(0, 1); break;
        case 11: s << "opacity-scale " << number(0, 4); break;
        case 12: {
            double a = uniform(lo - 0.5 * span, hi);
            s << "range " << text(a) << ' ' << text(a + uniform(0.01 * span, 1.5 * span));
            break;
        }
        case 13: s << "compositor " << (pick(2) ? "deep" : "single"); break;
        case 14: s << "heatmap " << on_off(); break;
        case 15: s << "reduce " << on_off(); break;
        case 16: s << "screenshot " << d.dir << "/shot.png"; break;
        case 17: s << "save-session " << d.dir << "/session.json\nload-session " << d.dir << "/session.json"; break;
        case 18: s << "export-tf " << d.dir << "/tf.json\nimport-tf " << d.dir << "/tf.json"; break;
        case 19: s << "light headlight"; break;
        case 20: s << "light " << number(-1, 1) << ',' << number(-1, 1) << ',' << number(0.1, 1); break;
        case 21: s << "ao-radius " << number(0.01, 1); break;
        case 22: s << "shadow-step " << number(1, 8); break;
        // One rank only. A lit frame is many times slower on a CPU device: each is one frame,
        // lit as drawn, and then back to unlit, so that the soak keeps rendering.
        case 23:
            s << "shading " << (pick(2) ? "phong" : "none") << "\nshadows " << on_off() << "\nao " << pick(5)
              << "\nwait-frame\nshading none\nshadows off\nao 0";
            break;
        case 24: s << "light point:" << number(-1, 1) << ',' << number(-1, 1) << ',' << number(-1, 1); break;
        }
        s << '\n';
        if (++since_wait >= 4 || pick(3) == 0) {
            s << "wait-frame\n";
            since_wait = 0;
        }
    }
    return s.str();
}

}  // namespace sm
