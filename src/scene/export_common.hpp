// What the scene exports (glTF, USD) share: a fish's orientation as a quaternion, and names made
// safe for formats that allow only letters, digits and underscores.
#pragma once

#include <anemone/field.hpp>

#include <glm/gtc/quaternion.hpp>

#include <cctype>
#include <string>

namespace anemone::detail {

/// The carrier's frame (x forward, y left, z up) as a rotation from the fish's own axes.
inline glm::dquat carrierRotation(const CarrierPose& pose) {
    return glm::normalize(glm::quat_cast(glm::dmat3(pose.forward, pose.left, pose.up)));
}

/// `name` with every character but a letter or a digit replaced by an underscore.
inline std::string underscored(std::string name) {
    for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return name;
}

}  // namespace anemone::detail
