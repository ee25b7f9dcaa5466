// The H-Anim standard joint names, as data: every name of H-Anim 1.1 (the 94 joints of its
// full hierarchy) and the H-Anim 200x (ISO/IEC 19774) spellings of the same joints, each with
// the lowest level of articulation (LOA) that includes it.
#pragma once

#include <span>
#include <string_view>

namespace hanim {

struct StandardJoint {
  std::string_view name;       // H-Anim 1.1 spelling, e.g. "l_ankle"
  std::string_view name_200x;  // ISO/IEC 19774 spelling, e.g. "l_talocrural" (same if unchanged)
  // The parent in the full (LOA 4) hierarchy ("" for HumanoidRoot); at a lower LOA a joint hangs
  // from its nearest ancestor of that level.
  std::string_view parent;
  int loa;  // 0..4: the first level of articulation that has this joint
};

std::span<const StandardJoint> standard_joints();

// The table entry for a joint name in either spelling. H-Anim 1.0 files often give the DEF
// convention "hanim_l_hip" as the name; the prefix is accepted. nullptr if not standard.
const StandardJoint* find_standard_joint(std::string_view name);

// The highest LOA whose joints are all present in `names` (standard names only, either
// spelling), or -1 when not even HumanoidRoot is there.
int level_of_articulation(std::span<const std::string> names);

}  // namespace hanim
