// hanim_render_iou OURS.png THEIRS.png [OVERLAP.png]: the silhouette agreement of two pictures of
// the same size (peer_util.hpp: background = each picture's border colour), printed as
// "IOU BOTH ONLY_OURS ONLY_THEIRS". Not a test: scripts/time_table.sh runs it on hanim-view's and
// view3dscene's frames. Exit 0, or 2 for usage, unreadable files or pictures of other sizes.
#include <cstdio>

#include "peer_util.hpp"

int main(int argc, char** argv) {
  using namespace hanim::render;
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: hanim_render_iou OURS.png THEIRS.png [OVERLAP.png]\n");
    return 2;
  }
  Image ours, theirs;
  for (auto [path, img] : {std::pair{argv[1], &ours}, {argv[2], &theirs}})
    if (const Status s = read_image_file(path, *img); !s) {
      std::fprintf(stderr, "hanim_render_iou: %s\n", format(s).c_str());
      return 2;
    }
  if (ours.width != theirs.width || ours.height != theirs.height) {
    std::fprintf(stderr, "hanim_render_iou: %dx%d and %dx%d\n", ours.width, ours.height,
                 theirs.width, theirs.height);
    return 2;
  }
  const test::Overlap o =
      test::overlap(test::silhouette(ours), test::silhouette(theirs), ours.width, ours.height);
  if (argc == 4) (void)write_png(o.picture, argv[3]);
  std::printf("%.4f %zu %zu %zu\n", o.iou(), o.both, o.only_ours, o.only_theirs);
  return 0;
}
