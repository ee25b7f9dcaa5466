#include "hanim/hanim/joint_names.hpp"

#include <algorithm>
#include <string>

namespace hanim {

namespace {
constexpr StandardJoint kJoints[] = {
#include "joint_names_table.inc"
};
}  // namespace

std::span<const StandardJoint> standard_joints() {
  return kJoints;
}

const StandardJoint* find_standard_joint(std::string_view name) {
  if (name.starts_with("hanim_")) name.remove_prefix(6);
  for (const StandardJoint& j : kJoints)
    if (j.name == name || j.name_200x == name) return &j;
  return nullptr;
}

int level_of_articulation(std::span<const std::string> names) {
  bool present[std::size(kJoints)] = {};
  for (const std::string& n : names)
    if (const StandardJoint* j = find_standard_joint(n)) present[j - kJoints] = true;
  int loa = -1;
  for (int level = 0; level <= 4; ++level) {
    for (std::size_t i = 0; i < std::size(kJoints); ++i)
      if (kJoints[i].loa <= level && !present[i]) return loa;
    loa = level;
  }
  return loa;
}

}  // namespace hanim
