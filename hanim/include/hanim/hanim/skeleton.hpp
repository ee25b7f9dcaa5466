// The immutable runtime skeleton of one humanoid, built from a parsed VRML97 scene.
//
// Raw data (the Scene) -> builder (build_skeleton) -> immutable runtime data (Skeleton): flat
// arrays indexed by joint, joints in depth-first order from the root so parent[j] < j, which is
// what lets forward kinematics run in one forward pass (hanim/fk.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/math.hpp"
#include "hanim/hanim/recognize.hpp"
#include "hanim/vrml/scene.hpp"

namespace hanim {

// One H-Anim Joint's rest values, exactly its VRML Transform fields (H-Anim 1.x/200x: centers
// are in the humanoid's coordinate system because joint translations are normally zero).
struct JointRest {
  Vec3 center;
  Vec3 translation;
  Quat rotation;
  Vec3 scale{1, 1, 1};
  Quat scale_orientation;
};

// Joint limits as the file gives them (H-Anim 1.1 ulimit/llimit, radians; empty when absent).
struct JointLimits {
  std::vector<float> upper;
  std::vector<float> lower;
};

struct Skeleton {
  std::string name;     // Humanoid.name
  std::string version;  // Humanoid.version ("1.0", "1.1", "2.0", ...)
  std::vector<std::string> info;
  const vrml::Node* humanoid_node = nullptr;  // the Humanoid instance (owned by the Scene)
  int level_of_articulation = -1;  // 0..4 by the standard tables (hanim/joint_names.hpp), -1: none

  // Per joint, all of size joint_count().
  std::vector<std::string> joint_names;  // name field, or DEF name when empty; unique
  std::vector<int> parents;              // -1 for the root; parents[j] < j
  std::vector<JointRest> rest;
  std::vector<JointLimits> limits;
  std::vector<bool> standard_name;             // name found in the H-Anim tables
  std::vector<const vrml::Node*> joint_nodes;  // the Joint instances (owned by the Scene)

  // The humanoid's own Transform (H-Anim 1.1/200x Humanoid has translation, rotation, ...),
  // applied to every joint's model matrix. Identity for H-Anim 1.0 humanoids without one.
  JointRest humanoid_transform;

  // Segments and Sites attached to each joint: CSR layout, the nodes of joint j are
  // segments[segment_begin[j] .. segment_begin[j + 1]).
  std::vector<std::uint32_t> segment_begin;
  std::vector<const vrml::Node*> segments;
  std::vector<std::string> segment_names;
  std::vector<std::uint32_t> site_begin;
  std::vector<const vrml::Node*> sites;
  std::vector<std::string> site_names;

  std::size_t joint_count() const { return joint_names.size(); }
  int find_joint(std::string_view joint_name) const;  // -1 if none
  std::size_t segment_count(std::size_t joint) const {
    return segment_begin[joint + 1] - segment_begin[joint];
  }
  std::size_t site_count(std::size_t joint) const {
    return site_begin[joint + 1] - site_begin[joint];
  }
};

struct [[nodiscard]] SkeletonResult {
  Skeleton skeleton;
  std::vector<Diagnostic> diagnostics;  // name the joint; positions from the joint's node
  bool ok = false;                      // false: nothing usable (no joints)
};

// Builds the skeleton of one recognised humanoid. Bad values (NaN, zero rotation axes) are
// replaced by neutral ones with a diagnostic; duplicate names are made unique ("name#2"); a
// missing HumanoidRoot is reported and the first root used. `file` names the world in
// diagnostics. The Skeleton keeps pointers into the Scene: it must outlive the Skeleton.
SkeletonResult build_skeleton(const HumanoidFound& humanoid, const std::string& file = {});

// Every humanoid of a scene, each built, in file order; empty when the scene has none.
std::vector<SkeletonResult> build_skeletons(const vrml::Scene& scene);

}  // namespace hanim
