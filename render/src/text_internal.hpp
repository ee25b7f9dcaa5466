// Shared by text.cpp and text_outline.cpp: glyph contours to triangles.
#pragma once

#include <cstdint>
#include <vector>

#include "hanim/vrml/types.hpp"

namespace hanim::render::text_detail {

struct P2 {
  double x = 0, y = 0;
};

struct OutlineMesh {
  std::vector<vrml::Vec2f> points;
  std::vector<std::uint32_t> indices;  // counterclockwise triangles
  double area = 0;                     // outer contours' areas less their holes'
};

// Fills closed contours (polylines; the last point need not repeat the first) as a glyph's
// outline is filled: the contours wound like the largest one are outer, the others holes of the
// smallest outer that holds them (a hole inside no outer is filled too, as nonzero winding
// would). Each outer and its holes become one polygon (each hole bridged to a vertex it sees,
// Eberly's method), ear-clipped. Overlapping outers are each filled (drawn twice, unseen).
OutlineMesh triangulate_contours(std::vector<std::vector<P2>> contours);

}  // namespace hanim::render::text_detail
