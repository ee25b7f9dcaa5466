// build_world reusing a previous World's meshes, for rebuild_world (world_update.cpp): internal
// to the render library.
#pragma once

#include <vector>

#include "hanim/render/world.hpp"

namespace hanim::render::detail {

// build_world(scene, options, nodes, out), except that each face or line set whose mesh
// `previous` (the World of the same scene, built with the same options, that a running world
// has kept current) already holds, from the same geometry node, expansion, property nodes and
// texture-coordinate need, takes that mesh (its vertex data when `previous` still has it, its
// World::mesh_ids and revision) instead of being built again. reused[i] is true for such a mesh
// of `out` (sized to out.meshes). Those meshes are what the running world made of them, not the
// scene's: the caller must not rebuild them from the changes since the load.
[[nodiscard]] Status build_world_reusing(const vrml::Scene& scene, const WorldOptions& options,
                                         const LiveFieldLookup& nodes, const World& previous,
                                         World& out, std::vector<bool>& reused);

}  // namespace hanim::render::detail
