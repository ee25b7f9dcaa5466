// Small value types for poses and forward kinematics: vectors, unit quaternions and column-major
// 4x4 matrices (the layout OpenGL uploads). Header-only so per-frame loops inline; no allocation.
#pragma once

#include <cmath>

namespace hanim {

struct Vec3 {
  float x = 0, y = 0, z = 0;
  bool operator==(const Vec3&) const = default;
};

inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator-(Vec3 a) {
  return {-a.x, -a.y, -a.z};
}
inline Vec3 operator*(Vec3 a, float s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(float s, Vec3 a) {
  return a * s;
}
inline float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
  float l = length(a);
  return l > 0 ? a * (1.0f / l) : Vec3{};
}

// Unit quaternion (x, y, z, w). Rotations compose as in column-vector math: (a * b) applies b
// first, then a.
struct Quat {
  float x = 0, y = 0, z = 0, w = 1;
  bool operator==(const Quat&) const = default;
};

inline Quat operator*(Quat a, Quat b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline Quat conjugate(Quat q) {
  return {-q.x, -q.y, -q.z, q.w};
}
inline float dot(Quat a, Quat b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
inline Quat normalize(Quat q) {
  float l = std::sqrt(dot(q, q));
  return l > 0 ? Quat{q.x / l, q.y / l, q.z / l, q.w / l} : Quat{};
}
inline Vec3 rotate(Quat q, Vec3 v) {
  Vec3 u{q.x, q.y, q.z};
  Vec3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// Rotation of `angle` radians about `axis` (any length > 0; a zero axis gives identity).
inline Quat quat_from_axis_angle(Vec3 axis, float angle) {
  Vec3 n = normalize(axis);
  float s = std::sin(angle * 0.5f);
  if (n == Vec3{}) return {};
  return {n.x * s, n.y * s, n.z * s, std::cos(angle * 0.5f)};
}
// Axis (unit) and angle in [0, pi]; identity gives axis (0, 0, 1) and angle 0.
inline void quat_to_axis_angle(Quat q, Vec3& axis, float& angle) {
  if (q.w < 0) q = {-q.x, -q.y, -q.z, -q.w};
  float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (s < 1e-12f) {
    axis = {0, 0, 1};
    angle = 0;
    return;
  }
  axis = {q.x / s, q.y / s, q.z / s};
  angle = 2.0f * std::atan2(s, q.w);
}
// Spherical interpolation along the shorter arc, t in [0, 1].
inline Quat slerp(Quat a, Quat b, float t) {
  float d = dot(a, b);
  if (d < 0) {
    b = {-b.x, -b.y, -b.z, -b.w};
    d = -d;
  }
  float wa = 1 - t, wb = t;
  if (d < 0.9995f) {
    float theta = std::acos(d);
    float s = std::sin(theta);
    wa = std::sin((1 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  return normalize(
      Quat{wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w});
}
// Geodesic angle between two rotations in radians, in [0, pi]; q and -q are the same rotation.
inline float angle_between(Quat a, Quat b) {
  Quat d = conjugate(a) * b;
  float s = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2.0f * std::atan2(s, std::fabs(d.w));
}

// Column-major 4x4: m[col * 4 + row]. Affine transforms keep the last row (0, 0, 0, 1).
struct Mat4 {
  float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  Vec3 translation() const { return {m[12], m[13], m[14]}; }
  Vec3 transform_point(Vec3 p) const {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
            m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
  }
};

// Product of two affine matrices (a applied after b).
inline Mat4 mul_affine(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c) {
    const float* bc = b.m + c * 4;
    for (int row = 0; row < 3; ++row)
      r.m[c * 4 + row] = a.m[row] * bc[0] + a.m[4 + row] * bc[1] + a.m[8 + row] * bc[2] +
                         (c == 3 ? a.m[12 + row] : 0.0f);
    r.m[c * 4 + 3] = c == 3 ? 1.0f : 0.0f;
  }
  return r;
}

// The rigid transform p -> q p + t.
inline Mat4 rigid(Quat q, Vec3 t) {
  float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  float wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  Mat4 r;
  r.m[0] = 1 - 2 * (yy + zz);
  r.m[1] = 2 * (xy + wz);
  r.m[2] = 2 * (xz - wy);
  r.m[4] = 2 * (xy - wz);
  r.m[5] = 1 - 2 * (xx + zz);
  r.m[6] = 2 * (yz + wx);
  r.m[8] = 2 * (xz + wy);
  r.m[9] = 2 * (yz - wx);
  r.m[10] = 1 - 2 * (xx + yy);
  r.m[12] = t.x;
  r.m[13] = t.y;
  r.m[14] = t.z;
  return r;
}

// Inverse of an affine matrix; identity when it is singular (a zero scale).
inline Mat4 inverse_affine(const Mat4& a) {
  const float* m = a.m;
  float c00 = m[5] * m[10] - m[9] * m[6], c01 = m[8] * m[6] - m[4] * m[10],
        c02 = m[4] * m[9] - m[8] * m[5];
  float det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  Mat4 r;
  if (std::fabs(det) < 1e-30f) return r;
  float k = 1.0f / det;
  r.m[0] = c00 * k;
  r.m[4] = c01 * k;
  r.m[8] = c02 * k;
  r.m[1] = (m[9] * m[2] - m[1] * m[10]) * k;
  r.m[5] = (m[0] * m[10] - m[8] * m[2]) * k;
  r.m[9] = (m[8] * m[1] - m[0] * m[9]) * k;
  r.m[2] = (m[1] * m[6] - m[5] * m[2]) * k;
  r.m[6] = (m[4] * m[2] - m[0] * m[6]) * k;
  r.m[10] = (m[0] * m[5] - m[4] * m[1]) * k;
  Vec3 t{m[12], m[13], m[14]};
  r.m[12] = -(r.m[0] * t.x + r.m[4] * t.y + r.m[8] * t.z);
  r.m[13] = -(r.m[1] * t.x + r.m[5] * t.y + r.m[9] * t.z);
  r.m[14] = -(r.m[2] * t.x + r.m[6] * t.y + r.m[10] * t.z);
  return r;
}

}  // namespace hanim
