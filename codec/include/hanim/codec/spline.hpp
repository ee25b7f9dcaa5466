// The interpolating curve the decoder rebuilds non-node frames with: a cubic spline through the
// nodes whose first derivative is 0 at the first and the last node ("clamped" with zero end
// slopes), as the paper specifies per block. Exposed so tests and tools can evaluate it.
#pragma once

#include <span>
#include <vector>

#include "hanim/codec/errors.hpp"

namespace hanim::codec {

class ClampedSpline {
 public:
  // Fits the spline through (t[k], y[k]). Needs t.size() == y.size() >= 1, every value finite
  // and t strictly increasing; otherwise InvalidArgument. One node gives a constant, two give the
  // cubic with zero slope at both ends. Copies the inputs; O(n) time.
  static Result<ClampedSpline> fit(std::span<const double> t, std::span<const double> y);

  // The spline at x, and its first derivative. Outside [t.front(), t.back()] the curve is
  // continued as the constant end value (slope 0), matching the zero end slopes.
  double value(double x) const;
  double slope(double x) const;

 private:
  ClampedSpline() = default;
  std::vector<double> t_, y_, m_;  // m_: second derivatives at the nodes
};

}  // namespace hanim::codec
