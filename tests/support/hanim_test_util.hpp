// Helpers shared by the hanim::hanim unit tests: H-Anim 1.1 PROTO declarations to build small
// humanoid worlds in a test, and a parse that keeps the Scene alive beside its skeleton.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <string_view>

#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::test_util {

// The H-Anim 1.1 Joint, Segment, Site and Humanoid PROTOs (interfaces as in the specification,
// bodies as in the corpus worlds).
inline constexpr std::string_view kHanimProtos = R"(
PROTO Joint [
  exposedField SFVec3f center 0 0 0
  exposedField MFNode children []
  exposedField MFFloat llimit []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString name ""
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFVec3f scale 1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFInt32 skinCoordIndex []
  exposedField MFFloat skinCoordWeight []
  exposedField MFFloat stiffness [0 0 0]
  exposedField SFVec3f translation 0 0 0
  exposedField MFFloat ulimit []
] { Transform { center IS center children IS children rotation IS rotation scale IS scale
                scaleOrientation IS scaleOrientation translation IS translation } }
PROTO Segment [ exposedField SFString name "" exposedField MFNode children [] ]
  { Group { children IS children } }
PROTO Site [ exposedField SFString name "" exposedField SFVec3f translation 0 0 0
             exposedField MFNode children [] ]
  { Transform { translation IS translation children IS children } }
PROTO Humanoid [
  exposedField SFVec3f center 0 0 0
  exposedField MFNode humanoidBody []
  exposedField MFString info []
  exposedField MFNode joints []
  exposedField SFString name ""
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFVec3f scale 1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode segments []
  exposedField MFNode sites []
  exposedField SFNode skinCoord NULL
  exposedField MFNode skin []
  exposedField SFVec3f translation 0 0 0
  exposedField SFString version "1.1"
  exposedField MFNode viewpoints []
] { Transform { center IS center rotation IS rotation scale IS scale
                scaleOrientation IS scaleOrientation translation IS translation
                children [ Group { children IS humanoidBody } Group { children IS skin } ] } }
)";

// The file line of line `n` (1-based) of a body given to world().
inline std::uint32_t body_line(std::uint32_t n) {
  std::uint32_t newlines = 0;
  for (char c : kHanimProtos) newlines += c == '\n';
  return 1 + newlines + n;
}

// A parsed world and the skeletons of its humanoids; the Scene outlives the skeletons.
struct World {
  vrml::ParseResult parse;
  std::vector<SkeletonResult> skeletons;
  const Skeleton& skeleton(std::size_t i = 0) const { return skeletons.at(i).skeleton; }
};

// Parses the H-Anim PROTOs followed by `body` and builds every humanoid.
inline std::unique_ptr<World> world(std::string_view body, std::string_view name = "test.wrl") {
  auto w = std::make_unique<World>();
  std::string text = "#VRML V2.0 utf8\n";
  text += kHanimProtos;
  text += body;
  w->parse = vrml::parse_string(text, name);
  EXPECT_FALSE(vrml::has_errors(w->parse.diagnostics));
  if (w->parse.scene) w->skeletons = build_skeletons(*w->parse.scene);
  return w;
}

inline std::unique_ptr<World> world_file(const std::string& path) {
  auto w = std::make_unique<World>();
  w->parse = vrml::parse_file(path);
  if (w->parse.scene) w->skeletons = build_skeletons(*w->parse.scene);
  return w;
}

// Code names of diagnostics, for assertions.
inline std::vector<std::string> codes(const std::vector<Diagnostic>& ds) {
  std::vector<std::string> out;
  for (const Diagnostic& d : ds) out.emplace_back(code_name(d.code));
  return out;
}

inline std::string dump(const std::vector<Diagnostic>& ds) {
  std::string out;
  for (const Diagnostic& d : ds) out += std::string(code_name(d.code)) + " " + format(d) + "\n";
  return out;
}

}  // namespace hanim::test_util
