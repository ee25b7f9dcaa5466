// A world as the viewers hold it: parsed, flattened for drawing, its humanoids found.
// GL-free and print-free: the caller parses (from a file or from bytes), reports the diagnostics
// its own way, and uploads the World to its renderer.
#pragma once

#include <string>
#include <vector>

#include "hanim/hanim/recognize.hpp"
#include "hanim/render/world.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::viewer {

struct LoadedWorld {
  vrml::ParseResult parsed;  // the caller's parse; `world` and the node pointers refer into it
  render::World world;
  render::WorldOptions world_options;     // what `world` was built with (to build it again)
  const vrml::Node* humanoid = nullptr;   // the first humanoid, if any
  std::vector<const vrml::Node*> joints;  // of the first humanoid
  std::vector<int> joint_parents;
  std::string humanoid_name;
  std::vector<HumanoidFound> humanoids;  // every humanoid, in file order (a scene's several)
};

// Whether a parse can be drawn at all: false when it had errors and read nothing.
[[nodiscard]] bool parse_usable(const vrml::ParseResult& parsed);

// Flattens loaded.parsed (its scene must be set) into loaded.world with `options` (kept in
// loaded.world_options) and finds its
// first humanoid. Returns build_world's status; the world's warnings are in
// loaded.world.warnings for the caller to report.
[[nodiscard]] render::Status build_loaded_world(LoadedWorld& loaded,
                                                const render::WorldOptions& options);

}  // namespace hanim::viewer
