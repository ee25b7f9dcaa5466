// Motion for hanim-view: the humanoid's skeleton, a clip on it (from a BVH or VRML file, a .hms
// stream file, or the world's own interpolators), and per-frame joint transforms for the renderer.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/net/clip_stream.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {
bool ends_with(std::string s, const char* ext) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string e = ext;
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

void report(const Options& opt, const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds)
    if (!opt.quiet || d.severity == Severity::Error)
      std::fprintf(stderr, "%s\n", format(d).c_str());
}
}  // namespace

int prepare_motion(const Options& opt, const Loaded& loaded, Animator& a) {
  a = {};
  if (!loaded.humanoid) {
    if (!opt.motion.empty()) {
      std::fprintf(stderr, "hanim-view: '%s' has no humanoid to move\n", opt.world.c_str());
      return 1;
    }
    return 0;
  }
  std::vector<SkeletonResult> skeletons = build_skeletons(*loaded.parsed.scene);
  if (skeletons.empty() || !skeletons[0].ok) return opt.motion.empty() ? 0 : 1;
  a.skeleton = std::move(skeletons[0].skeleton);
  const Skeleton& s = a.skeleton;

  if (opt.motion.empty()) {
    // The world's own animation, if it has one.
    AnimationResult anim = extract_animations(*loaded.parsed.scene, s, opt.fps);
    const WorldAnimation* w = pick_animation(anim, opt.clip);
    if (!w) {
      if (!opt.clip.empty()) {
        std::fprintf(stderr, "hanim-view: no animation '%s' in '%s'\n", opt.clip.c_str(),
                     opt.world.c_str());
        return 1;
      }
      return 0;  // a still figure
    }
    a.clip = w->clip;
    a.description = "the world's " + w->name;
  } else if (ends_with(opt.motion, ".hms")) {
    std::ifstream in(opt.motion, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "%s: error: cannot read file\n", opt.motion.c_str());
      return 1;
    }
    std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    net::DecodedStream d = net::decode_stream(bytes);
    for (const codec::StreamError& e : d.errors)
      if (!opt.quiet)
        std::fprintf(stderr, "%s: %s at byte %llu\n", opt.motion.c_str(),
                     std::string(codec::message_text(e.code)).c_str(),
                     static_cast<unsigned long long>(e.offset));
    // A stream names its joints: it plays on a figure with those joint names.
    const BvhSkeleton bs = bvh_skeleton_of(s);
    Clip on;
    if (d.blocks == 0 || !net::clip_on_skeleton(d.clip, bs, on, d.position_joint)) {
      std::fprintf(stderr, "hanim-view: the stream '%s' does not fit the humanoid of '%s'\n",
                   opt.motion.c_str(), opt.world.c_str());
      return 1;
    }
    RetargetResult r = retarget(bs, on, s);
    if (!r.ok) return 1;
    a.clip = std::move(r.clip);
    a.description = opt.motion + " (stream)";
    // What the stream costs on the wire on average (definition packet included), for the title.
    if (a.clip.frame_count > 0 && a.clip.frame_rate > 0)
      a.stream_bits_per_second =
          double(bytes.size()) * 8 / (double(a.clip.frame_count) / a.clip.frame_rate);
  } else {
    MotionOptions mo;
    mo.clip = opt.clip;
    mo.frame_rate = opt.fps;
    MotionFile m = load_motion(opt.motion, mo);
    report(opt, m.diagnostics);
    if (!m.ok) return 1;
    RetargetResult r = retarget(m.skeleton, m.clip, s);
    if (!opt.quiet) report(opt, r.diagnostics);
    if (!r.ok) return 1;
    a.clip = std::move(r.clip);
    a.description = opt.motion + " (rig " + r.mapping.rig + ")";
  }
  a.setup = make_fk_setup(s);
  a.pose = Pose::rest(s);
  a.model.resize(s.joint_count());
  // What lies above the humanoid in the world (its parents' transforms): the renderer's own
  // transform of the Humanoid node, less the humanoid's transform FK already applies.
  std::vector<Mat4> transforms;
  render::compute_transforms(loaded.world, nullptr, transforms);
  Mat4 humanoid;
  if (render::find_node_transform(loaded.world, transforms, loaded.humanoid, humanoid))
    a.above = mul_affine(humanoid, inverse_affine(a.setup.base));
  a.active = a.clip.frame_count > 0;
  if (a.active && !opt.quiet)
    std::fprintf(stderr, "hanim-view: playing %s: %zu frames at %g fps\n", a.description.c_str(),
                 a.clip.frame_count, a.clip.frame_rate);
  return 0;
}

std::size_t Animator::frame_at(double seconds) const {
  if (clip.frame_count == 0) return 0;
  // Loops: a walk cycle keeps walking, and frame numbers past the end stay meaningful.
  const long n = std::lround(seconds * clip.frame_rate);
  const long count = static_cast<long>(clip.frame_count);
  return static_cast<std::size_t>(((n % count) + count) % count);
}

Vec3 Animator::travel_at(double seconds) const {
  if (clip.frame_count == 0) return {};
  // Where the figure is now, in the world, relative to its first frame (when the clip loops the
  // figure goes back to its start, and so does the camera).
  const Vec3 d = above.transform_point(clip.root_translation[frame_at(seconds)]) -
                 above.transform_point(clip.root_translation.front());
  return {d.x, 0, d.z};
}

void Animator::pose_at(double seconds, render::TransformOverrides& overrides,
                       std::vector<Vec3>& joint_centers) {
  sample_clip_frame(clip, frame_at(seconds), pose);
  compute_model_matrices(setup, pose, model);
  overrides.clear();
  joint_centers.resize(skeleton.joint_count());
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const Mat4 m = mul_affine(above, model[j]);
    if (skeleton.joint_nodes[j]) overrides[skeleton.joint_nodes[j]] = m;
    joint_centers[j] = m.transform_point(setup.center[j]);
  }
}

}  // namespace hanim::view
