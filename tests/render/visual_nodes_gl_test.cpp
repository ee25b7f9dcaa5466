// The visual nodes of issue 14 item 9 that had no golden of their own: PointSet and
// IndexedLineSet with colours, PixelTexture (RGB and intensity), MovieTexture (not played: drawn
// with its Material, one movie-not-played warning). Each small world in tests/render/data/
// matches tests/golden/<world>_400x300.png, and gives exactly the warnings listed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "render_test_util.hpp"

namespace hanim::render {
namespace {

constexpr int kW = 400, kH = 300;

struct Case {
  const char* world;
  std::vector<WorldWarningCode> warnings;
};

class VisualNodeGolden : public ::testing::TestWithParam<Case> {};

TEST_P(VisualNodeGolden, MatchesItsGolden) {
  HANIM_REQUIRE_GL();
  const Case& c = GetParam();
  auto t = test::world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" /
                                 "data" / (std::string(c.world) + ".wrl"));
  std::vector<WorldWarningCode> got;
  for (const WorldWarning& w : t->world.warnings) got.push_back(w.code);
  EXPECT_EQ(got, c.warnings);
  test::expect_golden(test::render(t->world, kW, kH), std::string(c.world) + "_400x300");
}

INSTANTIATE_TEST_SUITE_P(
    Worlds, VisualNodeGolden,
    ::testing::Values(Case{"point_set_colors", {}}, Case{"indexed_line_set_colors", {}},
                      Case{"pixel_texture", {}},
                      Case{"movie_texture", {WorldWarningCode::MovieNotPlayed}}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.world); });

}  // namespace
}  // namespace hanim::render
