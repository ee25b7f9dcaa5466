#include "hanim/render/bounds.hpp"

#include <algorithm>
#include <cmath>

namespace hanim::render {

void Bounds::merge(const Bounds& b) {
  if (b.empty()) return;
  add(b.min);
  add(b.max);
}

Bounds transform_bounds(const Bounds& b, const Mat4& m) {
  Bounds out;
  if (b.empty()) return out;
  for (int i = 0; i < 8; ++i)
    out.add(transform_point(
        m, {i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z}));
  return out;
}

}  // namespace hanim::render
