#include "app/view/tf_editor.h"

#include "core/errors.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace sm {
namespace {

// Opacity shown on a log axis: 0 and 1 stay put, 0.001 sits a third of the way up.
float to_axis(float a, bool log) { return log ? std::log10(1.0f + 999.0f * a) / 3.0f : a; }
float from_axis(float v, bool log) { return log ? (std::pow(10.0f, 3.0f * v) - 1.0f) / 999.0f : v; }

// The data axis in double, as the function holds it: a range over pressure near 1e5 is finer
// than a float.
double tf_lo(const TransferFunction& tf) { return std::min(tf.rgb.front().x, tf.opacity.front().x); }
double tf_hi(const TransferFunction& tf) { return std::max(tf.rgb.back().x, tf.opacity.back().x); }

ImU32 colour(glm::vec4 c) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, 1.0f)); }

void colour_bar(const TransferFunction& tf, ImVec2 size) {
    ImDrawList* draw = ImGui::GetWindowDrawList();
    ImVec2 at = ImGui::GetCursorScreenPos();
    const int steps = 96;
    double lo = tf_lo(tf), hi = tf_hi(tf);
    for (int i = 0; i < steps; ++i) {
        float x0 = at.x + size.x * float(i) / steps, x1 = at.x + size.x * float(i + 1) / steps;
        glm::vec4 c = evaluate(tf, lo + (hi - lo) * (i + 0.5) / steps);
        draw->AddRectFilled(ImVec2(x0, at.y), ImVec2(x1, at.y + size.y), colour(c));
    }
    ImGui::Dummy(size);
}

}  // namespace

void add_opacity_point(TransferFunction& tf, double x, float a) {
    OpacityPoint p{x, std::clamp(a, 0.0f, 1.0f)};
    auto at = std::upper_bound(tf.opacity.begin(), tf.opacity.end(), x, [](double v, const OpacityPoint& q) { return v < q.x; });
    tf.opacity.insert(at, p);
}

TransferFunction apply_preset(const TransferFunction& tf, const std::string& name) {
    TransferFunction out = preset(name, tf_lo(tf), tf_hi(tf));
    out.opacity = tf.opacity;  // a new colour map keeps the opacity curve someone drew
    return out;
}

TfEdit edit_transfer_function(TfEditor& e, TransferFunction& tf, float& opacity_scale, const FieldRange& data,
                              const Histogram& histogram) {
    TfEdit edit;
    if (ImGui::BeginCombo("colour map", tf.name.c_str())) {
        for (const std::string& name : preset_names())
            if (ImGui::Selectable(name.c_str(), name == tf.name)) {
                tf = apply_preset(tf, name);
                edit.changed = true;
            }
        ImGui::EndCombo();
    }
    const float width = ImGui::GetContentRegionAvail().x;
    colour_bar(tf, ImVec2(width, 14.0f));

    // The opacity curve over the histogram: click to add a point, drag to move, right-click to delete.
    const ImVec2 size(width, 130.0f);
    ImVec2 at = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("opacity", size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(at, ImVec2(at.x + size.x, at.y + size.y), IM_COL32(30, 30, 34, 255));
    double lo = tf_lo(tf), hi = tf_hi(tf);
    double span = hi > lo ? hi - lo : 1.0;
    uint64_t most = std::max<uint64_t>(1, *std::max_element(histogram.begin(), histogram.end()));
    double data_span = data.range[1] > data.range[0] ? data.range[1] - data.range[0] : 1.0;
    for (size_t b = 0; b < histogram.size(); ++b) {
        double h = e.log_histogram ? std::log1p(double(histogram[b])) / std::log1p(double(most)) : double(histogram[b]) / double(most);
        double x0 = data.range[0] + data_span * b / histogram.size(), x1 = data.range[0] + data_span * (b + 1) / histogram.size();
        float px0 = at.x + size.x * float((x0 - lo) / span), px1 = at.x + size.x * float((x1 - lo) / span);
        if (px1 < at.x || px0 > at.x + size.x) continue;
        draw->AddRectFilled(ImVec2(std::max(px0, at.x), at.y + size.y * float(1.0 - h)), ImVec2(std::min(px1, at.x + size.x), at.y + size.y),
                            IM_COL32(90, 90, 100, 255));
    }
    auto screen = [&](const OpacityPoint& p) {
        return ImVec2(at.x + size.x * float((p.x - lo) / span), at.y + size.y * (1.0f - to_axis(p.y, e.log_opacity)));
    };
    for (size_t i = 0; i + 1 < tf.opacity.size(); ++i)
        draw->AddLine(screen(tf.opacity[i]), screen(tf.opacity[i + 1]), IM_COL32(255, 255, 255, 255), 2.0f);
    ImVec2 mouse = ImGui::GetIO().MousePos;
    int near = -1;
    for (size_t i = 0; i < tf.opacity.size(); ++i) {
        ImVec2 p = screen(tf.opacity[i]);
        float d = std::hypot(p.x - mouse.x, p.y - mouse.y);
        if (d < 7.0f) near = int(i);
        draw->AddCircleFilled(p, 4.5f, int(i) == e.dragged ? IM_COL32(255, 200, 0, 255) : IM_COL32(255, 255, 255, 255));
    }
    double mx = lo + span * std::clamp((mouse.x - at.x) / size.x, 0.0f, 1.0f);
    float my = from_axis(std::clamp(1.0f - (mouse.y - at.y) / size.y, 0.0f, 1.0f), e.log_opacity);
    if (ImGui::IsItemActivated() && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        if (near < 0) {
            add_opacity_point(tf, mx, my);
            near = int(std::find_if(tf.opacity.begin(), tf.opacity.end(), [&](const OpacityPoint& p) { return p.x == mx && p.y == my; }) -
                       tf.opacity.begin());
            edit.changed = true;
        }
        e.dragged = near;
    }
    if (e.dragged >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left) && e.dragged < int(tf.opacity.size())) {
        OpacityPoint& p = tf.opacity[size_t(e.dragged)];
        // The end points keep the range; inner points stay between their neighbours.
        bool end = e.dragged == 0 || e.dragged + 1 == int(tf.opacity.size());
        double x = end ? p.x : std::clamp(mx, tf.opacity[size_t(e.dragged) - 1].x, tf.opacity[size_t(e.dragged) + 1].x);
        if (x != p.x || my != p.y) edit.changed = true;
        p.x = x;
        p.y = my;
        edit.dragging = true;
    } else {
        e.dragged = -1;
    }
    if (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && near >= 0 && tf.opacity.size() > 2) {
        tf.opacity.erase(tf.opacity.begin() + near);
        edit.changed = true;
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("value %.4g, opacity %.4g", mx, my);
    ImGui::Checkbox("log histogram", &e.log_histogram);
    ImGui::SameLine();
    ImGui::Checkbox("log opacity axis", &e.log_opacity);

    double range[2] = {lo, hi};
    if (ImGui::DragScalarN("range", ImGuiDataType_Double, range, 2, float(span / 500.0), nullptr, nullptr, "%.7g") &&
        range[1] > range[0]) {
        tf = rescale(tf, range[0], range[1]);
        edit.changed = true;
    }
    edit.dragging = edit.dragging || ImGui::IsItemActive();
    ImGui::SameLine();
    if (ImGui::SmallButton("data range")) {
        tf = rescale(tf, data.range[0], data.range[1]);
        edit.changed = true;
    }
    if (ImGui::SliderFloat("opacity scale", &opacity_scale, 0.01f, 10.0f, "%.3g", ImGuiSliderFlags_Logarithmic)) edit.changed = true;
    edit.dragging = edit.dragging || ImGui::IsItemActive();

    ImGui::InputText("file", e.path, sizeof e.path);
    if (ImGui::Button("import ParaView JSON")) {
        try {
            tf = read_transfer_function(e.path);
            e.message = std::string("read ") + e.path;
            edit.changed = true;
        } catch (const InputError& error) {
            e.message = error.what();
        }
    }
    ImGui::SameLine();
    if (ImGui::Button("export")) {
        try {
            write_transfer_function(tf, e.path);
            e.message = std::string("wrote ") + e.path;
        } catch (const InputError& error) {
            e.message = error.what();
        }
    }
    if (!e.message.empty()) ImGui::TextWrapped("%s", e.message.c_str());
    return edit;
}

}  // namespace sm
