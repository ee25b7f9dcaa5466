// VRML field values as the renderer's math types (private to render/src).
#pragma once

#include "hanim/hanim/math.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::render {

inline Vec3 vec(vrml::Vec3f v) {
  return {v.x, v.y, v.z};
}
inline Vec3 vec(vrml::Color c) {
  return {c.r, c.g, c.b};
}
inline Quat quat(vrml::Rotation r) {
  return quat_from_axis_angle({r.x, r.y, r.z}, r.angle);
}

}  // namespace hanim::render
