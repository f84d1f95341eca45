// The transfer-function editor: presets, the colour bar, the opacity curve over the field's
// histogram, the data range, the opacity scale, and ParaView JSON import and export.
#pragma once

#include "app/session.h"
#include "renderer/transfer_function.h"

namespace sm {

struct TfEditor {
    int dragged = -1;            // the opacity point under the mouse button, or -1
    bool log_histogram = true;
    bool log_opacity = false;    // fine control near 0: the curve's height is log-scaled
    char path[512] = "colormap.json";
    std::string message;         // what the last import or export said
};

struct TfEdit {
    bool changed = false;   // the function or the scale changed this frame
    bool dragging = false;  // a point or a range is being dragged: render reduced
};

// Edits tf (data units) in the current ImGui window. `data` is the field's range over every
// timestep; `histogram` counts the shown values over it.
TfEdit edit_transfer_function(TfEditor& e, TransferFunction& tf, float& opacity_scale, const FieldRange& data,
                              const Histogram& histogram);

// The edits a script makes, shared with the editor's widgets.
void add_opacity_point(TransferFunction& tf, double x, float a);
TransferFunction apply_preset(const TransferFunction& tf, const std::string& name);

}  // namespace sm
