#include "app/view/script.h"

#include "app/options.h"
#include "core/errors.h"
#include "core/text_file.h"

#include <cmath>
#include <map>
#include <sstream>

namespace sm {
namespace {

enum class Arg { Number, Word, Rest, OnOff };

const std::map<std::string, std::vector<Arg>>& grammar() {
    static const std::map<std::string, std::vector<Arg>> g = {
        {"wait-frame", {}},
        {"wait-orbit", {Arg::Number}},
        {"orbit", {Arg::Number, Arg::Number}},
        {"spin", {Arg::Number, Arg::Number}},
        {"pan", {Arg::Number, Arg::Number}},
        {"zoom", {Arg::Number}},
        {"reset-view", {}},
        {"field", {Arg::Rest}},
        {"timestep", {Arg::Number}},
        {"play", {Arg::OnOff}},
        {"rate", {Arg::Number}},
        {"preset", {Arg::Rest}},
        {"opacity-point", {Arg::Number, Arg::Number}},
        {"opacity-scale", {Arg::Number}},
        {"range", {Arg::Number, Arg::Number}},
        {"compositor", {Arg::Word}},
        {"shading", {Arg::Word}},
        {"shadows", {Arg::OnOff}},
        {"light", {Arg::Word}},
        {"ao", {Arg::Number}},
        {"ao-radius", {Arg::Number}},
        {"shadow-step", {Arg::Number}},
        {"heatmap", {Arg::OnOff}},
        {"reduce", {Arg::OnOff}},
        {"screenshot", {Arg::Rest}},
        {"capture", {Arg::Rest}},
        {"save-session", {Arg::Rest}},
        {"load-session", {Arg::Rest}},
        {"export-tf", {Arg::Rest}},
        {"import-tf", {Arg::Rest}},
        {"sleep", {Arg::Number}},
        {"quit", {}},
    };
    return g;
}

}  // namespace

double ScriptAction::number(size_t i) const { return std::stod(words.at(i)); }

std::vector<ScriptAction> read_script(const std::string& path) {
    std::istringstream in(read_text_file(path, "a viewer script"));
    std::vector<ScriptAction> actions;
    std::string text;
    for (int line = 1; std::getline(in, text); ++line) {
        if (size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
        std::istringstream words(text);
        ScriptAction a;
        a.line = line;
        if (!(words >> a.verb)) continue;
        std::string where = path + ":" + std::to_string(line) + ": ";
        auto it = grammar().find(a.verb);
        if (it == grammar().end()) throw InputError(where + "unknown action '" + a.verb + "' (see view --help)");
        for (Arg arg : it->second) {
            std::string w;
            if (arg == Arg::Rest) {
                std::getline(words >> std::ws, w);
                while (!w.empty() && std::isspace((unsigned char)w.back())) w.pop_back();
            } else {
                words >> w;
            }
            if (w.empty()) throw InputError(where + a.verb + ": missing an argument");
            if (arg == Arg::Number) {
                size_t used = 0;
                double x = 0;
                try {
                    x = std::stod(w, &used);
                } catch (const std::exception&) {
                    used = 0;
                }
                if (used != w.size() || !std::isfinite(x)) throw InputError(where + a.verb + ": '" + w + "' is not a number");
            }
            if (arg == Arg::OnOff && w != "on" && w != "off") throw InputError(where + a.verb + ": expected on or off, got '" + w + "'");
            a.words.push_back(w);
        }
        std::string extra;
        if (words >> extra) throw InputError(where + a.verb + ": unexpected '" + extra + "'");
        if (a.verb == "compositor") parse_compositor(a.words[0], where + "compositor");
        actions.push_back(a);
    }
    return actions;
}

}  // namespace sm
