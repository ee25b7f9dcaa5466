// Links (6.2 Anchor, Browser.loadURL): which url the runtime's resolver lets the viewer load,
// and the diagnostics for network URLs and for urls it refuses (outside the roots, missing).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "hanim/runtime/runtime.hpp"
#include "hanim/vrml/parser.hpp"
#include "runtime_test_util.hpp"
#include "vrml_test_util.hpp"

namespace hanim::runtime {
namespace {

using vrml::test_util::TempDir;

// world/main.wrl in `dir` with an Anchor (DEF A, its Shape DEF S) to `urls`, its Runtime reading
// files under world/ only; clicked once.
struct Linked {
  test::World w;
  std::vector<Runtime::UrlRequest> requests;
};

Linked click(const TempDir& dir, const std::string& urls) {
  Linked l;
  const std::string main = dir.file("world/main.wrl");
  l.w.parsed = vrml::parse_string("#VRML V2.0 utf8\nDEF A Anchor { url [ " + urls +
                                      " ] children DEF S Shape { } }\n"
                                      "DEF T TimeSensor { loop TRUE cycleInterval 2 }\n",
                                  main);
  EXPECT_TRUE(l.w.parsed.ok());
  RuntimeOptions o;
  o.resolver = vrml::FileResolver({dir.file("world")});
  l.w.rt = std::make_unique<Runtime>(*l.w.parsed.scene, o);
  PointerInput p;
  p.shape = l.w.def("S");
  p.ray_direction = {0, 0, -1};
  for (int i = 0; i < 2; ++i) {
    p.time = 1 + i;
    p.pressed = i == 0;
    l.w.rt->pointer(p);
  }
  l.w.rt->advance(3);
  l.requests = l.w.rt->take_url_requests();
  return l;
}

TEST(Links, ALocalWorldIsResolvedWithItsViewpoint) {
  TempDir dir;
  const std::string next = dir.write("world/rooms/next.wrl", "#VRML V2.0 utf8\n");
  Linked l = click(dir, "\"rooms/next.wrl#Door\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, next);
  EXPECT_EQ(l.requests[0].viewpoint, "Door");
  EXPECT_TRUE(l.w.rt->diagnostics().empty());
}

TEST(Links, AFragmentAloneIsAViewpointOfThisWorld) {
  TempDir dir;
  Linked l = click(dir, "\"#Balcony\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, "");
  EXPECT_EQ(l.requests[0].viewpoint, "Balcony");
  EXPECT_TRUE(l.w.rt->diagnostics().empty());
}

TEST(Links, NetworkUrlsArePassedOverForTheFirstLocalOne) {
  TempDir dir;
  const std::string next = dir.write("world/next.wrl", "#VRML V2.0 utf8\n");
  Linked l = click(dir, "\"http://example.com/next.wrl\" \"next.wrl\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, next);
  EXPECT_TRUE(l.w.rt->diagnostics().empty());
}

TEST(Links, NetworkUrlsOnlyAreNotLoaded) {
  TempDir dir;
  Linked l = click(dir, "\"http://example.com/next.wrl\" \"https://example.com/b.wrl\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, "");
  EXPECT_EQ(l.requests[0].viewpoint, "");
  ASSERT_EQ(l.w.with(RuntimeCode::LinkNotLocal).size(), 1u);
  EXPECT_NE(l.w.with(RuntimeCode::LinkNotLocal)[0].detail.find("http://example.com/next.wrl"),
            std::string::npos);
  EXPECT_EQ(code_name(RuntimeCode::LinkNotLocal), "link-not-local");
}

TEST(Links, APathOutsideTheRootsIsRefusedAndTheWorldRunsOn) {
  TempDir dir;
  dir.write("secret.wrl", "#VRML V2.0 utf8\n");  // exists, beside the root
  Linked l = click(dir, "\"../secret.wrl\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, "");
  const std::vector<RuntimeDiagnostic> d = l.w.with(RuntimeCode::LinkRefused);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].detail.find("'../secret.wrl': path is outside the allowed directories"),
            std::string::npos)
      << d[0].detail;
  EXPECT_EQ(d[0].node, l.w.def("A"));
  EXPECT_EQ(code_name(RuntimeCode::LinkRefused), "link-refused");
  l.w.rt->advance(4.5);  // still running: its TimeSensor goes on
  EXPECT_EQ(l.w.rt->now(), 4.5);
  EXPECT_FLOAT_EQ(std::get<float>(*l.w.rt->value(l.w.def("T"), "fraction_changed")), 0.25f);
}

TEST(Links, AMissingFileIsRefused) {
  TempDir dir;
  Linked l = click(dir, "\"nowhere.wrl\"");
  ASSERT_EQ(l.requests.size(), 1u);
  EXPECT_EQ(l.requests[0].world, "");
  EXPECT_EQ(l.w.with(RuntimeCode::LinkRefused).size(), 1u);
}

}  // namespace
}  // namespace hanim::runtime
