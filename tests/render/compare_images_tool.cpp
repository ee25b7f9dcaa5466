// hanim_render_compare A.png B.png [MAX_MEAN MAX_FRACTION THRESHOLD]: exit 0 when the two images
// are alike within the tolerances (defaults 1.5, 0.004, 48), 1 when not, 2 on bad usage or an
// unreadable file. For the shell tests of hanim-view (window against headless).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hanim/render/image.hpp"

int main(int argc, char** argv) {
  using namespace hanim::render;
  if (argc != 3 && argc != 6) {
    std::fputs("usage: hanim_render_compare A.png B.png [MAX_MEAN MAX_FRACTION THRESHOLD]\n",
               stderr);
    return 2;
  }
  const double max_mean = argc == 6 ? std::atof(argv[3]) : 1.5;
  const double max_fraction = argc == 6 ? std::atof(argv[4]) : 0.004;
  const int threshold = argc == 6 ? std::atoi(argv[5]) : 48;
  Image a, b;
  for (auto [path, img] : {std::pair{argv[1], &a}, {argv[2], &b}})
    if (Status s = read_image_file(path, *img); !s) {
      std::fprintf(stderr, "%s\n", format(s).c_str());
      return 2;
    }
  const ImageDifference d = compare_images(a, b, threshold);
  std::printf("%dx%d vs %dx%d: mean %.3f, %.4f%% over %d, largest %d\n", a.width, a.height, b.width,
              b.height, d.mean_abs, d.fraction_over * 100, threshold, d.max_abs);
  return d.same_size && d.mean_abs <= max_mean && d.fraction_over <= max_fraction ? 0 : 1;
}
