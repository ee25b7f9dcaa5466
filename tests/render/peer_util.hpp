// Silhouette comparison with another renderer's picture (view3dscene's): the background is the
// border's most common colour, the silhouette every pixel that differs from it, and agreement the
// silhouettes' intersection over union. Shared by corpus_view3dscene_test.cpp and
// peer_table_tool.cpp (the corpus/others table in docs/PERFORMANCE.md).
#pragma once

#include <array>
#include <cstdlib>
#include <map>
#include <vector>

#include "hanim/render/image.hpp"

namespace hanim::render::test {

// The most common colour on the picture's border: the background (nothing in these worlds
// covers most of the border).
inline std::array<int, 3> border_colour(const Image& img) {
  std::map<std::array<int, 3>, int> count;
  auto add = [&](int x, int y) {
    const std::uint8_t* p = img.pixel(x, y);
    ++count[{p[0], p[1], p[2]}];
  };
  for (int x = 0; x < img.width; ++x) add(x, 0), add(x, img.height - 1);
  for (int y = 0; y < img.height; ++y) add(0, y), add(img.width - 1, y);
  std::array<int, 3> best{};
  int n = -1;
  for (const auto& [c, k] : count)
    if (k > n) best = c, n = k;
  return best;
}

// Foreground: a channel differs from the background by more than 1 (the background colour
// itself may round differently in the two renderers; lit geometry rarely comes that close).
inline std::vector<bool> silhouette(const Image& img, std::array<int, 3> background) {
  std::vector<bool> fg(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs |= std::abs(int(p[c]) - background[c]) > 1;
      fg[static_cast<std::size_t>(y) * img.width + x] = differs;
    }
  return fg;
}

inline std::vector<bool> silhouette(const Image& img) {
  return silhouette(img, border_colour(img));
}

inline std::size_t count(const std::vector<bool>& mask) {
  std::size_t n = 0;
  for (bool b : mask) n += b;
  return n;
}

struct Overlap {
  std::size_t both = 0, either = 0, only_ours = 0, only_theirs = 0;
  Image picture;  // white where both draw, red only ours, green only theirs
  // Intersection over union; 1 when neither draws anything.
  double iou() const { return either ? double(both) / double(either) : 1.0; }
};

// The two silhouettes of the same size compared.
inline Overlap overlap(const std::vector<bool>& ours, const std::vector<bool>& theirs, int width,
                       int height) {
  Overlap o;
  o.picture = Image(width, height);
  for (std::size_t i = 0; i < ours.size() && i < theirs.size(); ++i) {
    o.both += ours[i] && theirs[i];
    o.either += ours[i] || theirs[i];
    o.only_ours += ours[i] && !theirs[i];
    o.only_theirs += !ours[i] && theirs[i];
    std::uint8_t* p = o.picture.rgba.data() + i * 4;
    p[0] = ours[i] ? 255 : 0;
    p[1] = theirs[i] ? 255 : 0;
    p[2] = ours[i] && theirs[i] ? 255 : 0;
    p[3] = 255;
  }
  return o;
}

}  // namespace hanim::render::test
