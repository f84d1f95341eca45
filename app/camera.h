// The viewer's camera moves, as pure functions of a CameraPose: the mouse maps onto them, scripts and
// tests call them directly.
#pragma once

#include "renderer/frame.h"

namespace sm {

// Turns the eye about the look-at point: yaw about the view's up, pitch about its right, in
// degrees. Pitch stops short of the poles, so the up vector never flips.
CameraPose orbit(const CameraPose& v, float yaw_deg, float pitch_deg);
// Moves eye and look-at together across the view, by fractions of the view's height at the
// look-at point.
CameraPose pan(const CameraPose& v, float right, float up);
// Moves the eye toward the look-at point: the distance is divided by `factor` (> 1 closer), and
// kept from 1e-12 of the look-at point's distance from zero (at least 1e-15) to 1e15.
CameraPose zoom(const CameraPose& v, float factor);

}  // namespace sm
