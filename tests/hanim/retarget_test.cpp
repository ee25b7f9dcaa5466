// BVH -> H-Anim retargeting: rig tables, rest-pose correction, and, on every corpus clip, that
// each paired bone of the H-Anim figure points where the BVH bone points, frame by frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <initializer_list>

#include "corpus.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

// World positions of a BVH clip's joints at one frame, computed here independently of the
// library's FK: p_j = p_parent + W_parent * t_j, W_j = W_parent * q_j.
std::vector<Vec3> bvh_world(const BvhSkeleton& s, const Clip& c, std::size_t f) {
  const std::size_t n = s.joints.size();
  std::vector<Quat> w(n);
  std::vector<Vec3> p(n);
  for (std::size_t j = 0; j < n; ++j) {
    const int parent = s.joints[j].parent;
    const Quat q = c.frame_rotations(f)[j];
    const Vec3 t = j == 0
                       ? c.root_translation[f]
                       : (c.translations.empty() ? s.joints[j].offset : c.translations[f * n + j]);
    w[j] = parent >= 0 ? w[parent] * q : q;
    p[j] = parent >= 0 ? p[parent] + rotate(w[parent], t) : t;
  }
  return p;
}

std::vector<Vec3> hanim_world(const Skeleton& s, const Clip& c, std::size_t f) {
  FkSetup setup = make_fk_setup(s);
  Pose pose = Pose::rest(s);
  sample_clip_frame(c, f, pose);
  std::vector<Mat4> model(s.joint_count());
  EXPECT_TRUE(compute_model_matrices(setup, pose, model));
  std::vector<Vec3> pos(s.joint_count());
  joint_positions(setup, model, pos);
  return pos;
}

float angle_deg(Vec3 a, Vec3 b) {
  float c = dot(normalize(a), normalize(b));
  return std::acos(std::clamp(c, -1.0f, 1.0f)) * 180.0f / float(M_PI);
}

// Every paired target joint h whose direct child k is paired with a direct child of h's source:
// the two bones must point the same way. Returns the worst angle in degrees.
float worst_bone_angle(const BvhSkeleton& src, const Clip& sclip, const Skeleton& tgt,
                       const RetargetResult& r, int* pairs_checked) {
  float worst = 0;
  *pairs_checked = 0;
  const std::size_t step = std::max<std::size_t>(1, sclip.frame_count / 25);
  for (std::size_t f = 0; f < sclip.frame_count; f += step) {
    auto sp = bvh_world(src, sclip, f);
    auto tp = hanim_world(tgt, r.clip, f);
    for (std::size_t k = 1; k < tgt.joint_count(); ++k) {
      const int h = tgt.parents[k];
      const int bk = r.mapping.source_of[k], bh = r.mapping.source_of[h];
      if (bk < 0 || bh < 0 || src.joints[bk].parent != bh) continue;
      // Skip the branches off the root (hips -> spine / legs): the root's correction aligns a
      // whole frame, not each branch.
      if (h == 0) continue;
      worst = std::max(worst, angle_deg(tp[k] - tp[h], sp[bk] - sp[bh]));
      if (f == 0) ++*pairs_checked;
    }
  }
  return worst;
}

// A T-pose rig of the CMU family facing +Z: arms out along +-X, legs down.
constexpr const char* kTPose = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT LeftUpLeg { OFFSET 10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot { OFFSET 0 -40 0 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 -5 10 } } } }
  JOINT RightUpLeg { OFFSET -10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightLeg { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightFoot { OFFSET 0 -40 0 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 -5 10 } } } }
  JOINT Spine { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Neck { OFFSET 0 45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Head { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 20 0 } } }
    JOINT LeftArm { OFFSET 20 40 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftForeArm { OFFSET 30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftHand { OFFSET 28 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          End Site { OFFSET 10 0 0 } } } }
    JOINT RightArm { OFFSET -20 40 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightForeArm { OFFSET -30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightHand { OFFSET -28 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          End Site { OFFSET -10 0 0 } } } } }
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 95 0 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0
10 95 20 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0  -90 0 0 0 0 0 0 0 0  0 0 0 0 0 0 0 0 0
)";

struct Loaded {
  BvhDocument doc;
  Clip clip;
};

Loaded load(std::string_view text) {
  BvhReadResult r = read_bvh(text, "tpose.bvh");
  EXPECT_TRUE(r.ok) << test_util::dump(r.diagnostics);
  return {r.document, bvh_to_clip(r.document)};
}

TEST(Retarget, TPoseArmsComeOutOfTheArmsDownFigure) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  Loaded b = load(kTPose);
  RetargetResult r = retarget(b.doc.skeleton, b.clip, fig);
  ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
  EXPECT_EQ(r.mapping.rig, "cmu");
  EXPECT_EQ(r.mapping.unused, std::vector<std::string>{});
  // The sample's sacroiliac has no BVH counterpart: it follows the root.
  EXPECT_EQ(r.mapping.undriven, (std::vector<std::string>{"sacroiliac"}));

  // Frame 0 is the BVH's T-pose: the figure's arms go out sideways, hands level with shoulders.
  auto p = hanim_world(fig, r.clip, 0);
  const int ls = fig.find_joint("l_shoulder"), lw = fig.find_joint("l_wrist");
  const int rs = fig.find_joint("r_shoulder"), rw = fig.find_joint("r_wrist");
  EXPECT_NEAR(p[lw].y, p[ls].y, 0.01);
  EXPECT_GT(p[lw].x, p[ls].x + 0.4) << "left is +X";
  EXPECT_LT(p[rw].x, p[rs].x - 0.4);
  // Frame 1: the left arm turned down by -90 degrees about Z, as the figure's rest pose; the hip
  // moved 10 cm sideways and 20 cm forward, scaled by the leg-length ratio.
  p = hanim_world(fig, r.clip, 1);
  EXPECT_NEAR(p[lw].x, p[ls].x, 0.01);
  EXPECT_LT(p[lw].y, p[ls].y - 0.4);
  const float leg_fig =
      fig.rest[fig.find_joint("l_hip")].center.y - fig.rest[fig.find_joint("l_ankle")].center.y;
  EXPECT_NEAR(r.mapping.scale, leg_fig / 85.0f, 1e-3);
  auto p0 = hanim_world(fig, r.clip, 0);
  EXPECT_NEAR(p[0].x - p0[0].x, 10 * r.mapping.scale, 1e-4);
  EXPECT_NEAR(p[0].z - p0[0].z, 20 * r.mapping.scale, 1e-4);
  EXPECT_NEAR(p0[0].y, 95 * r.mapping.scale, 1e-4) << "the root is where the BVH hip is";
}

TEST(Retarget, RigFacingMinusZTurnsRound) {
  // The same rig with X mirrored (its left at -X): it faces -Z.
  std::string text = kTPose;
  for (auto [from, to] : {std::pair{"OFFSET 10 0 0", "OFFSET @ 0 0"},
                          {"OFFSET -10 0 0", "OFFSET 10 0 0"},
                          {"OFFSET @ 0 0", "OFFSET -10 0 0"}}) {
    auto i = text.find(from);
    ASSERT_NE(i, std::string::npos);
    text.replace(i, std::strlen(from), to);
  }
  Loaded b = load(text);
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  RetargetResult r = retarget(b.doc.skeleton, b.clip, fig);
  ASSERT_TRUE(r.ok);
  auto p = hanim_world(fig, r.clip, 0);
  EXPECT_LT(p[fig.find_joint("l_hip")].x, p[fig.find_joint("r_hip")].x)
      << "the figure's left hip is where the BVH's left hip is";
  const int ankle = fig.find_joint("l_ankle");
  EXPECT_LT(p[ankle].y, p[0].y - 0.5) << "legs still down";
}

// A 3ds Max Biped-style rig, which no name table knows: the thighs hang from "Bip01 Spine" under
// a "Bip01 Pelvis", the clavicles from "Bip01 Neck", three fingers per hand, sides as " L " and
// " R " words. Paired by shape, it plays like the CMU T-pose above.
constexpr const char* kBiped = R"(HIERARCHY
ROOT Bip01
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Bip01 Pelvis { OFFSET 0 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT Bip01 Spine { OFFSET 0 5 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Bip01 L Thigh { OFFSET 10 -5 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Bip01 L Calf { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Bip01 L Foot { OFFSET 0 -40 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT Bip01 L Toe0 { OFFSET 0 -5 12 CHANNELS 3 Zrotation Xrotation Yrotation
            End Site { OFFSET 0 0 4 } } } } }
    JOINT Bip01 R Thigh { OFFSET -10 -5 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Bip01 R Calf { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Bip01 R Foot { OFFSET 0 -40 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT Bip01 R Toe0 { OFFSET 0 -5 12 CHANNELS 3 Zrotation Xrotation Yrotation
            End Site { OFFSET 0 0 4 } } } } }
    JOINT Bip01 Spine1 { OFFSET 0 20 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Bip01 Neck { OFFSET 0 25 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Bip01 Head { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation
          End Site { OFFSET 0 20 0 } }
        JOINT Bip01 L Clavicle { OFFSET 5 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT Bip01 L UpperArm { OFFSET 15 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT Bip01 L Forearm { OFFSET 30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
              JOINT Bip01 L Hand { OFFSET 28 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
                JOINT Bip01 L Finger0 { OFFSET 3 0 3 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET 3 0 0 } }
                JOINT Bip01 L Finger1 { OFFSET 8 0 1 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET 4 0 0 } }
                JOINT Bip01 L Finger2 { OFFSET 8 0 -1 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET 4 0 0 } } } } } }
        JOINT Bip01 R Clavicle { OFFSET -5 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT Bip01 R UpperArm { OFFSET -15 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT Bip01 R Forearm { OFFSET -30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
              JOINT Bip01 R Hand { OFFSET -28 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
                JOINT Bip01 R Finger0 { OFFSET -3 0 3 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET -3 0 0 } }
                JOINT Bip01 R Finger1 { OFFSET -8 0 1 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET -4 0 0 } }
                JOINT Bip01 R Finger2 { OFFSET -8 0 -1 CHANNELS 3 Zrotation Xrotation Yrotation
                  End Site { OFFSET -4 0 0 } } } } } } } } } }
}
MOTION
Frames: 1
Frame Time: 0.0333333
)";

std::string biped_text(const std::string& frame) {
  return std::string(kBiped) + frame + "\n";
}

// One frame of the Biped rig: the root at 95, all rotations zero but the given ones.
std::string biped_frame(std::size_t joints,
                        std::initializer_list<std::pair<std::size_t, float>> z) {
  std::string f = "0 95 0 0 0 0";
  for (std::size_t j = 1; j < joints; ++j) {
    float zr = 0;
    for (auto [k, v] : z)
      if (k == j) zr = v;
    f += " " + std::to_string(zr) + " 0 0";
  }
  return f;
}

TEST(Retarget, BipedRigIsPairedByShape) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  Loaded b = load(biped_text(biped_frame(28, {})));
  const BvhSkeleton& s = b.doc.skeleton;
  ASSERT_EQ(s.joints.size(), 28u);
  RetargetResult r = retarget(s, b.clip, fig);
  ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
  EXPECT_EQ(r.mapping.rig, "shape");
  EXPECT_TRUE(r.mapping.sides_by_name);
  EXPECT_EQ(test_util::codes(r.diagnostics).front(), "mapping-by-shape");
  auto source_name = [&](const char* target) {
    const int t = fig.find_joint(target);
    EXPECT_GE(t, 0) << target;
    const int j = t >= 0 ? r.mapping.source_of[t] : -1;
    return j >= 0 ? s.joints[j].name : std::string("-");
  };
  EXPECT_EQ(source_name("HumanoidRoot"), "Bip01 Spine") << "where the thighs hang";
  EXPECT_EQ(source_name("l_hip"), "Bip01 L Thigh");
  EXPECT_EQ(source_name("r_knee"), "Bip01 R Calf");
  EXPECT_EQ(source_name("l_ankle"), "Bip01 L Foot");
  EXPECT_EQ(source_name("r_shoulder"), "Bip01 R UpperArm");
  EXPECT_EQ(source_name("l_elbow"), "Bip01 L Forearm");
  EXPECT_EQ(source_name("l_wrist"), "Bip01 L Hand");
  EXPECT_EQ(source_name("skullbase"), "Bip01 Head");
  // The T-pose arms come out of the arms-down figure, left at +X.
  auto p = hanim_world(fig, r.clip, 0);
  const int ls = fig.find_joint("l_shoulder"), lw = fig.find_joint("l_wrist");
  EXPECT_NEAR(p[lw].y, p[ls].y, 0.01);
  EXPECT_GT(p[lw].x, p[ls].x + 0.4);
  int pairs = 0;
  EXPECT_LT(worst_bone_angle(s, b.clip, fig, r, &pairs), 1.0f);
  EXPECT_GE(pairs, 8);
}

// The same rig with its names taken away and turned to stand along +Z (a Z-up exporter, facing
// -Y): the sides come from where the toes point.
TEST(Retarget, UnnamedZUpRigTakesItsSidesFromTheToes) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  Loaded b = load(biped_text(biped_frame(28, {})));
  BvhSkeleton s = b.doc.skeleton;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    s.joints[j].name = "bone" + std::to_string(j);
    const Vec3 o = s.joints[j].offset;
    s.joints[j].offset = {o.x, -o.z, o.y};  // Y up, +Z forward -> Z up, -Y forward
  }
  for (BvhEndSite& e : s.end_sites) e.offset = {e.offset.x, -e.offset.z, e.offset.y};
  Clip clip = b.clip;
  for (std::string& n : clip.joint_names) n = "bone" + std::to_string(&n - clip.joint_names.data());
  clip.root_translation[0] = {0, 0, 95};
  const RigMapping m = map_rig(s, fig, &clip);
  ASSERT_EQ(m.rig, "shape");
  EXPECT_FALSE(m.sides_by_name);
  auto source_of = [&](const char* target) { return m.source_of[fig.find_joint(target)]; };
  EXPECT_EQ(source_of("l_hip"), 3) << "+X is the left of a figure facing -Y with Z up";
  EXPECT_EQ(source_of("r_hip"), 7);
  EXPECT_EQ(source_of("l_shoulder"), 15);
  EXPECT_EQ(source_of("r_wrist"), 24);
  EXPECT_EQ(source_of("skullbase"), 13) << "the last of the neck's path";
  // Mirrored along X, the toes still forward: the other legs are the left.
  for (BvhJoint& j : s.joints) j.offset.x = -j.offset.x;
  for (BvhEndSite& e : s.end_sites) e.offset.x = -e.offset.x;
  const RigMapping mirrored = map_rig(s, fig, &clip);
  ASSERT_EQ(mirrored.rig, "shape");
  EXPECT_EQ(mirrored.source_of[fig.find_joint("l_hip")], 7);
  EXPECT_EQ(mirrored.source_of[fig.find_joint("l_shoulder")], 22);
}

// Eyes under an unnamed head: the head is their parent, not an eye. And a skeleton of three equal
// branches of short bones (a debugging axes rig) is no humanoid, whatever mirror pairs it has.
TEST(Retarget, ShapeFindsTheHeadAboveTheEyesAndRefusesAxes) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  std::string text = biped_text(biped_frame(30, {}));
  const std::string head =
      "JOINT Bip01 Head { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation\n";
  auto at = text.find(head);
  ASSERT_NE(at, std::string::npos);
  text.insert(
      at + head.size(),
      "JOINT e1 { OFFSET 3 5 8 CHANNELS 3 Zrotation Xrotation Yrotation End Site { OFFSET 0 0 "
      "1 } }\nJOINT e2 { OFFSET -3 5 8 CHANNELS 3 Zrotation Xrotation Yrotation End Site { "
      "OFFSET 0 0 1 } }\n");
  Loaded b = load(text);
  BvhSkeleton s = b.doc.skeleton;
  ASSERT_EQ(s.joints.size(), 30u);
  for (std::size_t j = 0; j < s.joints.size(); ++j)
    if (s.joints[j].name == "Bip01 Head") s.joints[j].name = "bone13";
  const RigMapping m = map_rig(s, fig, &b.clip);
  ASSERT_EQ(m.rig, "shape");
  EXPECT_EQ(m.source_of[fig.find_joint("skullbase")], 13);

  // Three axes with ornaments: leaves at the end of X and Y (mirror-like pairs of branches at
  // the root), and two zig-zag strokes at the end of Z (a mirror-like pair up the "spine").
  const char* kJoint = " CHANNELS 3 Zrotation Xrotation Yrotation ";
  auto joint = [&](const char* name, const char* offset, const std::string& inside) {
    return std::string("JOINT ") + name + " { OFFSET " + offset + kJoint + inside + " }\n";
  };
  const std::string end = "End Site { OFFSET 0 -5 -5 }";
  std::string leaves4, leaves3;
  for (int i = 0; i < 4; ++i) (i < 3 ? leaves3 : leaves4) += joint("o", "0 0 0", end);
  leaves4 += leaves3;
  std::string axes =
      "HIERARCHY\nROOT root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition "
      "Zposition Zrotation Xrotation Yrotation\n";
  axes += joint("x", "10 0 0", joint("xo", "1 0 0", leaves4));
  axes += joint("y", "0 10 0", joint("yo", "0 1 0", leaves3));
  axes += joint(
      "z", "0 0 10",
      joint("zo", "0 0 1",
            joint("a0", "-2.5 -2.5 0",
                  joint("a1", "-2.5 -2.5 0", joint("a2", "5 0 0", "End Site { OFFSET 5 0 0 }"))) +
                joint("b0", "2.5 2.5 0",
                      joint("b1", "2.5 2.5 0",
                            joint("b2", "-5 0 0", "End Site { OFFSET -5 0 0 }")))));
  axes += "}\nMOTION\nFrames: 1\nFrame Time: 0.04\n";
  for (int i = 0; i < 6 + 19 * 3; ++i) axes += "0 ";  // the root's 6 channels, 19 joints' 3
  axes += "\n";
  Loaded x = load(axes);
  EXPECT_TRUE(map_rig(x.doc.skeleton, fig, &x.clip).rig.empty());
}

// The hips and the spine side by side under a root joint (the legs the hips' only children):
// the spine is the root's other child.
TEST(Retarget, ShapeFindsASpineBesideTheHips) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  std::string text = biped_text(biped_frame(28, {}));
  // Bip01 Pelvis -> Bip01 Spine (the legs and Spine1) becomes Bip01 -> Pelvis (the legs) and
  // Bip01 -> Spine1: the thighs' parent loses its third child.
  const std::string from = "JOINT Bip01 Spine1 { OFFSET 0 20 0";
  auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  auto close = text.rfind("} } } }");  // Neck's, Spine1's, Spine's, Pelvis's
  ASSERT_NE(close, std::string::npos);
  text.erase(close + 4, 3);  // Spine1 closes the Spine: ... } } } and Spine and Pelvis reopen
  text.insert(at, "}\n}\n");
  text.replace(text.find(from), from.size(), "JOINT Bip01 Spine1 { OFFSET 0 25 0");
  Loaded b = load(text);
  const BvhSkeleton& s = b.doc.skeleton;
  ASSERT_EQ(s.joints.size(), 28u);
  ASSERT_EQ(s.joints[s.joints[11].parent].name, "Bip01");
  RetargetResult r = retarget(s, b.clip, fig);
  ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
  EXPECT_EQ(r.mapping.rig, "shape");
  EXPECT_EQ(r.mapping.source_of[0], 2) << "the joint the thighs hang from";
  EXPECT_EQ(r.mapping.source_of[fig.find_joint("l_elbow")], 16);
  int pairs = 0;
  EXPECT_LT(worst_bone_angle(s, b.clip, fig, r, &pairs), 1.0f);
}

// kTPose with joints renamed (each "ROOT from" / "JOINT from" once).
std::string renamed_tpose(std::initializer_list<std::pair<const char*, const char*>> names) {
  std::string text = kTPose;
  for (auto [from, to] : names) {
    auto i = text.find(std::string("JOINT ") + from + " ");
    if (i == std::string::npos) i = text.find(std::string("ROOT ") + from + "\n");
    EXPECT_NE(i, std::string::npos) << from;
    if (i != std::string::npos) text.replace(text.find(from, i), std::strlen(from), to);
  }
  return text;
}

// Retargets a renamed T-pose onto the sample figure: the rig named, nothing left over, the
// given H-Anim joint driven by the given BVH joint, and at frame 0 the left arm out sideways.
void expect_tpose_rig(const std::string& text, const char* rig, const char* hanim,
                      const char* bvh) {
  Loaded b = load(text);
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  RetargetResult r = retarget(b.doc.skeleton, b.clip, fig);
  ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
  EXPECT_EQ(r.mapping.rig, rig);
  EXPECT_EQ(r.mapping.unused, std::vector<std::string>{});
  const int s = r.mapping.source_of[static_cast<std::size_t>(fig.find_joint(hanim))];
  ASSERT_GE(s, 0) << hanim;
  EXPECT_EQ(b.doc.skeleton.joints[static_cast<std::size_t>(s)].name, bvh);
  auto p = hanim_world(fig, r.clip, 0);
  const int ls = fig.find_joint("l_shoulder"), lw = fig.find_joint("l_wrist");
  EXPECT_NEAR(p[lw].y, p[ls].y, 0.01);
  EXPECT_GT(p[lw].x, p[ls].x + 0.4) << "left is +X";
}

TEST(Retarget, PoserNamesWithLowercaseSides) {
  // The names of Poser, Second Life and DAZ's classic rigs (hip, abdomen, lShldr, rThigh, ...).
  const std::string text = renamed_tpose({{"Hips", "hip"},
                                          {"LeftUpLeg", "lThigh"},
                                          {"RightUpLeg", "rThigh"},
                                          {"LeftLeg", "lShin"},
                                          {"RightLeg", "rShin"},
                                          {"LeftFoot", "lFoot"},
                                          {"RightFoot", "rFoot"},
                                          {"Spine", "abdomen"},
                                          {"Neck", "neck"},
                                          {"Head", "head"},
                                          {"LeftArm", "lShldr"},
                                          {"RightArm", "rShldr"},
                                          {"LeftForeArm", "lForeArm"},
                                          {"RightForeArm", "rForeArm"},
                                          {"LeftHand", "lHand"},
                                          {"RightHand", "rHand"}});
  expect_tpose_rig(text, "poser", "r_knee", "rShin");
  expect_tpose_rig(text, "poser", "l_shoulder", "lShldr");
}

TEST(Retarget, BiovisionExampleNames) {
  // The names of the example in Biovision's description of BVH (LeftUpArm, LeftLowArm,
  // LeftLowLeg, ...), which many small files copy.
  expect_tpose_rig(renamed_tpose({{"LeftArm", "LeftUpArm"},
                                  {"RightArm", "RightUpArm"},
                                  {"LeftForeArm", "LeftLowArm"},
                                  {"RightForeArm", "RightLowArm"},
                                  {"LeftLeg", "LeftLowLeg"},
                                  {"RightLeg", "RightLowLeg"},
                                  {"Spine", "Chest"}}),
                   "biovision", "l_elbow", "LeftLowArm");
}

TEST(Retarget, UnityNamesInEitherCase) {
  // Unity's and VRM's humanoid bone names, written PascalCase (LeftUpperLeg) or camelCase
  // (leftUpperArm): names match without case.
  expect_tpose_rig(renamed_tpose({{"LeftUpLeg", "LeftUpperLeg"},
                                  {"RightUpLeg", "RightUpperLeg"},
                                  {"LeftLeg", "LeftLowerLeg"},
                                  {"RightLeg", "RightLowerLeg"},
                                  {"LeftArm", "leftUpperArm"},
                                  {"RightArm", "rightUpperArm"},
                                  {"LeftForeArm", "leftLowerArm"},
                                  {"RightForeArm", "rightLowerArm"},
                                  {"LeftHand", "leftHand"},
                                  {"RightHand", "rightHand"}}),
                   "unity", "l_elbow", "leftLowerArm");
}

// Legs whose heaviest paths differ in length (a chain of short joints above one knee, twist
// leaves beside the other thigh): each side is judged at its own hip.
TEST(Retarget, ShapeTakesLegsOfDifferentPathLengths) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  const std::string rot = " CHANNELS 3 Zrotation Xrotation Yrotation ";
  auto joint = [&](const std::string& name, const char* offset, const std::string& inside) {
    return "JOINT " + name + " { OFFSET " + offset + rot + inside + " }\n";
  };
  const std::string foot =
      joint("a", "0 -40 0", joint("t", "0 -5 10", "End Site { OFFSET 0 0 4 }"));
  std::string left = joint("k", "0 -43 0", foot);
  for (int i = 4; i >= 1; --i) left = joint("s" + std::to_string(i), "0 -0.5 0", left);
  left = joint("lh", "10 0 0", left);
  std::string twists;
  for (int i = 0; i < 3; ++i) twists += joint("w" + std::to_string(i), "0 -10 0", "");
  const std::string right = joint("rh", "-10 0 0", joint("rk", "0 -45 0", foot) + twists);
  const std::string arm =
      joint("c", "@ 0 0", joint("u", "@ 0 0", joint("f", "@ 0 0", joint("h", "@ 0 0", ""))));
  auto side = [&](const char* sign) {
    std::string a = arm;
    for (const char* len : {"5", "15", "30", "25"})
      a.replace(a.find('@'), 1, std::string(sign) + len);
    return a;
  };
  std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition"
      " Zrotation Xrotation Yrotation\n" +
      left + right +
      joint("b", "0 20 0", joint("n", "0 25 0", joint("hd", "0 10 0", "")) + side("") + side("-")) +
      "}\nMOTION\nFrames: 1\nFrame Time: 0.04\n";
  const int joints = 1 + 8 + 7 + 3 + 8;  // root, left leg, right leg, spine to head, arms
  text += "0 95 0 0 0 0";
  for (int i = 1; i < joints; ++i) text += " 0 0 0";
  Loaded b = load(text + "\n");
  ASSERT_EQ(b.doc.skeleton.joints.size(), std::size_t(joints));
  const RigMapping m = map_rig(b.doc.skeleton, fig, &b.clip);
  ASSERT_EQ(m.rig, "shape");
  auto name_of = [&](const char* target) {
    const int j = m.source_of[fig.find_joint(target)];
    return j >= 0 ? b.doc.skeleton.joints[j].name : std::string("-");
  };
  EXPECT_EQ(name_of("l_hip"), "s4") << "the joint above the knee";
  EXPECT_EQ(name_of("l_knee"), "k");
  EXPECT_EQ(name_of("r_hip"), "rh");
  EXPECT_EQ(name_of("r_knee"), "rk");
  EXPECT_EQ(name_of("l_elbow"), "f");
}

// A skeleton of 60,000 joints (a chain and a fan of leaves) is refused in linear time: the
// pairing compares at most 16 children of a joint and reads each path once.
TEST(Retarget, ShapeOfAHugeSkeletonIsLinear) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  BvhSkeleton s;
  s.joints.push_back({"root", -1, {0, 0, 0}, {}});
  for (int i = 1; i < 30000; ++i) s.joints.push_back({"c", i - 1, {0, 1, 0}, {}});
  for (int i = 0; i < 30000; ++i) s.joints.push_back({"f", 0, {1, 0, 0}, {}});
  EXPECT_TRUE(map_rig(s, w->skeleton()).rig.empty());
}

TEST(Retarget, UnknownRigIsAnError) {
  Loaded b = load(
      "HIERARCHY\nROOT base\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT child1\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n");
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  RetargetResult r = retarget(b.doc.skeleton, b.clip, w->skeleton());
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(test_util::codes(r.diagnostics), (std::vector<std::string>{"mapping-unknown-rig"}));
}

TEST(Retarget, OwnSkeletonPlaysTheClipExactly) {
  Loaded b = load(kTPose);
  Skeleton own = skeleton_from_bvh(b.doc.skeleton, "tpose");
  RetargetResult r = retarget(b.doc.skeleton, b.clip, own);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.mapping.rig, "same");
  for (std::size_t f = 0; f < 2; ++f) {
    auto sp = bvh_world(b.doc.skeleton, b.clip, f);
    auto tp = hanim_world(own, r.clip, f);
    for (std::size_t j = 0; j < sp.size(); ++j) {
      EXPECT_NEAR(tp[j].x, sp[j].x, 1e-4);
      EXPECT_NEAR(tp[j].y, sp[j].y, 1e-4);
      EXPECT_NEAR(tp[j].z, sp[j].z, 1e-4);
    }
  }
}

// Every corpus clip: the rig is recognised (except the 4-joint synthetic sinusoid) and, on the
// sample figure, each directly paired bone points along its BVH bone in every sampled frame.
// Calls f(name, document) for every BVH file of the corpus; returns how many.
template <typename F>
int for_each_corpus_clip(F f) {
  int clips = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::corpus_dir() / "bvh")) {
    const std::string name = e.path().filename().string();
    SCOPED_TRACE(name);
    BvhReadResult rd = read_bvh_file(e.path().string());
    EXPECT_TRUE(rd.ok);
    if (!rd.ok) continue;
    ++clips;
    f(name, rd.document);
  }
  return clips;
}

TEST(CorpusRetarget, EveryClipDrivesTheSampleFigure) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  const int clips = for_each_corpus_clip([&](const std::string& name, const BvhDocument& doc) {
    Clip clip = bvh_to_clip(doc);
    RetargetResult r = retarget(doc.skeleton, clip, fig);
    if (name.starts_with("fairmotion_sinusoidal")) {
      EXPECT_FALSE(r.ok);
      return;
    }
    ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
    const char* rig = name.starts_with("bandai")    ? "bandai"
                      : name.starts_with("perfume") ? "perfume"
                                                    : "cmu";
    EXPECT_EQ(r.mapping.rig, rig);
    EXPECT_EQ(r.clip.frame_count, clip.frame_count);
    for (const Quat& q : r.clip.rotations) ASSERT_NEAR(dot(q, q), 1.0f, 1e-4);
    int pairs = 0;
    float worst = worst_bone_angle(doc.skeleton, clip, fig, r, &pairs);
    EXPECT_GE(pairs, 8) << "both arms and legs at least";
    EXPECT_LT(worst, 1.0f) << "degrees between a paired bone and its BVH bone";
    // The hips stay at a human height above the feet.
    auto p = hanim_world(fig, r.clip, 0);
    const int ankle = fig.find_joint("l_ankle");
    EXPECT_GT(p[0].y - p[ankle].y, 0.3f);
  });
  EXPECT_EQ(clips, 17);
}

// The shape pairing on every corpus clip with its joint names taken away ("j0", "j1", ...): the
// same BVH joints drive the figure's hips, knees, ankles, shoulders, elbows and wrists as
// through the name tables, sides and all (the first frame's geometry alone says which is left:
// the Bandai rigs' rest pose does not stand).
TEST(CorpusRetarget, ShapePairsTheLimbsAsTheNameTablesDo) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  int humanoids = 0;
  for_each_corpus_clip([&](const std::string& name, const BvhDocument& doc) {
    if (name.starts_with("fairmotion_sinusoidal")) return;  // 4 joints: no humanoid
    const RigMapping named = map_rig(doc.skeleton, fig);
    ASSERT_FALSE(named.rig.empty());
    BvhSkeleton anon = doc.skeleton;
    for (std::size_t j = 0; j < anon.joints.size(); ++j)
      anon.joints[j].name = "j" + std::to_string(j);
    const Clip clip = bvh_to_clip(doc);
    const RigMapping shaped = map_rig(anon, fig, &clip);
    EXPECT_EQ(shaped.rig, "shape");
    if (shaped.rig != "shape") return;
    ++humanoids;
    for (const char* n : {"l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle", "l_shoulder",
                          "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"}) {
      const int t = fig.find_joint(n);
      ASSERT_GE(t, 0);
      EXPECT_EQ(shaped.source_of[t], named.source_of[t]) << n;
    }
    // And it plays: each paired bone along its BVH bone in every sampled frame.
    RetargetResult r = retarget(anon, clip, fig);
    ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
    int pairs = 0;
    EXPECT_LT(worst_bone_angle(anon, clip, fig, r, &pairs), 1.0f);
    EXPECT_GE(pairs, 8);
  });
  EXPECT_EQ(humanoids, 16);
}

}  // namespace
}  // namespace hanim
