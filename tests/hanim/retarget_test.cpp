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
TEST(CorpusRetarget, EveryClipDrivesTheSampleFigure) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  int clips = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::corpus_dir() / "bvh")) {
    const std::string name = e.path().filename().string();
    SCOPED_TRACE(name);
    BvhReadResult rd = read_bvh_file(e.path().string());
    ASSERT_TRUE(rd.ok);
    Clip clip = bvh_to_clip(rd.document);
    RetargetResult r = retarget(rd.document.skeleton, clip, fig);
    ++clips;
    if (name.starts_with("fairmotion_sinusoidal")) {
      EXPECT_FALSE(r.ok);
      continue;
    }
    ASSERT_TRUE(r.ok) << test_util::dump(r.diagnostics);
    const char* rig = name.starts_with("bandai")    ? "bandai"
                      : name.starts_with("perfume") ? "perfume"
                                                    : "cmu";
    EXPECT_EQ(r.mapping.rig, rig);
    EXPECT_EQ(r.clip.frame_count, clip.frame_count);
    for (const Quat& q : r.clip.rotations) ASSERT_NEAR(dot(q, q), 1.0f, 1e-4);
    int pairs = 0;
    float worst = worst_bone_angle(rd.document.skeleton, clip, fig, r, &pairs);
    EXPECT_GE(pairs, 8) << "both arms and legs at least";
    EXPECT_LT(worst, 1.0f) << "degrees between a paired bone and its BVH bone";
    // The hips stay at a human height above the feet.
    auto p = hanim_world(fig, r.clip, 0);
    const int ankle = fig.find_joint("l_ankle");
    EXPECT_GT(p[0].y - p[ankle].y, 0.3f);
  }
  EXPECT_EQ(clips, 17);
}

}  // namespace
}  // namespace hanim
