#include "hanim/codec/spline.hpp"

#include <cmath>

#include "interp.hpp"

namespace hanim::codec {

namespace detail {

// Rows of the system h[r-1] m[r-1] + 2 (h[r-1] + h[r]) m[r] + h[r] m[r+1] = 6 (s[r] - s[r-1]),
// with s the slopes of the chords; the end rows use slope 0 outside the nodes, which is what
// makes the first derivative vanish at both ends.
void ClampedSystem::factor(std::span<const double> t) {
  const std::size_t n = t.size();
  h_.assign(n - 1, 0.0);
  inv_h_.assign(n - 1, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h_[i] = t[i + 1] - t[i];
    inv_h_[i] = 1.0 / h_[i];
  }
  sub_.assign(n, 0.0);
  cp_.assign(n, 0.0);
  inv_.assign(n, 0.0);
  for (std::size_t r = 0; r < n; ++r) {
    const double left = r > 0 ? h_[r - 1] : 0.0;
    const double right = r + 1 < n ? h_[r] : 0.0;
    const double diag = 2.0 * (left + right);
    sub_[r] = left;
    const double denom = diag - (r > 0 ? left * cp_[r - 1] : 0.0);
    inv_[r] = 1.0 / denom;
    cp_[r] = right * inv_[r];
  }
}

void ClampedSystem::solve(const double* y, double* m) const {
  const std::size_t n = size();
  double prev_slope = 0.0;  // the zero end slope before the first node
  double prev = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    const double slope = r + 1 < n ? (y[r + 1] - y[r]) * inv_h_[r] : 0.0;
    const double rhs = 6.0 * (slope - prev_slope);
    prev = (rhs - sub_[r] * prev) * inv_[r];
    m[r] = prev;
    prev_slope = slope;
  }
  for (std::size_t r = n - 1; r-- > 0;) m[r] -= cp_[r] * m[r + 1];
}

void FramePlan::build(std::span<const std::uint16_t> nodes, std::size_t frames, bool cubic) {
  nodes_ = nodes.size();
  cubic_ = cubic && nodes_ >= 2;
  frames_.assign(frames, Frame{});
  if (nodes_ >= 2) {
    std::vector<double> t(nodes.begin(), nodes.end());
    if (cubic_) system_.factor(t);
  }
  std::size_t seg = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    Frame& fr = frames_[f];
    while (seg + 2 < nodes_ && nodes[seg + 1] <= f) ++seg;
    fr.seg = static_cast<std::uint32_t>(seg);
    if (nodes_ < 2) {
      fr.node = f == 0 ? 0 : -1;
      continue;  // a = 1: every frame is the single node's value
    }
    if (nodes[seg] == f) fr.node = static_cast<int>(seg);
    if (nodes[seg + 1] == f) {  // only the last node: the others start their own segment
      fr.node = static_cast<int>(seg + 1);
      fr.seg = static_cast<std::uint32_t>(seg + 1);
    }
    const double h = double(nodes[seg + 1]) - double(nodes[seg]);
    const double u = double(nodes[seg + 1]) - double(f);
    const double v = double(f) - double(nodes[seg]);
    fr.a = u / h;
    fr.b = v / h;
    if (cubic_) {
      fr.c = (u * u * u - h * h * u) / (6.0 * h);
      fr.d = (v * v * v - h * h * v) / (6.0 * h);
    }
  }
}

void FramePlan::evaluate(const double* y, double* scratch, float* out, std::size_t stride,
                         std::size_t count) const {
  if (cubic_) system_.solve(y, scratch);
  for (std::size_t f = 0; f < count; ++f) {
    const Frame& fr = frames_[f];
    double v;
    if (fr.node >= 0) {
      v = y[fr.node];
    } else if (nodes_ < 2) {
      v = y[0];
    } else {
      const std::size_t i = fr.seg;
      v = fr.a * y[i] + fr.b * y[i + 1];
      if (cubic_) v += fr.c * scratch[i] + fr.d * scratch[i + 1];
    }
    out[f * stride] = static_cast<float>(v);
  }
}

}  // namespace detail

Result<ClampedSpline> ClampedSpline::fit(std::span<const double> t, std::span<const double> y) {
  if (t.empty() || t.size() != y.size()) return ErrorCode::InvalidArgument;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i])) return ErrorCode::InvalidArgument;
    if (i > 0 && !(t[i] > t[i - 1])) return ErrorCode::InvalidArgument;
  }
  ClampedSpline s;
  s.t_.assign(t.begin(), t.end());
  s.y_.assign(y.begin(), y.end());
  s.m_.assign(t.size(), 0.0);
  if (t.size() >= 2) {
    detail::ClampedSystem system;
    system.factor(s.t_);
    system.solve(s.y_.data(), s.m_.data());
  }
  return s;
}

namespace {
// The interval [t[i], t[i+1]] holding x (x already inside [t.front(), t.back()]).
std::size_t segment(const std::vector<double>& t, double x) {
  std::size_t lo = 0, hi = t.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (t[mid] <= x ? lo : hi) = mid;
  }
  return lo;
}
}  // namespace

double ClampedSpline::value(double x) const {
  if (t_.size() == 1 || x <= t_.front()) return y_.front();
  if (x >= t_.back()) return y_.back();
  const std::size_t i = segment(t_, x);
  const double h = t_[i + 1] - t_[i];
  const double u = t_[i + 1] - x;
  const double v = x - t_[i];
  return (y_[i] * u + y_[i + 1] * v) / h + m_[i] * (u * u * u - h * h * u) / (6.0 * h) +
         m_[i + 1] * (v * v * v - h * h * v) / (6.0 * h);
}

double ClampedSpline::slope(double x) const {
  if (t_.size() == 1 || x < t_.front() || x > t_.back()) return 0.0;
  const std::size_t i = x >= t_.back() ? t_.size() - 2 : segment(t_, x);
  const double h = t_[i + 1] - t_[i];
  const double u = t_[i + 1] - x;
  const double v = x - t_[i];
  return (y_[i + 1] - y_[i]) / h + m_[i] * (h * h - 3.0 * u * u) / (6.0 * h) +
         m_[i + 1] * (3.0 * v * v - h * h) / (6.0 * h);
}

}  // namespace hanim::codec
