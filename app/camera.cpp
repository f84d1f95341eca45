#include "app/camera.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace sm {

CameraPose orbit(const CameraPose& v, float yaw_deg, float pitch_deg) {
    glm::dvec3 offset = v.eye - v.look;
    glm::dvec3 up = glm::normalize(v.up);
    glm::dvec3 right = glm::normalize(glm::cross(-offset, up));
    auto turned = [&](double pitch) {
        glm::dmat4 turn = glm::rotate(glm::dmat4(1.0), glm::radians(-double(yaw_deg)), up);
        turn = glm::rotate(turn, glm::radians(pitch), right);
        return glm::dvec3(turn * glm::dvec4(offset, 0.0));
    };
    glm::dvec3 to = turned(pitch_deg);
    // Within a degree of the up axis, only the yaw: the up vector must not flip.
    if (std::abs(glm::dot(glm::normalize(to), up)) > std::cos(glm::radians(1.0))) to = turned(0.0);
    CameraPose out = v;
    out.eye = v.look + to;
    return out;
}

CameraPose pan(const CameraPose& v, float right, float up) {
    glm::dvec3 forward = v.look - v.eye;
    double height = 2.0 * glm::length(forward) * std::tan(glm::radians(double(v.fovy_deg)) * 0.5);
    glm::dvec3 r = glm::normalize(glm::cross(forward, v.up));
    glm::dvec3 u = glm::normalize(glm::cross(r, forward));
    glm::dvec3 move = height * (double(right) * r + double(up) * u);
    CameraPose out = v;
    out.eye += move;
    out.look += move;
    return out;
}

CameraPose zoom(const CameraPose& v, float factor) {
    glm::dvec3 offset = v.eye - v.look;
    double d = glm::length(offset);
    // The eye stays where doubles still tell it from the look-at point and square its distance:
    // 28 scripted zooms of 2 once put it on the point, and the next orbit or pan divided by zero.
    double to = std::clamp(d / double(std::max(factor, 1e-3f)), std::max(1e-15, 1e-12 * glm::length(v.look)), 1e15);
    CameraPose out = v;
    out.eye = v.look + offset * (to / d);
    return out;
}

}  // namespace sm
