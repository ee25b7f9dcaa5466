// The math types of poses and forward kinematics are GLM's: float vectors, unit quaternions and
// column-major 4x4 matrices (m[col][row], the layout OpenGL uploads: glm::value_ptr), and the
// double-precision vector and quaternion of the motion metric (eval, the keyed encoder's
// measurement, BVH angle conversion). What GLM lacks or does differently is here: zero-safe
// normalisation, axis-angle in VRML's convention, affine shortcuts. Header-only; no allocation.
//
// GLM_FORCE_CTOR_INIT is part of the interface (hanim::hanim defines it for every user): a
// default Vec3 is zero, a default Quat and Mat4 the identity, as the library relies on. Note
// GLM's quaternion constructor order: Quat(w, x, y, z).
#pragma once

#ifndef GLM_FORCE_CTOR_INIT
#if defined(GLM_SETUP_INCLUDED)
#error "GLM was included before hanim/hanim/math.hpp without GLM_FORCE_CTOR_INIT"
#endif
#define GLM_FORCE_CTOR_INIT
#endif

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <numbers>

namespace hanim {

using Vec3 = glm::vec3;
// Unit quaternion (storage x, y, z, w; constructor Quat(w, x, y, z)). Rotations compose as in
// column-vector math: (a * b) applies b first, then a.
using Quat = glm::quat;
// Column-major 4x4: m[col][row]. Affine transforms keep the last row (0, 0, 0, 1).
using Mat4 = glm::mat4;
using DVec3 = glm::dvec3;
using DQuat = glm::dquat;

// a / |a|, or zero for a zero vector (glm::normalize would give NaN).
inline Vec3 normalize(Vec3 a) {
  const float l = glm::length(a);
  return l > 0 ? a * (1.0f / l) : Vec3{};
}
// q / |q|, or the identity for a zero quaternion (glm::normalize gives that too, but only below
// its own threshold, and is not preferred over this by overload resolution).
inline Quat normalize(Quat q) {
  const float l = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return l > 0 ? Quat(q.w / l, q.x / l, q.y / l, q.z / l) : Quat{};
}
// v rotated by the unit quaternion q (the same arithmetic in float and double).
template <typename T, glm::qualifier P>
inline glm::vec<3, T, P> rotate(const glm::qua<T, P>& q, const glm::vec<3, T, P>& v) {
  const glm::vec<3, T, P> u(q.x, q.y, q.z);
  const glm::vec<3, T, P> t = T(2) * glm::cross(u, v);
  return v + q.w * t + glm::cross(u, t);
}
// Rotation of `degrees` about coordinate axis 0 (x), 1 (y) or 2 (z): a BVH rotation channel.
inline DQuat axis_rotation_deg(int axis, double degrees) {
  const double h = degrees * std::numbers::pi / 360.0;
  DQuat q(std::cos(h), 0, 0, 0);
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = std::sin(h);
  return q;
}
// Geodesic angle between two rotations in radians, in [0, pi]; q and -q are the same rotation.
template <typename T, glm::qualifier P>
inline T angle_between(const glm::qua<T, P>& a, const glm::qua<T, P>& b) {
  const glm::qua<T, P> d = glm::conjugate(a) * b;
  const T s = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return T(2) * std::atan2(s, std::fabs(d.w));
}

// Rotation of `angle` radians about `axis` (any length > 0; a zero axis gives identity).
inline Quat quat_from_axis_angle(Vec3 axis, float angle) {
  const Vec3 n = normalize(axis);
  const float s = std::sin(angle * 0.5f);
  if (n == Vec3{}) return {};
  return Quat(std::cos(angle * 0.5f), n.x * s, n.y * s, n.z * s);
}
// Axis (unit) and angle in [0, pi]; identity gives axis (0, 0, 1) and angle 0.
inline void quat_to_axis_angle(Quat q, Vec3& axis, float& angle) {
  if (q.w < 0) q = -q;
  const float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (s < 1e-12f) {
    axis = {0, 0, 1};
    angle = 0;
    return;
  }
  axis = {q.x / s, q.y / s, q.z / s};
  angle = 2.0f * std::atan2(s, q.w);
}
// Spherical interpolation along the shorter arc, t in [0, 1] (linear, renormalised, when the
// two are within 1.8 degrees, where slerp's division loses precision).
inline Quat slerp(Quat a, Quat b, float t) {
  float d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (d < 0) {
    b = -b;
    d = -d;
  }
  float wa = 1 - t, wb = t;
  if (d < 0.9995f) {
    const float theta = std::acos(d);
    const float s = std::sin(theta);
    wa = std::sin((1 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  return normalize(
      Quat(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z));
}

inline Vec3 translation(const Mat4& m) {
  return Vec3(m[3]);
}
inline Vec3 transform_point(const Mat4& m, Vec3 p) {
  return {m[0][0] * p.x + m[1][0] * p.y + m[2][0] * p.z + m[3][0],
          m[0][1] * p.x + m[1][1] * p.y + m[2][1] * p.z + m[3][1],
          m[0][2] * p.x + m[1][2] * p.y + m[2][2] * p.z + m[3][2]};
}

// Product of two affine matrices (a applied after b): the 3x4 part only, last row (0, 0, 0, 1).
inline Mat4 mul_affine(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 3; ++row)
      r[c][row] = a[0][row] * b[c][0] + a[1][row] * b[c][1] + a[2][row] * b[c][2] +
                  (c == 3 ? a[3][row] : 0.0f);
    r[c][3] = c == 3 ? 1.0f : 0.0f;
  }
  return r;
}

// The rigid transform p -> q p + t.
inline Mat4 rigid(Quat q, Vec3 t) {
  const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const float wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  Mat4 r;
  r[0][0] = 1 - 2 * (yy + zz);
  r[0][1] = 2 * (xy + wz);
  r[0][2] = 2 * (xz - wy);
  r[1][0] = 2 * (xy - wz);
  r[1][1] = 1 - 2 * (xx + zz);
  r[1][2] = 2 * (yz + wx);
  r[2][0] = 2 * (xz + wy);
  r[2][1] = 2 * (yz - wx);
  r[2][2] = 1 - 2 * (xx + yy);
  r[3] = glm::vec4(t, 1.0f);
  return r;
}

// Inverse of an affine matrix; identity when it is singular (a zero scale).
inline Mat4 inverse_affine(const Mat4& a) {
  const float* m = glm::value_ptr(a);
  const float c00 = m[5] * m[10] - m[9] * m[6], c01 = m[8] * m[6] - m[4] * m[10],
              c02 = m[4] * m[9] - m[8] * m[5];
  const float det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  Mat4 r;
  if (std::fabs(det) < 1e-30f) return r;
  float* o = glm::value_ptr(r);
  const float k = 1.0f / det;
  o[0] = c00 * k;
  o[4] = c01 * k;
  o[8] = c02 * k;
  o[1] = (m[9] * m[2] - m[1] * m[10]) * k;
  o[5] = (m[0] * m[10] - m[8] * m[2]) * k;
  o[9] = (m[8] * m[1] - m[0] * m[9]) * k;
  o[2] = (m[1] * m[6] - m[5] * m[2]) * k;
  o[6] = (m[4] * m[2] - m[0] * m[6]) * k;
  o[10] = (m[0] * m[5] - m[4] * m[1]) * k;
  const Vec3 t{m[12], m[13], m[14]};
  o[12] = -(o[0] * t.x + o[4] * t.y + o[8] * t.z);
  o[13] = -(o[1] * t.x + o[5] * t.y + o[9] * t.z);
  o[14] = -(o[2] * t.x + o[6] * t.y + o[10] * t.z);
  return r;
}

}  // namespace hanim
