// The viewers' world: flattened, its first humanoid found (world.hpp).
#include "hanim/viewer/world.hpp"

#include "hanim/hanim/recognize.hpp"

namespace hanim::viewer {

bool parse_usable(const vrml::ParseResult& parsed) {
  return parsed.ok() || parsed.bytes_read > 0;
}

render::Status build_loaded_world(LoadedWorld& loaded, const render::WorldOptions& options) {
  loaded.world = {};
  loaded.humanoid = nullptr;
  loaded.joints.clear();
  loaded.joint_parents.clear();
  loaded.humanoid_name.clear();
  loaded.humanoids.clear();
  loaded.world_options = options;
  render::Status s = render::build_world(*loaded.parsed.scene, options, loaded.world);
  if (!s) return s;
  loaded.humanoids = find_humanoids(*loaded.parsed.scene);
  const std::vector<HumanoidFound>& humanoids = loaded.humanoids;
  if (!humanoids.empty()) {
    loaded.humanoid = humanoids[0].node;
    loaded.joints = humanoids[0].joints;
    loaded.joint_parents = humanoids[0].joint_parents;
    loaded.humanoid_name = humanoids[0].name;
  }
  return s;
}

}  // namespace hanim::viewer
