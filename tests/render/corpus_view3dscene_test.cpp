// Agreement with an independent renderer: view3dscene (Castle Game Engine, Debian package
// view3dscene, run under xvfb-run) draws each corpus humanoid it can load at the world's own
// Viewpoint, 400x300, time 0; we draw the same; the silhouettes (pixels that differ from the
// picture's background colour) must overlap with intersection over union >= 0.9.
//
// view3dscene and xvfb-run are in scripts/deps.sh's normal set. Without them the tests are skipped
// (ctest reports them skipped), or fail with HANIM_REQUIRE_CORPUS=1 (CI) or
// HANIM_REQUIRE_VIEW3DSCENE=1; the corpus worlds likewise need the corpus. Each view3dscene run
// has a generous but bounded time limit (HANIM_VIEW3DSCENE_TIMEOUT seconds, default 180; a world
// takes 5-25 s on a loaded 2-core machine); running out of it is a failure, not a skip. Both
// pictures and the two masks are written to the test output directory (peer/NAME.*.png): white
// where both draw, red where only we do, green where only view3dscene does.
//
// What view3dscene 4.2.0 cannot show is a listed exclusion (kExclusions, with the reason found by
// running it here), checked so that the list cannot go stale:
// - the Beitler models (dilbert, brain, yt) stop at `LOD { level [...] }` (valid VRML97, a castle
//   limitation), and dork-extern's EXTERNPROTOs point at a dead URL, so view3dscene draws nothing
//   (we draw the unloaded instances as Transforms of their children, a deliberate fallback: the
//   spec leaves an unavailable EXTERNPROTO undrawable, so neither picture is "wrong" there). The
//   check runs view3dscene and fails when it starts drawing the world.
// - the LIG/EPFL worlds (SphereMan, joe, surprise) nest PROTO instances (Humanoid > Joint > ...
//   > Joint > Segment) 25-26 deep, and view3dscene's time roughly doubles with each level of such
//   nesting (measured here, on the loaded machine, with chains of the same Joint PROTO: 20 deep
//   13 s, 22 deep 35 s, 24 deep 223 s; a chain of 40 plain Transforms takes 3 s), so it does not
//   finish them within any CI bound (SphereMan not in 300 s). The check parses the world and
//   fails when its PROTO nesting is no longer that deep.
// - of the feature worlds in tests/render/data/: the two LOD ones (view3dscene 4.2.0 draws no
//   level of a LOD in its time-0 screenshot: nothing at all, checked), and no_viewpoint.wrl:
//   view3dscene frames a world without a Viewpoint, where the spec (clause 6.53) and we look
//   from the default Viewpoint at 0 0 10; checked both ways (it disagrees as it is and agrees
//   with `Viewpoint {}` inserted).
// Our own pictures of all of these but surprise are checked against goldens in
// corpus_render_test.cpp and grouping_gl_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <ostream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "corpus.hpp"
#include "peer_util.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

using test::border_colour;
using test::count;
using test::silhouette;

struct PeerCase {
  const char* name;
  const char* path;  // under the corpus's wrl/, or (sample) under samples/
  bool sample;
  bool data = false;  // under tests/render/data/ (worlds written for one feature each)
};

// The worlds both renderers draw, compared.
const PeerCase kCases[] = {
    {"figure", "figure.wrl", true},
    {"skinned", "skinned.wrl", true},  // the skin at rest: view3dscene draws it unskinned
    {"nancy", "nancy_h-anim.wrl", false},
    {"dork_proto", "dork-proto.wrl", false},
    {"openhrp", "openhrp_sample1.wrl", false},
    // ElevationGrid and Extrusion (their goldens: elevation_extrusion_gl_test.cpp).
    {"elevation_color_per_vertex", "elevation_color_per_vertex.wrl", true, true},
    {"elevation_crease_3", "elevation_crease_3.wrl", true, true},
    {"extrusion_cylinder", "extrusion_cylinder.wrl", true, true},
    {"extrusion_bent", "extrusion_bent.wrl", true, true},
    {"extrusion_torus", "extrusion_torus.wrl", true, true},
    {"extrusion_concave_caps", "extrusion_concave_caps.wrl", true, true},
    {"extrusion_collinear", "extrusion_collinear.wrl", true, true},
    {"elevation_texture", "elevation_texture.wrl", true, true},
    {"extrusion_texture", "extrusion_texture.wrl", true, true},
    // Fog, the lighting model's terms and TextureTransform (environment_gl_test.cpp). The
    // Background worlds are not here: their border is no single colour to tell a silhouette by.
    {"fog_linear", "fog_linear.wrl", true, true},
    {"fog_exponential", "fog_exponential.wrl", true, true},
    {"light_spot", "light_spot.wrl", true, true},
    {"light_point_attenuation", "light_point_attenuation.wrl", true, true},
    {"light_radius", "light_radius.wrl", true, true},
    {"light_ambient", "light_ambient.wrl", true, true},
    {"light_directional_scope", "light_directional_scope.wrl", true, true},
    {"headlight_off", "headlight_off.wrl", true, true},
    {"texture_transform", "texture_transform.wrl", true, true},
    // A corpus world with Extrusions of its own (and a Viewpoint).
    {"snoman", "../others/openvrml/models/snoman.wrl", false},
    // Billboards turned toward the viewer, Switch, Collision's proxy (their goldens:
    // grouping_gl_test.cpp).
    {"billboard_y", "billboard_y.wrl", true, true},
    {"billboard_screen", "billboard_screen.wrl", true, true},
    {"switch", "switch.wrl", true, true},
    {"collision_proxy", "collision_proxy.wrl", true, true},
};

// The corpus humanoids view3dscene 4.2.0 cannot show, and why (see the comment at the top).
// DrawIt: view3dscene draws nothing of it. FinishInTime: see kSlowNesting. DefaultViewpoint:
// the world has no Viewpoint, and view3dscene frames it where the spec (clause 6.53) and we
// look from the default Viewpoint; with `Viewpoint {}` inserted the two agree.
enum class Cannot { DrawIt, FinishInTime, DefaultViewpoint };
struct Exclusion {
  PeerCase world;
  Cannot what;
  const char* reason;
};
constexpr int kSlowNesting = 24;  // PROTO nesting from which view3dscene does not finish
const Exclusion kExclusions[] = {
    {{"dork_extern", "dork-extern.wrl", false},
     Cannot::DrawIt,
     "its EXTERNPROTOs point at an unreachable URL; view3dscene draws no instance of them"},
    {{"dilbert", "dilbert_005.wrl", false},
     Cannot::DrawIt,
     "view3dscene 4.2.0 stops at LOD { level [...] }"},
    {{"brain", "brain_005.wrl", false},
     Cannot::DrawIt,
     "view3dscene 4.2.0 stops at LOD { level [...] }"},
    {{"yt", "yt/yt_005.wrl", false},
     Cannot::DrawIt,
     "view3dscene 4.2.0 stops at LOD { level [...] }"},
    {{"sphereman", "SphereMan_1.1.wrl", false},
     Cannot::FinishInTime,
     "PROTO instances nested 25+ deep; view3dscene's time doubles with each level"},
    {{"joe", "joe_1.1.wrl", false},
     Cannot::FinishInTime,
     "PROTO instances nested 25+ deep; view3dscene's time doubles with each level"},
    {{"surprise", "surprise.wrl", false},
     Cannot::FinishInTime,
     "PROTO instances nested 25+ deep; view3dscene's time doubles with each level"},
    // The feature worlds of grouping_gl_test.cpp that view3dscene does not show as the spec has
    // them (found by running it here).
    {{"lod_distance_near", "lod_distance_near.wrl", true, true},
     Cannot::DrawIt,
     "view3dscene 4.2.0 draws no LOD level in its time-0 screenshot"},
    {{"lod_distance_far", "lod_distance_far.wrl", true, true},
     Cannot::DrawIt,
     "view3dscene 4.2.0 draws no LOD level in its time-0 screenshot"},
    {{"no_viewpoint", "no_viewpoint.wrl", true, true},
     Cannot::DefaultViewpoint,
     "no Viewpoint: view3dscene 4.2.0 frames the world instead of using the default Viewpoint"},
};

// Test names and failure messages show the case's name, not its bytes.
void PrintTo(const PeerCase& c, std::ostream* os) {
  *os << c.name;
}
void PrintTo(const Exclusion& e, std::ostream* os) {
  *os << e.world.name;
}

bool env_is(const char* name, const char* value) {
  const char* v = std::getenv(name);
  return v && std::string(v) == value;
}

bool have_command(const char* name) {
  return std::system(("command -v " + std::string(name) + " >/dev/null 2>&1").c_str()) == 0;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int timeout_seconds() {
  const char* v = std::getenv("HANIM_VIEW3DSCENE_TIMEOUT");
  const int t = v ? std::atoi(v) : 0;
  return t > 0 ? t : 180;
}

std::filesystem::path world_path(const PeerCase& c) {
  if (c.data) return std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" / c.path;
  return c.sample ? std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / c.path
                  : ::hanim::test::corpus_dir() / "wrl" / c.path;
}

// Skips (or, when required, fails) the test without view3dscene and xvfb-run.
#define HANIM_REQUIRE_VIEW3DSCENE_OR_SKIP()                                                      \
  do {                                                                                           \
    if (!have_command("view3dscene") || !have_command("xvfb-run") || !have_command("timeout")) { \
      if (env_is("HANIM_REQUIRE_VIEW3DSCENE", "1") || ::hanim::test::corpus_required())          \
        FAIL() << "view3dscene, xvfb-run or timeout not found, and HANIM_REQUIRE_CORPUS=1 or "   \
                  "HANIM_REQUIRE_VIEW3DSCENE=1 (scripts/deps.sh installs them)";                 \
      GTEST_SKIP() << "view3dscene or xvfb-run not installed (scripts/deps.sh installs them)";   \
    }                                                                                            \
  } while (0)

constexpr int kWidth = 400, kHeight = 300;

// view3dscene's picture of `world` at time 0 (written to dir/NAME.view3dscene.png, its output to
// .log beside it). Fails the calling test when view3dscene does not finish in the time limit or
// leaves no picture.
::testing::AssertionResult peer_picture(const std::filesystem::path& world, const char* name,
                                        Image& out) {
  const std::filesystem::path dir = test::output_dir() / "peer";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / (std::string(name) + ".view3dscene.png")).string();
  std::filesystem::remove(png);
  const int limit = timeout_seconds();
  // xvfb-run -a picks the first free display from -n on; parallel tests start their search at
  // different numbers so that two of them rarely race for the same display.
  const int display = 100 + static_cast<int>(::getpid() % 5000);
  std::ostringstream cmd;
  cmd << "timeout -k 5 " << limit << " xvfb-run -a -n " << display
      << " -s '-screen 0 1024x768x24' view3dscene " << quoted(world.string()) << " --geometry "
      << kWidth << "x" << kHeight << " --no-sound --screenshot 0 " << quoted(png) << " >"
      << quoted(png + ".log") << " 2>&1";
  const int rc = std::system(cmd.str().c_str());
  const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  if (status == 124 || status == 137)
    return ::testing::AssertionFailure()
           << "view3dscene did not finish " << name << " in " << limit
           << " s (HANIM_VIEW3DSCENE_TIMEOUT sets the limit); see " << png << ".log";
  const Status read = read_image_file(png, out);
  if (!read.ok())
    return ::testing::AssertionFailure()
           << "view3dscene exited " << status << " without a picture (" << format(read) << "); see "
           << png << ".log";
  if (out.width != kWidth || out.height != kHeight)
    return ::testing::AssertionFailure()
           << "view3dscene's picture is " << out.width << "x" << out.height;
  return ::testing::AssertionSuccess();
}

class View3dsceneAgreement : public ::testing::TestWithParam<PeerCase> {};

TEST_P(View3dsceneAgreement, SilhouettesOverlap) {
  const PeerCase& c = GetParam();
  if (!c.sample) HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_VIEW3DSCENE_OR_SKIP();
  HANIM_REQUIRE_GL();
  const std::filesystem::path world = world_path(c);
  ASSERT_TRUE(std::filesystem::exists(world)) << world;
  constexpr int w = kWidth, h = kHeight;
  const std::filesystem::path dir = test::output_dir() / "peer";
  Image theirs;
  ASSERT_TRUE(peer_picture(world, c.name, theirs));
  const std::vector<bool> peer_fg = silhouette(theirs, border_colour(theirs));

  // Ours: the world as the file has it (rest pose: no TimeSensor runs at time 0), its own
  // Viewpoint.
  auto t = test::world_from_file(world);
  const Image ours = test::render(t->world, w, h);
  const std::vector<bool> our_fg = silhouette(ours, border_colour(ours));

  const test::Overlap o = test::overlap(our_fg, peer_fg, w, h);
  const std::size_t both = o.both, either = o.either, only_ours = o.only_ours,
                    only_theirs = o.only_theirs;
  // Kept for a person to look at; a write that fails is said, not fatal.
  EXPECT_TRUE(write_png(ours, (dir / (std::string(c.name) + ".ours.png")).string()).ok());
  EXPECT_TRUE(write_png(o.picture, (dir / (std::string(c.name) + ".overlap.png")).string()).ok());
  ASSERT_GT(either, 0u) << "neither renderer drew anything";
  const double iou = o.iou();
  std::printf("[ peer   ] %s: IoU %.4f (%zu pixels both, %zu only ours, %zu only view3dscene)\n",
              c.name, iou, both, only_ours, only_theirs);
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.9) << c.name << ": " << only_ours << " pixels only we draw, " << only_theirs
                      << " only view3dscene draws; see " << dir.string() << "/" << c.name
                      << ".overlap.png";
}

// The deepest nesting of PROTO instances (an instance inside a field value of another, at any
// depth of ordinary nodes between them) under `n`; memoised per node (USE shares subtrees).
int proto_nesting(const vrml::Node* n, std::map<const vrml::Node*, int>& memo) {
  if (!n) return 0;
  if (auto it = memo.find(n); it != memo.end()) return it->second;
  memo[n] = 0;  // a cycle (a Script's USE of itself) adds nothing
  int below = 0;
  for (const auto& f : n->fields) {
    if (const auto* one = std::get_if<vrml::Node*>(&f.value))
      below = std::max(below, proto_nesting(*one, memo));
    if (const auto* many = std::get_if<std::vector<vrml::Node*>>(&f.value))
      for (const vrml::Node* m : *many) below = std::max(below, proto_nesting(m, memo));
  }
  const bool instance =
      n->type->kind == vrml::NodeKind::Proto || n->type->kind == vrml::NodeKind::ExternProto;
  return memo[n] = below + (instance ? 1 : 0);
}

// Each exclusion still holds: view3dscene still draws nothing of the world (while we do), or the
// world still nests PROTO instances as deep as view3dscene cannot finish. A failure means the
// table is stale: compare the world instead.
class View3dsceneExclusion : public ::testing::TestWithParam<Exclusion> {};

TEST_P(View3dsceneExclusion, StillHolds) {
  const Exclusion& e = GetParam();
  if (!e.world.sample) HANIM_REQUIRE_CORPUS_OR_SKIP();
  const std::filesystem::path world = world_path(e.world);
  ASSERT_TRUE(std::filesystem::exists(world)) << world;
  std::printf("[ peer   ] %s excluded: %s\n", e.world.name, e.reason);
  RecordProperty("excluded", e.reason);
  if (e.what == Cannot::FinishInTime) {
    vrml::ParseResult parsed = vrml::parse_file(world.string());
    std::map<const vrml::Node*, int> memo;
    int deepest = 0;
    for (const vrml::Node* root : parsed.scene->roots())
      deepest = std::max(deepest, proto_nesting(root, memo));
    std::printf("[ peer   ] %s nests PROTO instances %d deep\n", e.world.name, deepest);
    EXPECT_GE(deepest, kSlowNesting)
        << e.world.name << " nests PROTO instances only " << deepest
        << " deep now: run view3dscene on it and compare it instead of excluding it";
    return;
  }
  HANIM_REQUIRE_VIEW3DSCENE_OR_SKIP();
  HANIM_REQUIRE_GL();
  Image theirs;
  ASSERT_TRUE(peer_picture(world, e.world.name, theirs));
  if (e.what == Cannot::DefaultViewpoint) {
    // Ours of the world as it is against view3dscene's of it with `Viewpoint {}` after the
    // header: they agree; against view3dscene's of the world itself they do not.
    auto t = test::world_from_file(world);
    ASSERT_FALSE(t->world.viewpoint.present);
    const std::vector<bool> ours = silhouette(test::render(t->world, kWidth, kHeight));
    std::ifstream in(world);
    std::string header, rest;
    std::getline(in, header);
    rest.assign(std::istreambuf_iterator<char>(in), {});
    const std::filesystem::path with =
        test::output_dir() / "peer" / (std::string(e.world.name) + "_with_viewpoint.wrl");
    std::ofstream(with) << header << "\nViewpoint {}\n" << rest;
    Image theirs_with;
    const std::string name = std::string(e.world.name) + "_with_viewpoint";
    ASSERT_TRUE(peer_picture(with, name.c_str(), theirs_with));
    const double as_is = test::overlap(ours, silhouette(theirs), kWidth, kHeight).iou();
    const double inserted = test::overlap(ours, silhouette(theirs_with), kWidth, kHeight).iou();
    std::printf("[ peer   ] %s: IoU %.4f as it is, %.4f with Viewpoint {}\n", e.world.name, as_is,
                inserted);
    EXPECT_LT(as_is, 0.5) << "view3dscene now uses the default Viewpoint: move " << e.world.name
                          << " to kCases";
    EXPECT_GE(inserted, 0.9);
    return;
  }
  const std::size_t peer_count = count(silhouette(theirs, border_colour(theirs)));
  EXPECT_EQ(peer_count, 0u) << "view3dscene now draws " << e.world.name << " (" << peer_count
                            << " pixels): move it from kExclusions ('" << e.reason
                            << "') to kCases";
  auto t = test::world_from_file(world);
  const Image ours = test::render(t->world, kWidth, kHeight);
  EXPECT_GT(count(silhouette(ours, border_colour(ours))), 1000u) << "we draw nothing either";
}

// Text: view3dscene draws glyphs from its own font textures, blurred, with an em 20/19 of ours
// and a texel higher, so silhouettes of strokes a few pixels thick do not overlap (IoU 0.26-0.47
// with outlines, 0.44-0.64 with our texture font, on these worlds; kCases has no Text; see
// docs/PERFORMANCE.md). What must agree
// is where the text is: the silhouettes' boxes, each edge within 8% of the box's width (X) or
// 12% of its height (Y), and 3 pixels of blur, which a justification or a baseline off by a
// line's width or height fails. Vertical, right-to-left
// and bottom-to-top text, length and maxExtent are not compared: view3dscene 4.2.0 ignores them.
struct Box {
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
};
Box box_of(const std::vector<bool>& mask, int w) {
  Box b;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) {
      const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
      b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y),
      b.y1 = std::max(b.y1, y);
    }
  return b;
}

class View3dsceneTextPlacement : public ::testing::TestWithParam<const char*> {};

TEST_P(View3dsceneTextPlacement, BoxesAgree) {
  HANIM_REQUIRE_VIEW3DSCENE_OR_SKIP();
  HANIM_REQUIRE_GL();
  const std::string name = GetParam();
  const std::filesystem::path world =
      std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" / (name + ".wrl");
  Image theirs;
  ASSERT_TRUE(peer_picture(world, name.c_str(), theirs));
  // Both ways of drawing Text (outlines, the texture font) lay it out alike.
  for (const TextRendering way : {TextRendering::Outline, TextRendering::Texture}) {
    const char* how = way == TextRendering::Outline ? "outline" : "texture";
    WorldOptions options;
    options.text_rendering = way;
    auto t = test::world_from_file(world, options);
    const Image ours = test::render(t->world, kWidth, kHeight);
    const Box a = box_of(silhouette(ours, border_colour(ours)), kWidth);
    const Box b = box_of(silhouette(theirs, border_colour(theirs)), kWidth);
    ASSERT_GE(a.x1, 0) << "we draw nothing (" << how << ")";
    ASSERT_GE(b.x1, 0) << "view3dscene draws nothing";
    std::printf("[ peer   ] %s (%s): box x %d..%d y %d..%d, view3dscene x %d..%d y %d..%d\n",
                name.c_str(), how, a.x0, a.x1, a.y0, a.y1, b.x0, b.x1, b.y0, b.y1);
    const int dx = 3 + (std::max(a.x1 - a.x0, b.x1 - b.x0) * 8) / 100;
    const int dy = 3 + (std::max(a.y1 - a.y0, b.y1 - b.y0) * 12) / 100;
    EXPECT_LE(std::abs(a.x0 - b.x0), dx) << "left edges (" << how << ")";
    EXPECT_LE(std::abs(a.x1 - b.x1), dx) << "right edges (" << how << ")";
    EXPECT_LE(std::abs(a.y0 - b.y0), dy) << "top edges (" << how << ")";
    EXPECT_LE(std::abs(a.y1 - b.y1), dy) << "bottom edges (" << how << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(Text, View3dsceneTextPlacement,
                         ::testing::Values("text_plain", "text_sans_bold", "text_typewriter_italic",
                                           "text_texture", "text_peer_middle", "text_peer_end"));

INSTANTIATE_TEST_SUITE_P(Corpus, View3dsceneExclusion, ::testing::ValuesIn(kExclusions),
                         [](const ::testing::TestParamInfo<Exclusion>& i) {
                           return std::string(i.param.world.name);
                         });

INSTANTIATE_TEST_SUITE_P(Corpus, View3dsceneAgreement, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<PeerCase>& i) {
                           return std::string(i.param.name);
                         });

}  // namespace
}  // namespace hanim::render
