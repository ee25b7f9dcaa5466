// PROTO instances drawn through OSMesa: an EXTERNPROTO that names a built-in node by URN
// ("urn:web3d:vrml97:node:Shape", issue 14) draws exactly as that node written out, pixel for
// pixel, and the same holds for the X3D form of the URN and for url lists whose first entries
// do not load.
#include <gtest/gtest.h>

#include "render_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::near;
using test::render;
using test::Rgb;
using test::world_from_text;

constexpr int kW = 400, kH = 300;

// The same scene twice: once with EXTERNPROTOs standing for built-in nodes (Transform, Shape,
// Material, Sphere and Box among them, with declared members left at the built-in defaults),
// once with the built-in nodes themselves.
const char* kByUrn = R"(
    EXTERNPROTO Move [ field MFNode children exposedField SFVec3f translation
                       exposedField SFRotation rotation ]
      [ "not_existing.wrl" "urn:not_existing" "urn:web3d:vrml97:node:Transform" ]
    EXTERNPROTO Thing [ field SFNode appearance field SFNode geometry ]
      "urn:web3d:vrml97:node:Shape"
    EXTERNPROTO Paint [ exposedField SFColor diffuseColor exposedField SFFloat shininess ]
      "urn:web3d:x3d:node:Material"
    EXTERNPROTO Ball [ field SFFloat radius ] "urn:web3d:vrml97:node:Sphere"
    Viewpoint { position 0 0 8 }
    Background { skyColor 0.1 0.1 0.3 }
    Move { translation -1.5 0 0 children [
      Thing { appearance Appearance { material Paint { diffuseColor 1 0.2 0.1 } }
              geometry Ball { radius 1.2 } } ] }
    Move { translation 1.5 0 0 rotation 0 1 1 0.6 children [
      Thing { appearance Appearance { material Paint { } } geometry Box { } } ] }
    Thing { geometry Ball { } }
)";

const char* kBuiltIn = R"(
    Viewpoint { position 0 0 8 }
    Background { skyColor 0.1 0.1 0.3 }
    Transform { translation -1.5 0 0 children [
      Shape { appearance Appearance { material Material { diffuseColor 1 0.2 0.1 } }
              geometry Sphere { radius 1.2 } } ] }
    Transform { translation 1.5 0 0 rotation 0 1 1 0.6 children [
      Shape { appearance Appearance { material Material { } } geometry Box { } } ] }
    Shape { geometry Sphere { } }
)";

TEST(ProtoWorld, UrnInstancesBuildTheBuiltInNodesShapes) {
  auto urn = world_from_text(kByUrn);
  auto builtin = world_from_text(kBuiltIn);
  for (const WorldWarning& w : urn->world.warnings)
    EXPECT_NE(w.code, WorldWarningCode::ExternProtoNotLoaded) << w.message;
  ASSERT_EQ(urn->world.shapes.size(), builtin->world.shapes.size());
  ASSERT_EQ(urn->world.shapes.size(), 3u);
  std::vector<Mat4> ta, tb;
  compute_transforms(urn->world, nullptr, ta);
  compute_transforms(builtin->world, nullptr, tb);
  const Bounds a = world_bounds(urn->world, ta), b = world_bounds(builtin->world, tb);
  EXPECT_NEAR(a.min.x, b.min.x, 1e-5f);
  EXPECT_NEAR(a.min.y, b.min.y, 1e-5f);
  EXPECT_NEAR(a.max.x, b.max.x, 1e-5f);
  EXPECT_NEAR(a.max.z, b.max.z, 1e-5f);
}

TEST(ProtoGl, UrnInstancesDrawExactlyAsTheBuiltInNodes) {
  HANIM_REQUIRE_GL();
  auto urn = world_from_text(kByUrn);
  auto builtin = world_from_text(kBuiltIn);
  const Image got = render(urn->world, kW, kH);
  const Image want = render(builtin->world, kW, kH);
  ASSERT_EQ(got.rgba.size(), want.rgba.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < got.rgba.size(); ++i) differ += got.rgba[i] != want.rgba[i];
  EXPECT_EQ(differ, 0u);
  // Not two blank frames: the red sphere (lit) is left of centre, the box right of it.
  const Rgb sky = at(want, 5, 5);
  EXPECT_FALSE(near(at(got, kW / 2 - 75, kH / 2), sky, 20));
  EXPECT_FALSE(near(at(got, kW / 2 + 75, kH / 2), sky, 20));
  EXPECT_GT(at(got, kW / 2 - 75, kH / 2).r, 2 * at(got, kW / 2 - 75, kH / 2).g);
}

}  // namespace
}  // namespace hanim::render
