#include "hanim/codec/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace hanim::codec {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::uint8_t code_of(double radians) {
  // Inputs are in [0, 2*pi]; 256 (gamma just below 2*pi) is the same direction as 0.
  const long code = std::lround(radians / kPolarStep);
  return static_cast<std::uint8_t>(std::clamp(code, 0L, 256L) & 0xFF);
}
}  // namespace

PolarAngles polar_angles(const AxisAngle& r) {
  double x = r.x, y = r.y, z = r.z;
  double angle = r.angle;
  const double norm = std::sqrt(x * x + y * y + z * z);
  if (!std::isfinite(norm) || !std::isfinite(angle) || norm < 1e-12) return {};
  x /= norm;
  y /= norm;
  z /= norm;
  angle = std::remainder(angle, kTwoPi);  // [-pi, pi]
  // Just past pi (float(pi) is 3.14159274) wraps to just above -pi; that is the same rotation,
  // but flipping the axis for a rounding error would make the codes jump, so keep it at pi.
  if (angle < -kPi + 1e-6) angle += kTwoPi;
  if (angle < 0.0) {
    angle = -angle;
    x = -x;
    y = -y;
    z = -z;
  }
  PolarAngles p;
  p.theta = std::acos(std::clamp(z, -1.0, 1.0));
  p.gamma = std::atan2(y, x);
  if (p.gamma < 0.0) p.gamma += kTwoPi;
  if (p.gamma >= kTwoPi) p.gamma = 0.0;
  p.angle = std::min(angle, kPi);
  return p;
}

Polar8 quantize_polar(const AxisAngle& r) {
  const PolarAngles p = polar_angles(r);
  return {code_of(p.theta), code_of(p.gamma), code_of(p.angle)};
}

namespace {
// sin and cos of every code: the decoder's hot path, so computed once, not per sample (the
// values are the same std::sin/std::cos results either way).
struct CodeTrig {
  double sin[256];
  double cos[256];
};
const CodeTrig& code_trig() {
  static const CodeTrig table = [] {
    CodeTrig t{};
    for (int i = 0; i < 256; ++i) {
      t.sin[i] = std::sin(i * kPolarStep);
      t.cos[i] = std::cos(i * kPolarStep);
    }
    return t;
  }();
  return table;
}
}  // namespace

AxisAngle dequantize_polar(Polar8 q) {
  const CodeTrig& t = code_trig();
  const double s = t.sin[q.theta];
  return {static_cast<float>(s * t.cos[q.gamma]), static_cast<float>(s * t.sin[q.gamma]),
          static_cast<float>(t.cos[q.theta]), static_cast<float>(q.angle * kPolarStep)};
}

Quaternion to_quaternion(const AxisAngle& r) {
  const double norm = std::sqrt(double(r.x) * r.x + double(r.y) * r.y + double(r.z) * r.z);
  if (!std::isfinite(norm) || !std::isfinite(r.angle) || norm < 1e-12) return {};
  const double half = 0.5 * r.angle;
  const double s = std::sin(half) / norm;
  return {r.x * s, r.y * s, r.z * s, std::cos(half)};
}

AxisAngle from_quaternion(const Quaternion& q) {
  double x = q.x, y = q.y, z = q.z, w = q.w;
  const double norm = std::sqrt(x * x + y * y + z * z + w * w);
  if (!std::isfinite(norm) || norm < 1e-12) return {};
  if (w < 0.0) {
    x = -x;
    y = -y;
    z = -z;
    w = -w;
  }
  const double v = std::sqrt(x * x + y * y + z * z);
  if (v < 1e-12 * norm) return {};
  // atan2 of the unnormalised parts keeps full precision near 0 and pi.
  const double angle = 2.0 * std::atan2(v, w);
  return {static_cast<float>(x / v), static_cast<float>(y / v), static_cast<float>(z / v),
          static_cast<float>(angle)};
}

}  // namespace hanim::codec
