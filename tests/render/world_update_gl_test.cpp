// A running world's rebuilt meshes drawn through OSMesa (world_update.hpp, Renderer::update_state
// and replace_mesh): coordmorph_ifs.wrl's pyramid, its Coordinate driven by a
// CoordinateInterpolator, grows in the picture as the runtime lifts its apex, also when the
// caller freed the vertex data after uploading (as hanim-view does). And a Switch whose
// whichChoice a TimeSensor changes through a Script (data/switch_timed.wrl): the drawn choice
// follows it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "hanim/render/world_update.hpp"
#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "render_test_util.hpp"
#include "runtime_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::near;
using test::Rgb;
using test::str;
using test::world_from_file;
using test::world_from_text;

constexpr int kW = 400, kH = 300;
const Rgb kBlue{0, 0, 255}, kRed{255, 0, 0}, kGreen{0, 255, 0};

// The apex rises from y 0.5 at t = 0 to 3 at t = 5 (2.5 at t = 4).
const char* kMorph = R"(
    Background { skyColor 0 0 1 }
    DEF TS TimeSensor { cycleInterval 5 loop TRUE }
    DEF CI CoordinateInterpolator { key [ 0 1 ] keyValue [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0,
                                                           1 0 -1, -1 0 -1, 0 0 1, 0 3 0 ] }
    Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
      geometry IndexedFaceSet { coord DEF C Coordinate {
        point [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0 ] } coordIndex [ 0 1 3 -1 1 2 3 -1 2 0 3 ] } }
    ROUTE CI.value_changed TO C.point
    ROUTE TS.fraction_changed TO CI.set_fraction)";

Image draw() {
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera.position = {0, 1.5f, 8};
  Image out;
  EXPECT_TRUE(test::gl().renderer->render_image(p, out, 1).ok());
  return out;
}

int red_pixels(const Image& img) {
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) n += near(at(img, x, y), kRed, 1);
  return n;
}

// Row of the picture where the point (0, y, 0) is, seen from 0 1.5 8 with fieldOfView pi/4.
int row_of(float y) {
  return static_cast<int>(kH / 2 - (y - 1.5f) / 8 / 0.41421f * (kH / 2));
}

void morph_and_draw(bool free_vertex_data) {
  auto t = world_from_text(kMorph);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  if (free_vertex_data) t->world.meshes.clear();
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const FieldLookup lookup = test::values_of(rt);
  rt.advance(0);
  u.apply(t->world, rt.changed(), lookup);
  ASSERT_TRUE(r.update_state(t->world).ok());
  const Image before = draw();
  // At t = 0 the apex is at 0.5: nothing at y 2 above it, the front face below it.
  EXPECT_TRUE(near(at(before, kW / 2, row_of(2.0f)), kBlue, 1))
      << str(at(before, kW / 2, row_of(2)));
  EXPECT_TRUE(near(at(before, kW / 2, row_of(0.3f) + 4), kRed, 1));
  rt.advance(4);
  EXPECT_EQ(u.apply(t->world, rt.changed(), lookup).meshes, 1u);
  ASSERT_TRUE(r.update_state(t->world).ok());
  const Image after = draw();
  // At t = 4 the apex is at 2.5: y 2 is inside the pyramid now, y 2.7 still above it.
  EXPECT_TRUE(near(at(after, kW / 2, row_of(2.0f)), kRed, 1)) << str(at(after, kW / 2, row_of(2)));
  EXPECT_TRUE(near(at(after, kW / 2, row_of(2.7f)), kBlue, 1));
  // The silhouette grows with the height: about 2.5 / 0.5 times the area, at least three times.
  EXPECT_GT(red_pixels(after), 3 * red_pixels(before));
  // Drawn again without a change: the same picture (the upload is not redone or lost).
  ASSERT_TRUE(r.update_state(t->world).ok());
  EXPECT_EQ(red_pixels(draw()), red_pixels(after));
}

TEST(WorldUpdateGl, ACoordinateInterpolatorMorphsTheDrawnFaceSet) {
  HANIM_REQUIRE_GL();
  morph_and_draw(false);
}

TEST(WorldUpdateGl, AMorphIsDrawnWhenTheVertexDataWasFreedAfterUpload) {
  HANIM_REQUIRE_GL();
  morph_and_draw(true);
}

TEST(WorldUpdateGl, ReplaceMeshTakesOtherCountsAndRefusesAnUnknownMesh) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
      geometry IndexedFaceSet { coord Coordinate { point [ -0.1 1.4 0, 0.1 1.4 0, 0 1.6 0 ] }
        coordIndex [ 0 1 2 -1 ] } })");
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const int small = red_pixels(draw());
  EXPECT_GT(small, 0);
  // A box of 12 triangles in place of the one triangle: the shape draws it.
  ASSERT_TRUE(r.replace_mesh(0, box_mesh({2, 2, 2})).ok());
  EXPECT_TRUE(near(at(draw(), kW / 2, row_of(0)), kRed, 1));
  EXPECT_GT(red_pixels(draw()), 10 * small);
  EXPECT_EQ(r.replace_mesh(1, box_mesh({1, 1, 1})).code, ErrorCode::SizeMismatch);
  EXPECT_EQ(r.replace_mesh(-1, box_mesh({1, 1, 1})).code, ErrorCode::SizeMismatch);
}

TEST(WorldUpdateGl, ATimedSwitchDrawsTheChoiceItsScriptNames) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" /
                           "switch_timed.wrl");
  for (const WorldWarning& w : t->world.warnings) ADD_FAILURE() << "warning: " << w.message;
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  t->world.meshes.clear();  // as hanim-view: nothing here needs them
  const std::unique_ptr<runtime::ScriptEngine> engine = runtime::make_duktape_engine();
  runtime::RuntimeOptions ro;
  ro.scripts = engine.get();
  runtime::Runtime rt(*t->parsed.scene, ro);
  const WorldUpdater u(t->world);
  const FieldLookup lookup = test::values_of(rt);
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera = r.default_camera(float(kW) / float(kH));
  const auto frame = [&](double time) {
    rt.advance(time);
    u.apply(t->world, rt.changed(), lookup);
    EXPECT_TRUE(r.update_state(t->world).ok());
    Image img;
    EXPECT_TRUE(r.render_image(p, img, 1).ok());
    return img;
  };
  // The box's corner (0.9, 0.9) is outside the sphere: it tells them apart.
  const int corner_x = kW / 2 + static_cast<int>(0.9f / 5 / 0.41421f * (kH / 2));
  const int corner_y = kH / 2 - static_cast<int>(0.9f / 5 / 0.41421f * (kH / 2));
  for (const auto& [time, centre, corner] : {std::tuple{0.0, kRed, kRed},
                                             {0.5, kRed, kRed},
                                             {1.5, kGreen, kBlue},
                                             {2.5, kBlue, kBlue},
                                             {3.5, kRed, kRed}}) {
    const Image img = frame(time);
    EXPECT_TRUE(near(at(img, kW / 2, kH / 2), centre, 1))
        << "t " << time << ": " << str(at(img, kW / 2, kH / 2));
    EXPECT_TRUE(near(at(img, corner_x, corner_y), corner, 1))
        << "t " << time << ": " << str(at(img, corner_x, corner_y));
  }
  for (const runtime::RuntimeDiagnostic& d : rt.diagnostics()) ADD_FAILURE() << d.detail;
}

// One of data/'s timed worlds running as hanim-view runs it (test::step_all), drawn from its
// Viewpoint after each step.
class Timed {
 public:
  explicit Timed(const char* file)
      : t_(world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" /
                           file)) {
    for (const WorldWarning& w : t_->world.warnings) ADD_FAILURE() << "warning: " << w.message;
    ro_.scripts = engine_.get();
    rt_ = std::make_unique<runtime::Runtime>(*t_->parsed.scene, ro_);
    u_ = std::make_unique<WorldUpdater>(t_->world);
    EXPECT_TRUE(test::gl().renderer->upload(t_->world).ok());
    p_.width = kW;
    p_.height = kH;
    p_.camera = test::gl().renderer->default_camera(float(kW) / float(kH));
  }
  ~Timed() {
    for (const runtime::RuntimeDiagnostic& d : rt_->diagnostics()) ADD_FAILURE() << d.detail;
  }
  Image frame(double time, bool* rebuilt = nullptr) {
    Renderer& r = *test::gl().renderer;
    rt_->advance(time);
    bool again = false;
    const WorldUpdateStats st = test::step_all(*rt_, u_, *t_->parsed.scene, t_->world, &again);
    EXPECT_TRUE((again ? r.upload(t_->world) : r.update_state(t_->world)).ok());
    // As the viewers do (RunningWorld::moved_viewpoint): the bound Viewpoint changed, the camera
    // jumps to it.
    if (st.viewpoint > 0) p_.camera = r.default_camera(float(kW) / float(kH));
    if (rebuilt) *rebuilt = again;
    Image img;
    EXPECT_TRUE(r.render_image(p_, img, 1).ok());
    return img;
  }
  const World& world() const { return t_->world; }
  runtime::Runtime& runtime() { return *rt_; }

 private:
  std::unique_ptr<test::TestWorld> t_;
  std::unique_ptr<runtime::ScriptEngine> engine_ = runtime::make_duktape_engine();
  runtime::RuntimeOptions ro_;
  std::unique_ptr<runtime::Runtime> rt_;
  std::unique_ptr<WorldUpdater> u_;
  DrawParams p_;
};

TEST(WorldUpdateGl, TheBoundBackgroundIsDrawnWithItsChangedSkyColor) {
  HANIM_REQUIRE_GL();
  Timed run("bind_background_timed.wrl");
  const Rgb kWhite{255, 255, 255};
  for (const auto& [time, sky] : {std::pair{0.5, kRed}, {1.5, kGreen}, {2.5, kBlue}, {3.5, kRed}}) {
    const Image img = run.frame(time);
    EXPECT_TRUE(near(at(img, 10, 10), sky, 1)) << "t " << time << ": " << str(at(img, 10, 10));
    EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kWhite, 1)) << "t " << time;  // the box
    if (time == 2.5) test::expect_golden(img, "bind_background_timed_t2.5_400x300");
  }
}

TEST(WorldUpdateGl, TheBoundFogAndHeadlightAreDrawnWithTheirChangedFields) {
  HANIM_REQUIRE_GL();
  Timed run("bind_fog_headlight_timed.wrl");
  // The box's centre and the sphere's, seen from 0 0 6 (fieldOfView pi/4, 300 rows).
  const int box_x = kW / 2 - static_cast<int>(1.5f / 5 / 0.41421f * (kH / 2));
  const int sphere_x = kW / 2 + static_cast<int>(1.5f / 5 / 0.41421f * (kH / 2));
  const Image none = run.frame(0.5);
  EXPECT_TRUE(near(at(none, box_x, kH / 2), Rgb{255, 255, 255}, 1)) << str(at(none, box_x, kH / 2));
  EXPECT_TRUE(near(at(none, sphere_x, kH / 2), Rgb{0, 0, 0}, 1)) << str(at(none, sphere_x, kH / 2));
  EXPECT_TRUE(near(at(none, 10, 10), kBlue, 1));  // the sky is never fogged
  const Image red = run.frame(1.5);
  const Rgb box1 = at(red, box_x, kH / 2), sphere1 = at(red, sphere_x, kH / 2);
  EXPECT_GT(box1.r, 250) << str(box1);  // white towards the red fog: about half way at 5 of 10
  EXPECT_TRUE(box1.g > 90 && box1.g < 160 && box1.g == box1.b) << str(box1);
  EXPECT_GT(sphere1.g, 40) << str(sphere1);  // lit by the headlight, fogged
  EXPECT_GT(sphere1.r, sphere1.g + 60) << str(sphere1);
  EXPECT_TRUE(near(at(red, 10, 10), kBlue, 1));
  const Image far = run.frame(2.5);
  const Rgb box2 = at(far, box_x, kH / 2), sphere2 = at(far, sphere_x, kH / 2);
  EXPECT_GT(box2.g, box1.g + 40) << str(box2);  // the range doubled: less fog
  EXPECT_GT(box2.r, 250) << str(box2);
  EXPECT_LT(sphere2.g, 3) << str(sphere2);  // the headlight off: black, fogged red
  EXPECT_GT(sphere2.r, 30) << str(sphere2);
  test::expect_golden(red, "bind_fog_headlight_timed_t1.5_400x300");
}

TEST(WorldUpdateGl, NodesAScriptMadeAreDrawnAndTheirScriptRuns) {
  HANIM_REQUIRE_GL();
  Timed run("create_children_timed.wrl");
  const Rgb kGrey{51, 51, 51};
  bool rebuilt = false;
  for (const auto& [time, centre, again] : {std::tuple{0.5, kGrey, false},
                                            {1.5, kGreen, true},
                                            {2.5, kBlue, false},
                                            {3.5, kGrey, true}}) {
    const Image img = run.frame(time, &rebuilt);
    EXPECT_TRUE(near(at(img, kW / 2, kH / 2), centre, 1))
        << "t " << time << ": " << str(at(img, kW / 2, kH / 2));
    EXPECT_TRUE(near(at(img, 10, 10), kGrey, 1)) << "t " << time;
    EXPECT_EQ(rebuilt, again) << "t " << time;
    if (time == 2.5) test::expect_golden(img, "create_children_timed_t2.5_400x300");
  }
  EXPECT_EQ(run.runtime().scripts_running(), 2u);
}

TEST(WorldUpdateGl, AnInlinesWorldRunsItsRoutesAndScripts) {
  HANIM_REQUIRE_GL();
  Timed run("inline_timed.wrl");
  const Rgb kGrey{51, 51, 51};
  // The box's centre, and where it is after its move right by 1 (seen from 0 0 6).
  const int moved_x = kW / 2 + static_cast<int>(1.0f / 5.5f / 0.41421f * (kH / 2));
  const int gone_x = kW / 2 - static_cast<int>(0.4f / 5.5f / 0.41421f * (kH / 2));
  for (const auto& [time, x, centre] :
       {std::tuple{0.5, kW / 2, kRed}, {1.5, kW / 2, kGreen}, {2.5, moved_x, kGreen}}) {
    const Image img = run.frame(time);
    EXPECT_TRUE(near(at(img, x, kH / 2), centre, 1))
        << "t " << time << ": " << str(at(img, x, kH / 2));
    EXPECT_TRUE(near(at(img, 10, 10), kGrey, 1)) << "t " << time << ": " << str(at(img, 10, 10));
    if (time == 2.5) {
      EXPECT_TRUE(near(at(img, gone_x, kH / 2), kGrey, 1)) << str(at(img, gone_x, kH / 2));
      test::expect_golden(img, "inline_timed_t2.5_400x300");
    }
  }
}

// Pixel columns of x in the plane at `distance` before a camera with fieldOfView pi/4.
int column_of(float x, float distance) {
  return kW / 2 + static_cast<int>(std::lround(x / distance / 0.41421f * (kH / 2)));
}

TEST(WorldUpdateGl, TheBoundViewpointMovesAndAnotherIsBound) {
  HANIM_REQUIRE_GL();
  Timed run("viewpoint_timed.wrl");
  const Rgb kGrey{51, 51, 51};
  const int sphere_right = column_of(3, 6), box_left = column_of(-3, 6);
  // Front: the box in the middle, the sphere right.
  const Image a = run.frame(0.5);
  EXPECT_TRUE(near(at(a, kW / 2, kH / 2), kRed, 1)) << str(at(a, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(a, sphere_right, kH / 2), kGreen, 1)) << str(at(a, sphere_right, kH / 2));
  // A moved to 3 0 6: the sphere in the middle (radius about 30 px), the box left.
  const Image moved = run.frame(1.5);
  EXPECT_TRUE(near(at(moved, kW / 2, kH / 2), kGreen, 1)) << str(at(moved, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(moved, box_left, kH / 2), kRed, 1)) << str(at(moved, box_left, kH / 2));
  EXPECT_TRUE(near(at(moved, kW / 2 + 45, kH / 2), kGrey, 1));
  // fieldOfView 0.4: the sphere about 62 px across its radius.
  const Image narrow = run.frame(2.5);
  EXPECT_TRUE(near(at(narrow, kW / 2, kH / 2), kGreen, 1));
  EXPECT_TRUE(near(at(narrow, kW / 2 + 45, kH / 2), kGreen, 1))
      << str(at(narrow, kW / 2 + 45, kH / 2));
  EXPECT_TRUE(near(at(narrow, kW / 2 + 75, kH / 2), kGrey, 1));
  // B bound, behind the box looking back along +Z: the box in the middle, the sphere left.
  const Image back = run.frame(3.5);
  EXPECT_TRUE(near(at(back, kW / 2, kH / 2), kRed, 1)) << str(at(back, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(back, box_left, kH / 2), kGreen, 1)) << str(at(back, box_left, kH / 2));
  EXPECT_TRUE(near(at(back, sphere_right, kH / 2), kGrey, 1));
  EXPECT_EQ(run.world().viewpoint.description, "back");
  test::expect_golden(back, "viewpoint_timed_t3.5_400x300");
}

TEST(WorldUpdateGl, LightsAreDrawnWithTheirChangedFields) {
  HANIM_REQUIRE_GL();
  Timed run("light_timed.wrl");
  // The sphere's centre (its front at z 0.8) and the box's (its front at z 0.4).
  const int sphere = column_of(1, 6), box = column_of(-1.5f, 5.6f);
  const Image off = run.frame(0.5);
  EXPECT_TRUE(near(at(off, sphere, kH / 2), Rgb{0, 0, 0}, 1)) << str(at(off, sphere, kH / 2));
  EXPECT_TRUE(near(at(off, box, kH / 2), Rgb{255, 255, 255}, 2)) << str(at(off, box, kH / 2));
  const Image on = run.frame(1.5);
  const Rgb white = at(on, sphere, kH / 2);
  EXPECT_GT(white.r, 150) << str(white);
  EXPECT_TRUE(white.r == white.g && white.g == white.b) << str(white);
  const Image red = run.frame(2.5);
  const Rgb r = at(red, sphere, kH / 2);
  EXPECT_GT(r.r, 150) << str(r);
  EXPECT_LT(r.g + r.b, 4) << str(r);
  // The DirectionalLight (white) along +X: grazing the box's front face, which only the red
  // PointLight lights now.
  EXPECT_LT(at(red, box, kH / 2).g, 4) << str(at(red, box, kH / 2));
  // Half as bright, from the left: the sphere's left side lit, its right side dark.
  const Image left = run.frame(3.5);
  const Rgb l = at(left, sphere - 30, kH / 2), rr = at(left, sphere + 30, kH / 2);
  EXPECT_GT(l.r, rr.r + 30) << str(l) << " " << str(rr);
  EXPECT_LT(l.r, r.r) << str(l);
  EXPECT_LT(l.g + l.b, 4) << str(l);
  test::expect_golden(left, "light_timed_t3.5_400x300");
}

TEST(WorldUpdateGl, ChangedTexturesAndTextureTransformsAreDrawn) {
  HANIM_REQUIRE_GL();
  Timed run("texture_timed.wrl");
  const Rgb kYellow{255, 255, 0};
  // The squares' centres, the middle one's quarter points, and a corner of the sky.
  const int left = column_of(-2.5f, 8), right = column_of(2.5f, 8);
  const int q1 = column_of(-0.5f, 8), q3 = column_of(0.5f, 8);
  struct Step {
    double time;
    Rgb left, q1, q3, right, sky;
    bool rebuilt;
  };
  for (const Step& s : {Step{0.5, kRed, kRed, kGreen, kRed, kBlue, false},
                        {1.5, kBlue, kRed, kGreen, kRed, kBlue, true},
                        {2.5, kBlue, kGreen, kRed, kRed, kBlue, false},
                        {3.5, kBlue, kGreen, kRed, kYellow, kRed, true}}) {
    bool rebuilt = false;
    const Image img = run.frame(s.time, &rebuilt);
    EXPECT_EQ(rebuilt, s.rebuilt) << "t " << s.time;
    for (const auto& [x, y, want] : {std::tuple{left, kH / 2, s.left},
                                     {q1, kH / 2, s.q1},
                                     {q3, kH / 2, s.q3},
                                     {right, kH / 2, s.right},
                                     {10, 10, s.sky}})
      EXPECT_TRUE(near(at(img, x, y), want, 8))  // a quarter point is a texel's centre, +- a pixel
          << "t " << s.time << " at " << x << "," << y << ": " << str(at(img, x, y));
    if (s.time == 3.5) test::expect_golden(img, "texture_timed_t3.5_400x300");
  }
  for (const WorldWarning& w : run.world().warnings) ADD_FAILURE() << "warning: " << w.message;
}

TEST(WorldUpdateGl, NodesAScriptAddsInAProtoBodyAreDrawnInTheirInstance) {
  HANIM_REQUIRE_GL();
  Timed run("proto_children_timed.wrl");
  const Rgb kGrey{51, 51, 51};
  // The boxes' centres (their fronts at z 0.5, 7.5 from the camera) and the origin.
  const int left = column_of(-2, 7.5f), right = column_of(2, 7.5f);
  const int up = kH / 2 - static_cast<int>(std::lround(1 / 7.5f / 0.41421f * (kH / 2)));
  bool rebuilt = false;
  const Image before = run.frame(0.5, &rebuilt);
  EXPECT_FALSE(rebuilt);
  for (const int x : {left, right, kW / 2})
    EXPECT_TRUE(near(at(before, x, up), kGrey, 1)) << x << ": " << str(at(before, x, up));
  const Image after = run.frame(1.5, &rebuilt);
  EXPECT_TRUE(rebuilt);
  EXPECT_TRUE(near(at(after, left, up), kRed, 1)) << str(at(after, left, up));
  EXPECT_TRUE(near(at(after, right, up), kRed, 1)) << str(at(after, right, up));
  EXPECT_TRUE(near(at(after, kW / 2, kH / 2), kGrey, 1)) << str(at(after, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(after, kW / 2, up), kGrey, 1)) << str(at(after, kW / 2, up));
  test::expect_golden(after, "proto_children_timed_t1.5_400x300");
}

TEST(WorldUpdateGl, RoutesAmongTheChildrenMoveWhatTheyName) {
  HANIM_REQUIRE_GL();
  Timed run("route_in_children_timed.wrl");
  const Rgb kGrey{51, 51, 51};
  // The boxes' fronts are 7.6 from the camera; a box is at x -2 + t (t in seconds, cycle 4 s).
  const int up = kH / 2 - static_cast<int>(std::lround(1.2f / 7.6f / 0.41421f * (kH / 2)));
  const int down = kH - up;
  run.frame(0);  // the load, as the viewers run it: the TimeSensor sends from the next tick
  for (const auto& [time, x] : {std::pair{0.5, -1.5f}, {3.0, 1.0f}}) {
    const Image img = run.frame(time);
    const int at_x = column_of(x, 7.6f), before_x = column_of(x - 1, 7.6f);
    for (const auto& [y, colour] : {std::pair{up, kRed}, {kH / 2, kBlue}, {down, kGreen}}) {
      EXPECT_TRUE(near(at(img, at_x, y), colour, 1))
          << "t " << time << " at " << at_x << "," << y << ": " << str(at(img, at_x, y));
      // Where the box was a second before: the sky, so the box moved, not grew.
      EXPECT_TRUE(near(at(img, before_x, y), kGrey, 1))
          << "t " << time << " at " << before_x << "," << y << ": " << str(at(img, before_x, y));
    }
    if (time == 3.0) test::expect_golden(img, "route_in_children_timed_t3_400x300");
  }
}

TEST(WorldUpdateGl, AWorldBuiltAgainKeepsTheUploadedMeshesItTookAndDrawsAsAFullRebuild) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    DEF Holder Transform { translation 0 2 0 }
    DEF G Transform { translation -1.5 0 0 children [
      DEF A Shape { appearance Appearance { material Material { diffuseColor 0 0 0
                                                                 emissiveColor 1 0 0 } }
        geometry IndexedFaceSet { coord DEF CA Coordinate { point [ -0.5 0 0, 0.5 0 0, 0 1 0 ] }
                                  coordIndex [ 0 1 2 ] } } ] }
    DEF H Transform { translation 1.5 0 0 children [
      DEF B Shape { appearance Appearance { material Material { diffuseColor 0 0 0
                                                                 emissiveColor 0 1 0 } }
        geometry IndexedFaceSet { coord Coordinate { point [ -0.5 0 0, 0.5 0 0, 0 1 0 ] }
                                  coordIndex [ 0 1 2 ] } } ] }
    DEF Spare Script { field SFNode keep DEF New Shape {
      appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 1 0 } }
      geometry IndexedFaceSet { coord Coordinate { point [ -1 0 0, 1 0 0, 0 0.5 0 ] }
                                coordIndex [ 0 1 2 ] } } })");
  const vrml::Scene& scene = *t->parsed.scene;
  const auto def = [&](std::string_view name) {
    for (const vrml::Node* n : scene.reachable_nodes())
      if (n->def_name == name) return const_cast<vrml::Node*>(n);  // MFNode values hold Node*
    return static_cast<vrml::Node*>(nullptr);
  };
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  EXPECT_EQ(r.upload_stats().meshes_uploaded, 2u);
  EXPECT_EQ(r.upload_stats().meshes_kept, 0u);
  t->world.meshes.clear();  // as hanim-view does after uploading
  // In one apply: A's Coordinate morphed (its mesh rebuilt, not uploaded: the viewers go to the
  // rebuild for the structure change instead of update_state), New added to Holder, A moved
  // from G into H beside B.
  std::map<std::pair<const vrml::Node*, std::string>, vrml::Value> values;
  values[{def("CA"), "point"}] =
      std::vector<vrml::Vec3f>{{-0.5f, 0, 0}, {0.5f, 0, 0}, {0, 1.8f, 0}};
  values[{def("Holder"), "children"}] = std::vector<vrml::Node*>{def("New")};
  values[{def("G"), "children"}] = std::vector<vrml::Node*>{};
  values[{def("H"), "children"}] = std::vector<vrml::Node*>{def("B"), def("A")};
  const FieldLookup top = [&](const vrml::Node* n, std::string_view name) -> const vrml::Value* {
    const auto it = values.find({n, std::string(name)});
    return it == values.end() ? nullptr : &it->second;
  };
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(n, name);
  };
  const std::vector<const vrml::Node*> changed{def("CA"), def("Holder"), def("G"), def("H")};
  const WorldUpdateStats st = WorldUpdater(t->world).apply(t->world, changed, top);
  EXPECT_EQ(st.meshes, 1u);
  EXPECT_EQ(st.structure, 3u);
  World next, full;
  RebuildStats rs;
  ASSERT_TRUE(rebuild_world(scene, {}, changed, {}, {}, top, body, t->world, next, &rs).ok());
  EXPECT_EQ(rs.meshes_reused, 2u);  // A as morphed, B
  EXPECT_EQ(rs.meshes_built, 1u);   // New
  ASSERT_TRUE(r.upload(next).ok());
  EXPECT_EQ(r.upload_stats().meshes_kept, 1u);      // B
  EXPECT_EQ(r.upload_stats().meshes_uploaded, 2u);  // A (rebuilt since its upload), New
  const Image incremental = draw();
  ASSERT_TRUE(rebuild_world(scene, {}, changed, {}, {}, top, body, full).ok());
  ASSERT_TRUE(r.upload(full).ok());
  EXPECT_EQ(r.upload_stats().meshes_kept, 0u);
  const Image whole = draw();
  EXPECT_EQ(incremental.rgba, whole.rgba);
  int red = 0, yellow = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      red += near(at(whole, x, y), kRed, 1);
      yellow += near(at(whole, x, y), Rgb{255, 255, 0}, 1);
    }
  EXPECT_GT(red, 0);
  EXPECT_GT(yellow, 0);
  // The morphed apex (y 1.8) in H (x 1.5): red above where B's apex (y 1) ends.
  EXPECT_TRUE(near(at(whole, column_of(1.5f, 8), row_of(1.5f)), kRed, 1))
      << str(at(whole, column_of(1.5f, 8), row_of(1.5f)));
}

}  // namespace
}  // namespace hanim::render
