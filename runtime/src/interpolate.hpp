// The runtime's interpolators and the TimeSensor's fraction (private to runtime/).
#pragma once

#include "hanim/runtime/runtime.hpp"

namespace hanim::runtime {

// fraction_changed at `now` of a TimeSensor started at `start` with cycle `ci` (clause 6.50):
// 0 at startTime, in (0, 1] after it, 1 at the end of every cycle.
double cycle_fraction(double now, double start, double ci);

// value_changed of interpolator `s` (its key and keyValue) for `fraction` (the clauses of the six
// interpolators: piecewise linear, colours in HSV; before the first key the first value, after the
// last the last; at a repeated key the value after it; orientations and normals along the shortest
// arc). False when the node has no key (nothing is sent).
bool interpolate(const Runtime::NodeState& s, float fraction, vrml::Value& out);

// Whether interpolator `s`'s keyValue does not fit its key: one value per key (Coordinate- and
// NormalInterpolator: the same number per key). Either empty is not a misfit (nothing is sent).
bool key_values_misfit(const Runtime::NodeState& s, std::size_t& keys, std::size_t& values);

}  // namespace hanim::runtime
