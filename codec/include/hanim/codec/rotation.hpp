// Rotations as the stream carries them: VRML SFRotation values (unit axis, angle in radians) and
// the paper's 3-byte polar quantisation. Pure functions on values; none of them fail.
#pragma once

#include <cstdint>
#include <numbers>

namespace hanim::codec {

// An SFRotation: rotation by `angle` radians about (x, y, z). The axis need not be unit length
// on input; functions below normalise it. VRML's default is 0 0 1 0.
struct AxisAngle {
  float x = 0.0f;
  float y = 0.0f;
  float z = 1.0f;
  float angle = 0.0f;
  bool operator==(const AxisAngle&) const = default;
};

// The three polar angles in radians of a rotation in canonical form: unit axis
// (sin(theta)cos(gamma), sin(theta)sin(gamma), cos(theta)) and angle in [0, pi].
struct PolarAngles {
  double theta = 0.0;  // acos(z), [0, pi]
  double gamma = 0.0;  // atan2(y, x), [0, 2*pi)
  double angle = 0.0;  // [0, pi]: the quaternion of the rotation has w >= 0
};

// One quantised rotation: each polar angle as round(angle / kPolarStep), on ONE 0..2*pi scale
// of 256 levels (so theta and angle use codes 0..128 only, gamma 0..255).
struct Polar8 {
  std::uint8_t theta = 0;
  std::uint8_t gamma = 0;
  std::uint8_t angle = 0;
  bool operator==(const Polar8&) const = default;
};

// The quantisation step, 2*pi/256 rad (1.40625 degrees); the error bound is half of it.
inline constexpr double kPolarStep = 2.0 * std::numbers::pi / 256.0;

// Canonical polar angles of `r`: the angle is wrapped into [-pi, pi] and a negative angle flips
// the axis, so the result has angle in [0, pi]. A zero-length or non-finite axis, or a
// non-finite angle, is the identity (theta = gamma = angle = 0).
PolarAngles polar_angles(const AxisAngle& r);

// polar_angles(r) rounded to the nearest code; gamma 2*pi wraps to code 0.
Polar8 quantize_polar(const AxisAngle& r);

// The rotation a Polar8 stands for: axis from (theta, gamma) = codes times kPolarStep, angle =
// code times kPolarStep. Every byte value is accepted (codes over 128 for theta or angle are
// not written by the encoder but still decode by the same formulas).
AxisAngle dequantize_polar(Polar8 q);

// Unit quaternion (x, y, z, w) of an axis/angle rotation, and back. from_quaternion normalises
// its input, returns an angle in [0, pi] (it flips the sign of q when w < 0), and the axis
// (0, 0, 1) when the rotation is the identity or q is zero or non-finite.
struct Quaternion {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;
};
Quaternion to_quaternion(const AxisAngle& r);
AxisAngle from_quaternion(const Quaternion& q);

}  // namespace hanim::codec
