#include "hanim/hanim/retarget.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string_view>

#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/joint_names.hpp"

namespace hanim {

namespace {

// A role is the body part a BVH joint stands for; it names the H-Anim joints that may take it,
// in order of preference (the first present in the target and still free wins). Several BVH
// joints may share a role (a spine of four joints), each taking the next free candidate.
struct Role {
  std::string_view name;
  std::vector<std::string_view> candidates;
};

const std::vector<Role>& roles() {
  static const std::vector<Role> r = [] {
    std::vector<Role> v = {
        {"root", {"HumanoidRoot"}},
        {"spine",
         {"vl5", "vl4", "vl3", "vl2", "vl1", "vt12", "vt11", "vt10", "vt9", "vt8", "vt7", "vt6",
          "vt5", "vt4", "vt3", "vt2", "vt1"}},
        {"neck", {"vc7", "vc6", "vc5", "vc4", "vc3", "vc2", "vc1"}},
        {"head", {"skullbase"}},
    };
    for (std::string_view s : {"l", "r"}) {
      auto add = [&](const char* role, std::vector<const char*> names) {
        Role x{};
        static std::vector<std::string> storage;  // stable names for the string_views
        storage.reserve(512);
        storage.push_back(std::string(s) + "_" + role);
        x.name = storage.back();
        for (const char* n : names) {
          storage.push_back(std::string(s) + "_" + n);
          x.candidates.push_back(storage.back());
        }
        v.push_back(x);
      };
      add("hip", {"hip"});
      add("knee", {"knee"});
      add("ankle", {"ankle"});
      add("toe", {"midtarsal", "metatarsal"});
      add("clavicle", {"sternoclavicular"});
      add("shoulder", {"shoulder"});
      add("elbow", {"elbow"});
      add("wrist", {"wrist"});
      for (const char* f : {"thumb", "index", "middle", "ring", "pinky"})
        for (int k = 1; k <= 3; ++k) {
          std::string n = std::string(f) + std::to_string(k);
          add(n.c_str(), {n.c_str()});
        }
    }
    return v;
  }();
  return r;
}

// BVH joint name (after any "namespace:" prefix) -> role, per rig. "%" and "$" stand for the
// side, written the rig's way (role_of).
struct Rig {
  std::string_view name;
  std::vector<std::pair<std::string_view, std::string_view>> joints;
};

const std::vector<Rig>& rigs() {
  static const std::vector<Rig> r = {
      // CMU (cgspeed conversion), Mixamo, and the many rigs that copy their names.
      {"cmu",
       {{"Hips", "root"},
        {"LowerBack", "spine"},
        {"Spine", "spine"},
        {"Spine1", "spine"},
        {"Spine2", "spine"},
        {"Spine3", "spine"},
        {"Chest", "spine"},
        {"Neck", "neck"},
        {"Neck1", "neck"},
        {"Head", "head"},
        {"%UpLeg", "%hip"},
        {"%Leg", "%knee"},
        {"%Foot", "%ankle"},
        {"%ToeBase", "%toe"},
        {"%Shoulder", "%clavicle"},
        {"%Arm", "%shoulder"},
        {"%ForeArm", "%elbow"},
        {"%Hand", "%wrist"},
        {"%HandThumb1", "%thumb1"},
        {"%HandThumb2", "%thumb2"},
        {"%HandThumb3", "%thumb3"},
        {"%HandIndex1", "%index1"},
        {"%HandIndex2", "%index2"},
        {"%HandIndex3", "%index3"},
        {"%HandMiddle1", "%middle1"},
        {"%HandMiddle2", "%middle2"},
        {"%HandMiddle3", "%middle3"},
        {"%HandRing1", "%ring1"},
        {"%HandRing2", "%ring2"},
        {"%HandRing3", "%ring3"},
        {"%HandPinky1", "%pinky1"},
        {"%HandPinky2", "%pinky2"},
        {"%HandPinky3", "%pinky3"}}},
      // Bandai Namco Research Motiondataset.
      {"bandai",
       {{"Hips", "root"},
        {"Spine", "spine"},
        {"Chest", "spine"},
        {"Neck", "neck"},
        {"Head", "head"},
        {"Shoulder_%", "%clavicle"},
        {"UpperArm_%", "%shoulder"},
        {"LowerArm_%", "%elbow"},
        {"Hand_%", "%wrist"},
        {"UpperLeg_%", "%hip"},
        {"LowerLeg_%", "%knee"},
        {"Foot_%", "%ankle"},
        {"Toes_%", "%toe"}}},
      // Perfume (and the older Biovision names: Collar / Shoulder / Elbow / Wrist, Hip / Knee).
      {"perfume",
       {{"Hips", "root"},
        {"Chest", "spine"},
        {"Chest2", "spine"},
        {"Chest3", "spine"},
        {"Chest4", "spine"},
        {"Neck", "neck"},
        {"Head", "head"},
        {"%Collar", "%clavicle"},
        {"%Shoulder", "%shoulder"},
        {"%Elbow", "%elbow"},
        {"%Wrist", "%wrist"},
        {"%Hip", "%hip"},
        {"%Knee", "%knee"},
        {"%Ankle", "%ankle"},
        {"%Toe", "%toe"}}},
      // Unity's humanoid bones and VRM's (HumanBodyBones: UpperArm, LowerArm, UpperLeg, ...).
      {"unity",
       {{"Hips", "root"},
        {"Spine", "spine"},
        {"Chest", "spine"},
        {"UpperChest", "spine"},
        {"Neck", "neck"},
        {"Head", "head"},
        {"%Shoulder", "%clavicle"},
        {"%UpperArm", "%shoulder"},
        {"%LowerArm", "%elbow"},
        {"%Hand", "%wrist"},
        {"%UpperLeg", "%hip"},
        {"%LowerLeg", "%knee"},
        {"%Foot", "%ankle"},
        {"%Toes", "%toe"}}},
      // The example in Biovision's own description of the format, and the files copied from it.
      {"biovision",
       {{"Hips", "root"},
        {"Chest", "spine"},
        {"Neck", "neck"},
        {"Head", "head"},
        {"%Collar", "%clavicle"},
        {"%UpArm", "%shoulder"},
        {"%LowArm", "%elbow"},
        {"%Hand", "%wrist"},
        {"%UpLeg", "%hip"},
        {"%LowLeg", "%knee"},
        {"%Foot", "%ankle"}}},
      // Poser, Second Life, DAZ's classic names, MakeHuman exports: the side a lowercase prefix.
      {"poser", {{"hip", "root"},         {"abdomen", "spine"},   {"chest", "spine"},
                 {"neck", "neck"},        {"head", "head"},       {"$Collar", "%clavicle"},
                 {"$Shldr", "%shoulder"}, {"$ForeArm", "%elbow"}, {"$Hand", "%wrist"},
                 {"$Thigh", "%hip"},      {"$Shin", "%knee"},     {"$Foot", "%ankle"},
                 {"$Toe", "%toe"},        {"$Thumb1", "%thumb1"}, {"$Thumb2", "%thumb2"},
                 {"$Thumb3", "%thumb3"},  {"$Index1", "%index1"}, {"$Index2", "%index2"},
                 {"$Index3", "%index3"},  {"$Mid1", "%middle1"},  {"$Mid2", "%middle2"},
                 {"$Mid3", "%middle3"},   {"$Ring1", "%ring1"},   {"$Ring2", "%ring2"},
                 {"$Ring3", "%ring3"},    {"$Pinky1", "%pinky1"}, {"$Pinky2", "%pinky2"},
                 {"$Pinky3", "%pinky3"}}},
  };
  return r;
}

// Names compare without case: exporters write one rig's names "LeftUpperArm" or "leftUpperArm".
bool same_name(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view strip_namespace(std::string_view n) {
  auto colon = n.rfind(':');
  return colon == std::string_view::npos ? n : n.substr(colon + 1);
}

// The role of a BVH joint name under a rig, or "" (any case; for '%' the side is the prefix
// "Left"/"Right" or the suffix "L"/"R", as the pattern says; for '$' the prefix "l"/"r").
std::string role_of(const Rig& rig, std::string_view bvh_name) {
  std::string_view n = strip_namespace(bvh_name);
  for (const auto& [pattern, role] : rig.joints) {
    auto pct = pattern.find_first_of("%$");
    if (pct == std::string_view::npos) {
      if (same_name(n, pattern)) return std::string(role);
      continue;
    }
    const bool lower = pattern[pct] == '$', prefix = pct == 0;
    for (auto [side, tag] : {std::pair{"l_", lower    ? "l"
                                             : prefix ? "Left"
                                                      : "L"},
                             {"r_", lower    ? "r"
                                    : prefix ? "Right"
                                             : "R"}}) {
      std::string full(pattern);
      full.replace(pct, 1, tag);
      if (same_name(n, full)) {
        std::string r(role);
        r.replace(r.find('%'), 1, side);
        return r;
      }
    }
  }
  return {};
}

Quat from_to(Vec3 a, Vec3 b) {
  a = normalize(a);
  b = normalize(b);
  float d = dot(a, b);
  if (d < -0.999999f) {
    // Opposite: half a turn about any axis perpendicular to a.
    Vec3 axis = cross(a, {1, 0, 0});
    if (length(axis) < 1e-3f) axis = cross(a, {0, 1, 0});
    return quat_from_axis_angle(axis, float(M_PI));
  }
  Vec3 c = cross(a, b);
  return normalize(Quat(1 + d, c.x, c.y, c.z));
}

// Rotation taking the orthonormal frame of (up, left) in one skeleton onto another's.
Quat frame_to_frame(Vec3 up_a, Vec3 left_a, Vec3 up_b, Vec3 left_b) {
  Quat q1 = from_to(up_a, up_b);
  Vec3 l = rotate(q1, left_a);
  // Remove the up component and turn about up so the left vectors agree.
  Vec3 u = normalize(up_b);
  Vec3 la = normalize(l - u * dot(l, u)), lb = normalize(left_b - u * dot(left_b, u));
  if (length(la) < 1e-6f || length(lb) < 1e-6f) return q1;
  float angle = std::atan2(dot(cross(la, lb), u), dot(la, lb));
  return quat_from_axis_angle(u, angle) * q1;
}

std::vector<Vec3> bvh_rest_positions(const BvhSkeleton& s) {
  std::vector<Vec3> p(s.joints.size());
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const int parent = s.joints[j].parent;
    p[j] = s.joints[j].offset + (parent >= 0 ? p[parent] : Vec3{});
  }
  return p;
}

bool is_descendant(const std::vector<int>& parents, int j, int ancestor) {
  for (; j >= 0; j = parents[j])
    if (j == ancestor) return true;
  return false;
}

// Pairing by the skeleton's shape, for rigs no name table knows (3ds Max Biped, Unreal, Daz,
// Rigify, Kinect ...): the legs are the first mirror pair of limbs below the root, the arms the
// first mirror pair up the spine from there, and the joints along each limb are placed by its
// two longest consecutive bones (thigh and shin, upper arm and forearm). Sides come from the
// names' side tokens, else from where the toes point, else from the BVH convention (facing +Z
// with Y up, -Y with Z up). Fingers are left to follow the wrist.

// A joint name's words, lower case: split at anything not a letter or digit and where a lower
// case letter or a digit meets an upper case one ("lShldr" -> l shldr, "thigh.L" -> thigh l,
// "Bip01 L Thigh" -> bip01 l thigh, "HipLeft" -> hip left).
std::vector<std::string> name_words(std::string_view n) {
  std::vector<std::string> words;
  std::string w;
  auto flush = [&] {
    if (!w.empty()) words.push_back(std::move(w));
    w.clear();
  };
  for (std::size_t i = 0; i < n.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(n[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (std::isupper(c) && i > 0 &&
        (std::islower(static_cast<unsigned char>(n[i - 1])) ||
         std::isdigit(static_cast<unsigned char>(n[i - 1]))))
      flush();
    w.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return words;
}

// -1 for a left-side name, +1 for a right-side one, 0 when the name does not say.
int name_side(std::string_view n) {
  for (const std::string& w : name_words(strip_namespace(n))) {
    if (w == "l" || w == "left" || w == "lft") return -1;
    if (w == "r" || w == "right" || w == "rt" || w == "rgt") return 1;
  }
  return 0;
}

struct Shape {
  std::vector<Vec3> rest;
  std::vector<std::vector<int>> children;
  std::vector<int> size;  // joints in the subtree
  // Along each joint's heaviest path (down the child with the most joints, the first of
  // equals): the next joint (-1 at a leaf), the joints on it, its last joint, the joint's bone
  // (to the next joint, or at a leaf to its first End Site, 0 without one) and the bones' sum.
  // Computed once, so that a skeleton of any size is paired in linear time.
  std::vector<int> next, path_len, path_end;
  std::vector<float> bone, path_reach;

  explicit Shape(const BvhSkeleton& s) {
    const std::size_t n = s.joints.size();
    rest = bvh_rest_positions(s);
    children.resize(n);
    size.assign(n, 1);
    for (std::size_t j = 1; j < n; ++j)
      if (s.joints[j].parent >= 0) children[s.joints[j].parent].push_back(static_cast<int>(j));
    for (std::size_t j = n; j-- > 1;)  // parents precede children
      if (s.joints[j].parent >= 0) size[s.joints[j].parent] += size[j];
    std::vector<float> end_site(n, 0.0f);
    std::vector<bool> has_end(n, false);
    for (const BvhEndSite& e : s.end_sites)
      if (e.parent >= 0 && static_cast<std::size_t>(e.parent) < n && !has_end[e.parent]) {
        has_end[e.parent] = true;
        end_site[e.parent] = length(e.offset);
      }
    next.assign(n, -1);
    path_len.assign(n, 1);
    path_end.resize(n);
    bone.assign(n, 0.0f);
    path_reach.assign(n, 0.0f);
    for (std::size_t j = n; j-- > 0;) {
      for (int c : children[j])
        if (next[j] < 0 || size[c] > size[next[j]]) next[j] = c;
      const int x = next[j];
      path_len[j] = x < 0 ? 1 : 1 + path_len[x];
      path_end[j] = x < 0 ? static_cast<int>(j) : path_end[x];
      bone[j] = x < 0 ? end_site[j] : length(rest[x] - rest[j]);
      path_reach[j] = bone[j] + (x < 0 ? 0.0f : path_reach[x]);
    }
  }

  // The heaviest path from j, j first.
  std::vector<int> path(int j) const {
    std::vector<int> p{j};
    while (next[j] >= 0) p.push_back(j = next[j]);
    return p;
  }

  std::vector<float> bones(const std::vector<int>& p) const {
    std::vector<float> b;
    for (int j : p) b.push_back(bone[j]);
    return b;
  }

  // From joint `from` along c's heaviest path to its end.
  float reach(int from, int c) const { return length(rest[c] - rest[from]) + path_reach[c]; }

  // Children c1 and c2 of b look like a left and right limb: about as many joints (a prop or
  // twist joint on one side allowed), paths of three or more joints about as long, ending apart.
  bool mirror(int b, int c1, int c2) const {
    if (std::abs(size[c1] - size[c2]) > std::max(2, std::max(size[c1], size[c2]) / 4)) return false;
    if (path_len[c1] < 3 || path_len[c2] < 3) return false;
    const float l1 = reach(b, c1), l2 = reach(b, c2);
    if (!(l1 > 0) || std::abs(l1 - l2) > 0.15f * std::max(l1, l2)) return false;
    return length(rest[path_end[c1]] - rest[path_end[c2]]) > 0.05f * l1;
  }

  // The best pair of mirror limbs among the children of b (the closest in joints, then in
  // reach), as (c1, c2) in file order, or (-1, -1). Only the first 16 children with paths of
  // three joints or more are compared: a body has a few limbs at a joint, and a file with
  // thousands of children must not cost their square.
  std::pair<int, int> limbs_at(int b) const {
    std::vector<int> c;
    for (int k : children[b])
      if (path_len[k] >= 3 && c.size() < 16) c.push_back(k);
    std::pair<int, int> best{-1, -1};
    std::pair<int, float> best_gap{0, 0.0f};
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t k = i + 1; k < c.size(); ++k) {
        if (!mirror(b, c[i], c[k])) continue;
        const std::pair<int, float> gap{std::abs(size[c[i]] - size[c[k]]),
                                        std::abs(reach(b, c[i]) - reach(b, c[k]))};
        if (best.first < 0 || gap < best_gap) best = {c[i], c[k]}, best_gap = gap;
      }
    return best;
  }

  // The middle joint of a limb's path (knee or elbow): the last joint, counted from the hand or
  // foot end, whose bone and whose parent's bone are both long (at least half the path's
  // longest), with a joint after it (the ankle or wrist). A foot, toe or hand is shorter, and
  // the hand may end the path with a long End Site. -1 when there is none: not a limb.
  static int middle(const std::vector<float>& b) {
    if (b.size() < 3) return -1;
    const float longest = *std::max_element(b.begin(), b.end());
    for (std::size_t k = b.size() - 2; k >= 1; --k)
      if (b[k] >= 0.5f * longest && b[k - 1] >= 0.5f * longest) return static_cast<int>(k);
    return -1;
  }
};

// Roles ("root", "spine", "l_hip" ...) of the BVH joints by shape; all empty when no humanoid
// shape is found. `posed`: the joints' positions in a frame of the motion (or empty).
std::vector<std::string> roles_by_shape(const BvhSkeleton& source, const std::vector<Vec3>& posed,
                                        bool& sides_by_name) {
  const std::size_t n = source.joints.size();
  std::vector<std::string> role(n);
  if (n < 7) return role;
  const Shape sh(source);
  const std::vector<Vec3>& at = posed.size() == n ? posed : sh.rest;
  // The legs: the first joint from the root (breadth first) with a mirror pair of children and
  // a third child, the upper body; or, when the legs are its only children, the heaviest other
  // child of the nearest ancestor that has one (a rig whose hips and spine hang side by side
  // from a root joint).
  int hips = -1, spine = -1;
  std::pair<int, int> legs{-1, -1};
  std::vector<int> queue{0};
  auto heaviest_other = [&](int b, int not1, int not2) {
    int h = -1;
    for (int c : sh.children[b])
      if (c != not1 && c != not2 && (h < 0 || sh.size[c] > sh.size[h])) h = c;
    return h;
  };
  for (std::size_t q = 0; q < queue.size() && hips < 0; ++q) {
    const int b = queue[q];
    legs = sh.limbs_at(b);
    if (legs.first >= 0) {
      spine = heaviest_other(b, legs.first, legs.second);
      for (int c = b, a = source.joints[b].parent; spine < 0 && a >= 0;
           c = a, a = source.joints[a].parent)
        spine = heaviest_other(a, c, -1);
      if (spine >= 0) hips = b;
    }
    for (int c : sh.children[b]) queue.push_back(c);
  }
  if (hips < 0) return role;
  // The arms: the first joint up the spine (the heaviest path) with a mirror pair of children.
  int chest = -1;
  std::pair<int, int> arms{-1, -1};
  std::vector<int> torso;
  for (int j : sh.path(spine)) {
    torso.push_back(j);
    arms = sh.limbs_at(j);
    if (arms.first >= 0) {
      chest = j;
      break;
    }
  }
  if (chest < 0) return role;

  auto chain = [&](int c) {
    const std::vector<int> p = sh.path(c);
    return std::pair{p, Shape::middle(sh.bones(p))};
  };
  auto [leg1, knee1] = chain(legs.first);
  auto [leg2, knee2] = chain(legs.second);
  auto [arm1, elbow1] = chain(arms.first);
  auto [arm2, elbow2] = chain(arms.second);
  if (knee1 < 1 || knee2 < 1 || elbow1 < 1 || elbow2 < 1) return role;

  // Left and right: by the names' side words, else by where the figure faces in `at` (the
  // first frame's positions when the motion is known: a rig's rest pose need not stand).
  const Vec3 up = normalize(at[chest] - at[hips]);
  Vec3 forward{};
  for (auto [p, k] : {std::pair{&leg1, knee1}, std::pair{&leg2, knee2}})
    if (static_cast<std::size_t>(k) + 2 < p->size())
      forward = forward + (at[(*p)[k + 2]] - at[(*p)[k + 1]]);  // ankle -> toe
  forward = forward - up * dot(forward, up);
  if (!(length(forward) > 1e-3f * length(at[chest] - at[hips])))
    forward = std::abs(up.y) >= std::abs(up.z) ? Vec3{0, 0, 1} : Vec3{0, -1, 0};
  const Vec3 left = cross(up, forward);
  auto named_side = [&](const std::vector<int>& p) {
    int v = 0;
    for (int j : p) v += name_side(source.joints[j].name);
    return v;
  };
  // True when the first of a pair is the left limb (by the joints before the middle ones: the
  // hips, the shoulders).
  auto first_is_left = [&](const std::vector<int>& p1, int k1, const std::vector<int>& p2, int k2) {
    const int s1 = named_side(p1), s2 = named_side(p2);
    if (s1 < 0 && s2 > 0) return true;
    if (s1 > 0 && s2 < 0) return false;
    return dot(at[p1[k1 - 1]] - at[p2[k2 - 1]], left) > 0;
  };
  const bool legs_l = first_is_left(leg1, knee1, leg2, knee2);
  const bool arms_l = first_is_left(arm1, elbow1, arm2, elbow2);
  sides_by_name =
      named_side(leg1) * named_side(leg2) < 0 && named_side(arm1) * named_side(arm2) < 0;

  role[hips] = "root";
  for (int j : torso) role[j] = "spine";
  const int neck = heaviest_other(chest, arms.first, arms.second);
  if (neck >= 0) {
    // The head: the joint named so, else the last (a head-top joint turns with the head), or
    // the parent of leaves side by side (eyes, jaw); the joints before it are the neck.
    const std::vector<int> p = sh.path(neck);
    std::size_t head = p.size();
    for (std::size_t i = 0; i < p.size() && head == p.size(); ++i) {
      const std::vector<std::string> w = name_words(strip_namespace(source.joints[p[i]].name));
      if (std::find(w.begin(), w.end(), "head") != w.end()) head = i;
    }
    if (head == p.size()) {
      head = p.size() - 1;  // a head top joint turns with the head
      const int up = p.size() > 1 ? p[head - 1] : -1;
      if (up >= 0 && sh.children[up].size() >= 2 &&
          sh.size[up] == 1 + static_cast<int>(sh.children[up].size()))
        --head;  // leaves side by side (eyes, jaw): their parent is the head
    }
    for (std::size_t i = 0; i < head; ++i) role[p[i]] = "neck";
    role[p[head]] = "head";
  }
  auto leg = [&](const std::vector<int>& p, int k, const std::string& side) {
    role[p[k - 1]] = side + "_hip";
    role[p[k]] = side + "_knee";
    role[p[k + 1]] = side + "_ankle";
    if (static_cast<std::size_t>(k) + 2 < p.size()) role[p[k + 2]] = side + "_toe";
  };
  auto arm = [&](const std::vector<int>& p, int k, const std::string& side) {
    if (k >= 2) role[p[k - 2]] = side + "_clavicle";
    role[p[k - 1]] = side + "_shoulder";
    role[p[k]] = side + "_elbow";
    role[p[k + 1]] = side + "_wrist";
  };
  leg(leg1, knee1, legs_l ? "l" : "r");
  leg(leg2, knee2, legs_l ? "r" : "l");
  arm(arm1, elbow1, arms_l ? "l" : "r");
  arm(arm2, elbow2, arms_l ? "r" : "l");
  return role;
}

}  // namespace

RigMapping map_rig(const BvhSkeleton& source, const Skeleton& target, const Clip* motion) {
  RigMapping m;
  const std::size_t nt = target.joint_count(), ns = source.joints.size();
  m.source_of.assign(nt, -1);

  // The same skeleton (skeleton_from_bvh, or a BVH written from our own figure).
  bool same = nt == ns && ns > 0;
  for (std::size_t j = 0; same && j < ns; ++j)
    same = source.joints[j].name == target.joint_names[j] &&
           source.joints[j].parent == target.parents[j];
  if (same) {
    m.rig = "same";
    for (std::size_t j = 0; j < nt; ++j) m.source_of[j] = static_cast<int>(j);
    return m;
  }

  // Roles of each BVH joint under the best rig; BVH files with H-Anim names map to themselves.
  std::vector<std::string> role(ns);
  int best = 0;
  for (std::size_t j = 0; j < ns; ++j)
    if (const StandardJoint* sj = find_standard_joint(strip_namespace(source.joints[j].name))) {
      role[j] = "=" + std::string(sj->name);
      ++best;
    }
  if (best > 0) m.rig = "hanim";
  for (const Rig& rig : rigs()) {
    std::vector<std::string> r(ns);
    int score = 0;
    for (std::size_t j = 0; j < ns; ++j)
      score += !(r[j] = role_of(rig, source.joints[j].name)).empty();
    if (score > best) {
      best = score;
      role = std::move(r);
      m.rig = std::string(rig.name);
    }
  }

  // Pairs the target's joints by `roles`; true when the root and four limbs are paired.
  auto assign = [&](const std::vector<std::string>& by) {
    std::fill(m.source_of.begin(), m.source_of.end(), -1);
    std::vector<bool> taken(nt, false);
    for (std::size_t j = 0; j < ns; ++j) {
      if (by[j].empty()) continue;
      std::vector<std::string_view> cands;
      if (by[j][0] == '=') {
        // An H-Anim name: itself first; a spine joint may also take another vertebra the target
        // has (Nancy's vl1 drives a figure's vl5).
        const std::string_view own = std::string_view(by[j]).substr(1);
        cands.push_back(own);
        const char* family = own.starts_with("vl") || own.starts_with("vt") ? "spine"
                             : own.starts_with("vc")                        ? "neck"
                                                                            : nullptr;
        for (const Role& r : roles())
          if (family && r.name == family)
            cands.insert(cands.end(), r.candidates.begin(), r.candidates.end());
      } else {
        for (const Role& r : roles())
          if (r.name == by[j]) cands = r.candidates;
      }
      for (std::string_view c : cands) {
        int t = -1;
        for (std::size_t k = 0; k < nt && t < 0; ++k) {
          const StandardJoint* sj = find_standard_joint(target.joint_names[k]);
          if (target.joint_names[k] == c || (sj && sj->name == c)) t = static_cast<int>(k);
        }
        if (t >= 0 && !taken[t]) {
          taken[t] = true;
          m.source_of[t] = static_cast<int>(j);
          break;
        }
      }
    }
    // Useful only with the root and the four limbs.
    int limbs = 0;
    for (const char* n :
         {"l_hip", "r_hip", "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_knee", "r_knee"}) {
      int t = target.find_joint(n);
      if (t < 0)
        for (std::size_t k = 0; k < nt && t < 0; ++k)
          if (const StandardJoint* sj = find_standard_joint(target.joint_names[k]);
              sj && sj->name == n)
            t = static_cast<int>(k);
      limbs += t >= 0 && m.source_of[t] >= 0;
    }
    return nt > 0 && m.source_of[0] >= 0 && limbs >= 4;
  };
  if (assign(role)) return m;
  // No name table pairs the limbs: by the skeleton's shape, facing as in the first frame.
  std::vector<Vec3> posed;
  if (motion && motion->frame_count > 0 && motion->joint_count() == ns &&
      motion->rotations.size() >= ns && !motion->root_translation.empty()) {
    posed.resize(ns);
    std::vector<Quat> world(ns);
    const Quat* q = motion->frame_rotations(0);
    for (std::size_t j = 0; j < ns; ++j) {
      const int p = source.joints[j].parent;
      const Vec3 t = j == 0 ? motion->root_translation[0]
                            : (motion->translations.size() >= ns ? motion->translations[j]
                                                                 : source.joints[j].offset);
      world[j] = p >= 0 ? world[p] * q[j] : q[j];
      posed[j] = p >= 0 ? posed[p] + rotate(world[p], t) : t;
    }
  }
  if (assign(roles_by_shape(source, posed, m.sides_by_name))) {
    m.rig = "shape";
    return m;
  }
  m.rig.clear();
  std::fill(m.source_of.begin(), m.source_of.end(), -1);
  return m;
}

Skeleton skeleton_from_bvh(const BvhSkeleton& source, const std::string& name) {
  Skeleton s;
  s.name = name;
  s.version = "2.0";
  const std::vector<Vec3> rest = bvh_rest_positions(source);
  for (std::size_t j = 0; j < source.joints.size(); ++j) {
    s.joint_names.push_back(source.joints[j].name);
    s.parents.push_back(source.joints[j].parent);
    JointRest r;
    r.center = rest[j];
    s.rest.push_back(r);
    s.limits.emplace_back();
    s.standard_name.push_back(find_standard_joint(source.joints[j].name) != nullptr);
    s.joint_nodes.push_back(nullptr);
  }
  s.segment_begin.assign(source.joints.size() + 1, 0);
  s.site_begin.assign(1, 0);
  for (std::size_t j = 0; j < source.joints.size(); ++j) {
    std::uint32_t sites = s.site_begin.back();
    for (const BvhEndSite& e : source.end_sites) sites += e.parent == static_cast<int>(j);
    s.site_begin.push_back(sites);
  }
  s.sites.assign(s.site_begin.back(), nullptr);
  for (std::size_t j = 0; j < source.joints.size(); ++j)
    for (const BvhEndSite& e : source.end_sites)
      if (e.parent == static_cast<int>(j)) s.site_names.push_back(source.joints[j].name + "_end");
  s.level_of_articulation = level_of_articulation(s.joint_names);
  return s;
}

RetargetResult retarget(const BvhSkeleton& source, const Clip& clip, const Skeleton& target) {
  RetargetResult out;
  out.mapping = map_rig(source, target, &clip);
  RigMapping& m = out.mapping;
  const std::size_t ns = source.joints.size(), nt = target.joint_count();
  if (m.rig.empty() || clip.joint_count() != ns) {
    out.diagnostics.push_back(
        {Severity::Error,
         clip.joint_count() != ns ? ErrorCode::ClipMismatch : ErrorCode::MappingUnknownRig, "", 0,
         0,
         std::string(message_text(clip.joint_count() != ns ? ErrorCode::ClipMismatch
                                                           : ErrorCode::MappingUnknownRig)) +
             ": the BVH skeleton's joints (" + (ns ? source.joints[0].name : std::string("none")) +
             ", ...) match no rig table, nor the layout of a humanoid's limbs"});
    return out;
  }
  std::vector<int> sparents(ns);
  for (std::size_t j = 0; j < ns; ++j) sparents[j] = source.joints[j].parent;
  const std::vector<Vec3> srest = bvh_rest_positions(source);

  // Target rest: positions and world rotations.
  FkSetup setup = make_fk_setup(target);
  std::vector<Mat4> tmodel(nt);
  // The rest pose of the skeleton the setup was made from: the sizes match.
  (void)compute_model_matrices(setup, Pose::rest(target), tmodel);
  std::vector<Vec3> trest(nt);
  joint_positions(setup, tmodel, trest);
  std::vector<Quat> trest_world(nt);
  for (std::size_t j = 0; j < nt; ++j)
    trest_world[j] = target.parents[j] >= 0
                         ? trest_world[target.parents[j]] * target.rest[j].rotation
                         : target.rest[j].rotation;

  auto target_index = [&](const char* n) {
    for (std::size_t k = 0; k < nt; ++k) {
      const StandardJoint* sj = find_standard_joint(target.joint_names[k]);
      if (target.joint_names[k] == n || (sj && sj->name == n)) return static_cast<int>(k);
    }
    return -1;
  };

  // Scale: the ratio of leg lengths (hip to ankle), else of rest heights.
  auto height = [](const std::vector<Vec3>& p) {
    float lo = 1e30f, hi = -1e30f;
    for (const Vec3& v : p) lo = std::min(lo, v.y), hi = std::max(hi, v.y);
    return p.empty() ? 0.0f : hi - lo;
  };
  m.scale = 1;
  if (m.rig != "same") {
    float ratio = 0;
    for (const char* side : {"l", "r"}) {
      int th = target_index((std::string(side) + "_hip").c_str());
      int ta = target_index((std::string(side) + "_ankle").c_str());
      if (th >= 0 && ta >= 0 && m.source_of[th] >= 0 && m.source_of[ta] >= 0) {
        float lt = length(trest[ta] - trest[th]);
        float ls = length(srest[m.source_of[ta]] - srest[m.source_of[th]]);
        if (ls > 0 && lt > 0) ratio = lt / ls;
      }
    }
    if (ratio == 0 && height(srest) > 0) ratio = height(trest) / height(srest);
    if (ratio > 0) m.scale = ratio;
  }

  // Rest corrections per paired joint: H-Anim bone onto BVH bone, in the BVH's rest pose.
  std::vector<Quat> correction(nt);
  for (std::size_t h = 0; h < nt; ++h) {
    const int b = m.source_of[h];
    // Corrections compose down the chain so a limb inherits the twist of the body above it (a
    // rig facing -Z turns its feet round too): unpaired joints pass their parent's on.
    const Quat inherited = target.parents[h] >= 0 ? correction[target.parents[h]] : Quat{};
    if (m.rig == "same") continue;
    if (b < 0) {
      correction[h] = inherited;
      continue;
    }
    if (h == 0) {
      // The root: up (towards the first paired spine joint; by shape it may hang beside the
      // hips rather than below them) and left (right hip -> left hip).
      int spine = -1;
      for (std::size_t k = 1; k < nt && spine < 0; ++k)
        if (m.source_of[k] >= 0 &&
            (m.rig == "shape" || is_descendant(sparents, m.source_of[k], b))) {
          const StandardJoint* sj = find_standard_joint(target.joint_names[k]);
          if (sj && (sj->name[0] == 'v' || sj->name == "skullbase")) spine = static_cast<int>(k);
        }
      int lh = target_index("l_hip"), rh = target_index("r_hip");
      Vec3 up_t{0, 1, 0}, up_s{0, 1, 0}, left_t{1, 0, 0}, left_s{1, 0, 0};
      if (spine >= 0) {
        up_t = trest[spine] - trest[h];
        up_s = srest[m.source_of[spine]] - srest[b];
      }
      if (lh >= 0 && rh >= 0 && m.source_of[lh] >= 0 && m.source_of[rh] >= 0) {
        left_t = trest[lh] - trest[rh];
        left_s = srest[m.source_of[lh]] - srest[m.source_of[rh]];
      }
      correction[h] = frame_to_frame(up_t, left_t, up_s, left_s);
      continue;
    }
    // The bone towards the first paired descendant whose source descends from b.
    int child = -1;
    for (std::size_t k = h + 1; k < nt && child < 0; ++k) {
      bool below = false;
      for (int p = target.parents[k]; p >= 0 && !below; p = target.parents[p])
        below = p == static_cast<int>(h);
      if (below && m.source_of[k] >= 0 && m.source_of[k] != b &&
          is_descendant(sparents, m.source_of[k], b))
        child = static_cast<int>(k);
    }
    if (child < 0) {
      correction[h] = inherited;  // a leaf: it lines up with its limb
      continue;
    }
    correction[h] =
        from_to(rotate(inherited, trest[child] - trest[h]), srest[m.source_of[child]] - srest[b]) *
        inherited;
  }

  if (m.rig == "shape")
    out.diagnostics.push_back(
        {Severity::Warning, ErrorCode::MappingByShape, "", 0, 0,
         std::string(message_text(ErrorCode::MappingByShape)) +
             " (legs, spine, arms and head found by their layout; sides by " +
             (m.sides_by_name ? "the joint names" : "where the figure faces") + ")"});
  // Unpaired joints and unused BVH joints, reported once each list.
  std::vector<bool> used(ns, false);
  for (int b : m.source_of)
    if (b >= 0) used[b] = true;
  for (std::size_t j = 0; j < ns; ++j)
    if (!used[j]) m.unused.push_back(source.joints[j].name);
  for (std::size_t h = 0; h < nt; ++h)
    if (m.source_of[h] < 0) m.undriven.push_back(target.joint_names[h]);
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (!m.unused.empty())
    out.diagnostics.push_back(
        {Severity::Warning, ErrorCode::MappingUnmappedJoint, "", 0, 0,
         std::string(message_text(ErrorCode::MappingUnmappedJoint)) + ": BVH joints " +
             list(m.unused) + " have no H-Anim counterpart (their motion reaches the children)"});
  if (!m.undriven.empty())
    out.diagnostics.push_back({Severity::Warning, ErrorCode::MappingUnmappedJoint, "", 0, 0,
                               std::string(message_text(ErrorCode::MappingUnmappedJoint)) +
                                   ": H-Anim joints " + list(m.undriven) + " follow their parent"});

  Clip& c = out.clip;
  c.name = clip.name;
  c.joint_names = target.joint_names;
  c.joint_parents = target.parents;
  c.frame_rate = clip.frame_rate;
  c.frame_count = clip.frame_count;
  c.root_translation.resize(c.frame_count);
  c.rotations.resize(c.frame_count * nt);
  const bool keep_translations = m.rig == "same" && !clip.translations.empty();
  if (keep_translations) c.translations.resize(c.frame_count * nt);

  std::vector<Quat> sworld(ns), tworld(nt);
  std::vector<Vec3> spos(ns);
  for (std::size_t f = 0; f < c.frame_count; ++f) {
    const Quat* q = clip.frame_rotations(f);
    for (std::size_t j = 0; j < ns; ++j) {
      const int p = sparents[j];
      Vec3 t = j == 0 ? clip.root_translation[f]
                      : (clip.translations.empty() ? source.joints[j].offset
                                                   : clip.translations[f * ns + j]);
      sworld[j] = p >= 0 ? sworld[p] * q[j] : q[j];
      spos[j] = p >= 0 ? spos[p] + rotate(sworld[p], t) : t;
    }
    Quat* out_q = c.frame_rotations(f);
    for (std::size_t h = 0; h < nt; ++h) {
      const int p = target.parents[h];
      const int b = m.source_of[h];
      if (m.rig == "same") {
        tworld[h] = sworld[h];
      } else if (b >= 0) {
        tworld[h] = normalize(sworld[b] * correction[h] * trest_world[h]);
      } else {
        const Quat parent_now = p >= 0 ? tworld[p] : Quat{};
        const Quat parent_rest = p >= 0 ? trest_world[p] : Quat{};
        tworld[h] = parent_now * conjugate(parent_rest) * trest_world[h];
      }
      out_q[h] = normalize(p >= 0 ? conjugate(tworld[p]) * tworld[h] : tworld[h]);
    }
    // The root's translation field: where the paired BVH joint is, scaled, less the center.
    const int b0 = m.source_of[0];
    c.root_translation[f] = spos[b0] * m.scale - target.rest[0].center;
    if (keep_translations)
      for (std::size_t j = 0; j < nt; ++j)
        c.translations[f * nt + j] = clip.translations[f * ns + j] - source.joints[j].offset;
  }
  out.ok = true;
  return out;
}

}  // namespace hanim

namespace hanim {

BvhSkeleton bvh_skeleton_of(const Skeleton& s) {
  BvhSkeleton b;
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    BvhJoint bj;
    bj.name = s.joint_names[j];
    bj.parent = s.parents[j];
    const Vec3 here = s.rest[j].center + s.rest[j].translation;
    bj.offset = bj.parent >= 0 ? here - s.rest[bj.parent].center : here;
    if (bj.parent < 0)
      bj.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    for (BvhChannel c : {BvhChannel::Zrotation, BvhChannel::Xrotation, BvhChannel::Yrotation})
      bj.channels.push_back(c);
    b.joints.push_back(std::move(bj));
  }
  // An End Site at each leaf joint's first Site, or a short stub along its bone, so evaluators
  // that measure end effectors have them.
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    bool leaf = true;
    for (std::size_t k = j + 1; k < s.joint_count() && leaf; ++k) leaf = s.parents[k] != int(j);
    if (!leaf) continue;
    const int p = s.parents[j];
    Vec3 bone = p >= 0 ? s.rest[j].center - s.rest[p].center : Vec3{0, 0.1f, 0};
    b.end_sites.push_back({static_cast<int>(j), bone * 0.25f});
  }
  return b;
}

Clip clip_in_bvh_terms(const Clip& clip, const Skeleton& s) {
  Clip c = clip;
  const std::size_t n = s.joint_count();
  if (n == 0) return c;
  for (Vec3& t : c.root_translation) t = t + s.rest[0].center;
  if (!c.translations.empty())
    for (std::size_t f = 0; f < c.frame_count; ++f)
      for (std::size_t j = 1; j < n; ++j) {
        const int p = s.parents[j];
        c.translations[f * n + j] =
            c.translations[f * n + j] + s.rest[j].center - (p >= 0 ? s.rest[p].center : Vec3{});
      }
  return c;
}

}  // namespace hanim
