// hanim_render_compare A.png B.png [MAX_MEAN MAX_FRACTION THRESHOLD [DX DY]]: exit 0 when the
// two images are alike within the tolerances (defaults 1.5, 0.004, 48), 1 when not, 2 on bad
// usage or an unreadable file. With DX DY, B is compared with A moved by (DX, DY) pixels (right,
// down), over the part both cover: a pan in the window must move the picture by the drag.
// For the shell tests of hanim-view (window against headless).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "hanim/render/image.hpp"

int main(int argc, char** argv) {
  using namespace hanim::render;
  if (argc != 3 && argc != 6 && argc != 8) {
    std::fputs(
        "usage: hanim_render_compare A.png B.png [MAX_MEAN MAX_FRACTION THRESHOLD [DX DY]]\n",
        stderr);
    return 2;
  }
  const double max_mean = argc >= 6 ? std::atof(argv[3]) : 1.5;
  const double max_fraction = argc >= 6 ? std::atof(argv[4]) : 0.004;
  const int threshold = argc >= 6 ? std::atoi(argv[5]) : 48;
  const int dx = argc == 8 ? std::atoi(argv[6]) : 0, dy = argc == 8 ? std::atoi(argv[7]) : 0;
  Image a, b;
  for (auto [path, img] : {std::pair{argv[1], &a}, {argv[2], &b}})
    if (Status s = read_image_file(path, *img); !s) {
      std::fprintf(stderr, "%s\n", format(s).c_str());
      return 2;
    }
  if (dx || dy) {
    // The overlap: A's pixel (x, y) lands on B's (x + dx, y + dy).
    const int w = std::min(a.width, b.width) - std::abs(dx);
    const int h = std::min(a.height, b.height) - std::abs(dy);
    if (w < 1 || h < 1) {
      std::fputs("hanim_render_compare: the shift leaves nothing to compare\n", stderr);
      return 2;
    }
    Image ca(w, h), cb(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int ax = x + std::max(0, -dx), ay = y + std::max(0, -dy);
        std::memcpy(ca.pixel(x, y), a.pixel(ax, ay), 4);
        std::memcpy(cb.pixel(x, y), b.pixel(ax + dx, ay + dy), 4);
      }
    a = std::move(ca);
    b = std::move(cb);
  }
  const ImageDifference d = compare_images(a, b, threshold);
  std::printf("%dx%d vs %dx%d: mean %.3f, %.4f%% over %d, largest %d\n", a.width, a.height, b.width,
              b.height, d.mean_abs, d.fraction_over * 100, threshold, d.max_abs);
  return d.same_size && d.mean_abs <= max_mean && d.fraction_over <= max_fraction ? 0 : 1;
}
