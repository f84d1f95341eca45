#include "app/view/camera.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace sm {

View orbit(const View& v, float yaw_deg, float pitch_deg) {
    glm::vec3 offset = v.eye - v.look;
    glm::vec3 up = glm::normalize(v.up);
    glm::vec3 right = glm::normalize(glm::cross(-offset, up));
    auto turned = [&](float pitch) {
        glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(-yaw_deg), up);
        turn = glm::rotate(turn, glm::radians(pitch), right);
        return glm::vec3(turn * glm::vec4(offset, 0.0f));
    };
    glm::vec3 to = turned(pitch_deg);
    // Within a degree of the up axis, only the yaw: the up vector must not flip.
    if (std::abs(glm::dot(glm::normalize(to), up)) > std::cos(glm::radians(1.0f))) to = turned(0.0f);
    View out = v;
    out.eye = v.look + to;
    return out;
}

View pan(const View& v, float right, float up) {
    glm::vec3 forward = v.look - v.eye;
    float height = 2.0f * glm::length(forward) * std::tan(glm::radians(v.fovy_deg) * 0.5f);
    glm::vec3 r = glm::normalize(glm::cross(forward, v.up));
    glm::vec3 u = glm::normalize(glm::cross(r, forward));
    glm::vec3 move = height * (right * r + up * u);
    View out = v;
    out.eye += move;
    out.look += move;
    return out;
}

View zoom(const View& v, float factor) {
    glm::vec3 offset = v.eye - v.look;
    float d = glm::length(offset);
    // The eye stays where floats still tell it from the look-at point and square its distance:
    // 28 scripted zooms of 2 put it on the point, and the next orbit or pan divided by zero.
    float to = std::clamp(d / std::max(factor, 1e-3f), std::max(1e-15f, 1e-4f * glm::length(v.look)), 1e15f);
    View out = v;
    out.eye = v.look + offset * (to / d);
    return out;
}

}  // namespace sm
