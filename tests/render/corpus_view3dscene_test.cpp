// Agreement with an independent renderer: view3dscene (Castle Game Engine, Debian package
// view3dscene, run under xvfb-run) draws each corpus humanoid it can load at the world's own
// Viewpoint, 400x300, time 0; we draw the same; the silhouettes (pixels that differ from the
// picture's background colour) must overlap with intersection over union >= 0.9.
//
// Skipped when view3dscene or xvfb-run is missing (CI does not install them), unless
// HANIM_REQUIRE_VIEW3DSCENE=1; skipped without the corpus unless HANIM_REQUIRE_CORPUS=1.
// view3dscene is slow on PROTO-heavy worlds, so each run has a time limit
// (HANIM_VIEW3DSCENE_TIMEOUT seconds, default 20); a world it does not finish in time is skipped
// with the reason. Both pictures and the two masks are written to the test output directory
// (peer/NAME.*.png): white where both draw, red where only we do, green where only view3dscene
// does.
//
// What view3dscene 4.2.0 cannot show, found by running it here (the reasons are in the table):
// the Beitler models stop at `LOD { level [...] }` (valid VRML97, a castle limitation); it draws
// nothing for dork-extern, whose EXTERNPROTOs point at a dead URL (we draw the unloaded
// instances as Transforms of their children, a deliberate fallback: the spec leaves an
// unavailable EXTERNPROTO undrawable, so neither picture is "wrong" there); and it needs more
// than 150 s for the LIG/EPFL worlds (SphereMan, joe, surprise).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <ostream>
#include <sstream>

#include <sys/wait.h>

#include "corpus.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

struct PeerCase {
  const char* name;
  const char* path;  // under the corpus's wrl/, or (sample) under samples/
  bool sample;
  // Non-empty: view3dscene is known to draw nothing here, for this reason; the case is skipped
  // when it indeed draws nothing, and fails when it starts drawing (then the table is stale).
  const char* peer_cannot;
};

const PeerCase kCases[] = {
    {"figure", "figure.wrl", true, ""},
    {"skinned", "skinned.wrl", true, ""},  // the skin at rest: view3dscene draws it unskinned
    {"nancy", "nancy_h-anim.wrl", false, ""},
    {"dork_proto", "dork-proto.wrl", false, ""},
    {"openhrp", "openhrp_sample1.wrl", false, ""},
    {"sphereman", "SphereMan_1.1.wrl", false, ""},
    {"joe", "joe_1.1.wrl", false, ""},
    {"surprise", "surprise.wrl", false, ""},
    {"dork_extern", "dork-extern.wrl", false,
     "its EXTERNPROTOs point at an unreachable URL; view3dscene draws no instance of them"},
    {"dilbert", "dilbert_005.wrl", false, "view3dscene 4.2.0 stops at LOD { level [...] }"},
    {"brain", "brain_005.wrl", false, "view3dscene 4.2.0 stops at LOD { level [...] }"},
    {"yt", "yt/yt_005.wrl", false, "view3dscene 4.2.0 stops at LOD { level [...] }"},
};

// Test names and failure messages show the case's name, not its bytes.
void PrintTo(const PeerCase& c, std::ostream* os) {
  *os << c.name;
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
  return t > 0 ? t : 20;
}

// The most common colour on the picture's border: the background (nothing in these worlds
// covers most of the border).
std::array<int, 3> border_colour(const Image& img) {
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
std::vector<bool> silhouette(const Image& img, std::array<int, 3> background) {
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

class View3dsceneAgreement : public ::testing::TestWithParam<PeerCase> {};

TEST_P(View3dsceneAgreement, SilhouettesOverlap) {
  const PeerCase& c = GetParam();
  if (!c.sample) HANIM_REQUIRE_CORPUS_OR_SKIP();
  if (!have_command("view3dscene") || !have_command("xvfb-run") || !have_command("timeout")) {
    if (env_is("HANIM_REQUIRE_VIEW3DSCENE", "1"))
      FAIL() << "view3dscene, xvfb-run or timeout not found and HANIM_REQUIRE_VIEW3DSCENE=1";
    GTEST_SKIP() << "view3dscene or xvfb-run not installed (apt-get install view3dscene xvfb "
                    "xauth)";
  }
  HANIM_REQUIRE_GL();
  const std::filesystem::path world =
      c.sample ? std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / c.path
               : ::hanim::test::corpus_dir() / "wrl" / c.path;
  ASSERT_TRUE(std::filesystem::exists(world)) << world;
  constexpr int w = 400, h = 300;

  const std::filesystem::path dir = test::output_dir() / "peer";
  std::filesystem::create_directories(dir);
  const std::string peer_png = (dir / (std::string(c.name) + ".view3dscene.png")).string();
  std::filesystem::remove(peer_png);
  const int limit = timeout_seconds();
  std::ostringstream cmd;
  cmd << "timeout -k 5 " << limit << " xvfb-run -a -s '-screen 0 1024x768x24' view3dscene "
      << quoted(world.string()) << " --geometry " << w << "x" << h << " --screenshot 0 "
      << quoted(peer_png) << " >" << quoted(peer_png + ".log") << " 2>&1";
  const int rc = std::system(cmd.str().c_str());
  const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  if (status == 124 || status == 137)
    GTEST_SKIP() << "view3dscene did not finish " << c.name << " in " << limit
                 << " s (HANIM_VIEW3DSCENE_TIMEOUT raises the limit)";
  Image theirs;
  const Status read = read_image_file(peer_png, theirs);
  ASSERT_TRUE(read.ok()) << "view3dscene exited " << status << " without a picture ("
                         << format(read) << "); see " << peer_png << ".log";
  ASSERT_EQ(theirs.width, w);
  ASSERT_EQ(theirs.height, h);
  const std::vector<bool> peer_fg = silhouette(theirs, border_colour(theirs));
  std::size_t peer_count = 0;
  for (bool b : peer_fg) peer_count += b;
  if (*c.peer_cannot) {
    if (peer_count == 0) GTEST_SKIP() << "view3dscene draws nothing: " << c.peer_cannot;
    ADD_FAILURE() << "view3dscene now draws " << c.name << " (" << peer_count
                  << " pixels): remove the note '" << c.peer_cannot << "' and compare";
  }

  // Ours: the world as the file has it (rest pose: no TimeSensor runs at time 0), its own
  // Viewpoint.
  auto t = test::world_from_file(world);
  const Image ours = test::render(t->world, w, h);
  const std::vector<bool> our_fg = silhouette(ours, border_colour(ours));

  std::size_t both = 0, either = 0, only_ours = 0, only_theirs = 0;
  Image overlap(w, h);
  for (std::size_t i = 0; i < our_fg.size(); ++i) {
    both += our_fg[i] && peer_fg[i];
    either += our_fg[i] || peer_fg[i];
    only_ours += our_fg[i] && !peer_fg[i];
    only_theirs += !our_fg[i] && peer_fg[i];
    std::uint8_t* p = overlap.rgba.data() + i * 4;
    p[0] = our_fg[i] ? 255 : 0;
    p[1] = peer_fg[i] ? 255 : 0;
    p[2] = our_fg[i] && peer_fg[i] ? 255 : 0;
    p[3] = 255;
  }
  write_png(ours, (dir / (std::string(c.name) + ".ours.png")).string());
  write_png(overlap, (dir / (std::string(c.name) + ".overlap.png")).string());
  ASSERT_GT(either, 0u) << "neither renderer drew anything";
  const double iou = double(both) / double(either);
  std::printf("[ peer   ] %s: IoU %.4f (%zu pixels both, %zu only ours, %zu only view3dscene)\n",
              c.name, iou, both, only_ours, only_theirs);
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.9) << c.name << ": " << only_ours << " pixels only we draw, " << only_theirs
                      << " only view3dscene draws; see " << dir.string() << "/" << c.name
                      << ".overlap.png";
}

INSTANTIATE_TEST_SUITE_P(Corpus, View3dsceneAgreement, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<PeerCase>& i) {
                           return std::string(i.param.name);
                         });

}  // namespace
}  // namespace hanim::render
