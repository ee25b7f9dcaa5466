// What hanim::render does with each of the 54 VRML97 node types (ISO/IEC 14772-1 clause 6), as
// one table: its role in a picture, whether build_world draws it, and how. The table is data
// walked by tests (tests/render/coverage_test.cpp: every node type once, each example world
// built without an "unsupported-node" warning, a drawn geometry gives a mesh) and written out as
// docs/NODES.md; behaviour over time (events, sensors, Scripts) is the VRML runtime's.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace hanim::render {

enum class NodeRole : std::uint8_t {
  Geometry,      // a Shape's geometry: becomes a mesh
  Property,      // a geometry's Coordinate, Color, Normal, TextureCoordinate
  Appearance,    // Appearance and what it holds (Material, textures, FontStyle)
  Grouping,      // holds children: Transform, Group, LOD, Switch, ... and Shape
  Bindable,      // Background, Fog, NavigationInfo, Viewpoint: the first is used
  Light,         // DirectionalLight, PointLight, SpotLight
  Sensor,        // nothing to draw: input and time for the runtime
  Interpolator,  // nothing to draw: animation for the runtime
  Sound,         // nothing to draw: audio, not played
  Other,         // Script, WorldInfo
};

enum class NodeDrawing : std::uint8_t {
  Drawn,      // build_world turns it into what the picture shows
  Used,       // read where it applies (a property of a drawn node, a bound node's fields)
  Partly,     // drawn, but part of what the spec asks is not (`how` says which)
  NotVisual,  // nothing of it appears in a still picture
};

struct NodeCoverage {
  std::string_view node;  // the VRML97 node type name
  NodeRole role;
  NodeDrawing drawing;
  std::string_view how;      // what is drawn or used, and what is not (one line)
  std::string_view example;  // a minimal VRML97 body using it (after the header), for tests
};

// The table, one row per standard node type, in the spec's alphabetical order. Static storage.
[[nodiscard]] std::span<const NodeCoverage> node_coverage();

[[nodiscard]] std::string_view role_name(NodeRole role);           // e.g. "geometry"
[[nodiscard]] std::string_view drawing_name(NodeDrawing drawing);  // e.g. "drawn"

}  // namespace hanim::render
