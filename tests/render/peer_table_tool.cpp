// hanim_render_peer_table: the silhouette agreement with view3dscene over a list of worlds whose
// view3dscene pictures are already made (scripts/peer_table.sh makes them and runs this), for
// docs/PERFORMANCE.md. Not a test (ctest does not run it): a gtest binary only to share the
// render tests' helpers (render_test_util.hpp: the OSMesa renderer; peer_util.hpp: silhouettes).
//
// Environment: HANIM_PEER_INDEX, a file of lines "WORLD TEXT PNG NOTE" (WORLD: the world's own
// path, for its directory; TEXT: the file view3dscene read, the world with `Viewpoint {}` after
// its header where it has none, decompressed; PNG: view3dscene's picture, missing if it made
// none; NOTE: one word, e.g. "inserted"). Where the world has no Background, ours is drawn with
// a dark grey one, as view3dscene clears to (see below). HANIM_PEER_ROOT, the directory files may
// be read under (Inline, textures); HANIM_PEER_OUT, where our pictures and the overlaps go.
// HANIM_PEER_TEXT, "outline" or "texture": how ours draws Text (WorldOptions::text_rendering;
// unset: its default). Prints one Markdown table row per world.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "peer_util.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

TEST(PeerTable, Worlds) {
  const std::string index = env("HANIM_PEER_INDEX"), root = env("HANIM_PEER_ROOT"),
                    out_dir = env("HANIM_PEER_OUT");
  if (index.empty() || root.empty() || out_dir.empty())
    GTEST_SKIP() << "set HANIM_PEER_INDEX, HANIM_PEER_ROOT and HANIM_PEER_OUT";
  HANIM_REQUIRE_GL();
  std::filesystem::create_directories(out_dir);
  std::ifstream in(index);
  ASSERT_TRUE(in) << index;
  std::string line;
  std::printf("| world | IoU | pixels both / only ours / only view3dscene | notes |\n");
  std::printf("|---|---|---|---|\n");
  while (std::getline(in, line)) {
    // Four tab-separated fields (scripts/peer_table.sh): a path may hold spaces.
    std::istringstream fields(line);
    std::string world, text_path, png, note;
    if (!std::getline(fields, world, '\t') || !std::getline(fields, text_path, '\t') ||
        !std::getline(fields, png, '\t') || !std::getline(fields, note))
      continue;
    const std::string rel = std::filesystem::relative(world, root).string();
    std::string name = rel;
    for (char& ch : name)
      if (ch == '/') ch = '_';
    Image theirs;
    if (!read_image_file(png, theirs).ok()) {
      std::printf("| %s | - | - | view3dscene made no picture (%s) |\n", rel.c_str(), note.c_str());
      continue;
    }
    std::ifstream t(text_path, std::ios::binary);
    std::stringstream buffer;
    buffer << t.rdbuf();
    std::string text = buffer.str();
    // Without a Background both clear to a colour of their own: view3dscene to dark grey, we to
    // the spec's black, on which faces the headlight does not reach (black in both) would not
    // count. Ours gets a dark grey Background too (after the header line).
    std::string notes = note;
    if (text.find("Background") == std::string::npos) {
      const std::size_t eol = text.find('\n');
      text.insert(eol == std::string::npos ? text.size() : eol + 1,
                  "Background { skyColor 0.1 0.1 0.1 }\n");
      notes += ", grey Background";
    }
    vrml::ParseOptions po;
    po.resolver = vrml::FileResolver({root});
    WorldOptions wo;
    wo.resolver = vrml::FileResolver({root});
    if (env("HANIM_PEER_TEXT") == "outline") wo.text_rendering = TextRendering::Outline;
    if (env("HANIM_PEER_TEXT") == "texture") wo.text_rendering = TextRendering::Texture;
    test::TestWorld tw;
    tw.parsed = vrml::parse_string(text, world, po);
    const Status built = build_world(*tw.parsed.scene, wo, tw.world);
    if (!tw.parsed.ok()) notes += "; parse errors";
    if (!built.ok()) notes += "; " + format(built);
    std::size_t warnings = tw.world.warnings.size();
    if (warnings)
      notes += "; " + std::to_string(warnings) + " warning(s): " + tw.world.warnings[0].message;
    const Image ours = test::render(tw.world, theirs.width, theirs.height);
    const test::Overlap o =
        test::overlap(test::silhouette(ours), test::silhouette(theirs), ours.width, ours.height);
    EXPECT_TRUE(write_png(ours, out_dir + "/" + name + ".ours.png").ok());
    EXPECT_TRUE(write_png(o.picture, out_dir + "/" + name + ".overlap.png").ok());
    std::string iou = o.either ? std::to_string(o.iou()).substr(0, 6) : "both empty";
    std::printf("| %s | %s | %zu / %zu / %zu | %s |\n", rel.c_str(), iou.c_str(), o.both,
                o.only_ours, o.only_theirs, notes.c_str());
    std::fflush(stdout);
  }
}

}  // namespace
}  // namespace hanim::render
