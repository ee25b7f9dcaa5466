// The keyed encoder's search: per block, the channel bounds (one scale, loosened per channel)
// that give the cheapest block within a position tolerance, or the most accurate one within a
// byte budget, each candidate measured by decoding it and running forward kinematics.
#include "hanim/stream/keyed.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <numbers>
#include <thread>

#include "hanim/hanim/bvh_fk.hpp"

namespace hanim::stream {

namespace {

DVec3 d3(Vec3 v) {
  return {v.x, v.y, v.z};
}

// The skeleton as the error metric sees it: joints and End Sites (hanim::BvhPoints, the forward
// kinematics `hanim eval` runs), the scale that makes the rest pose height_m tall (Y up, as
// hanim eval), and each joint's reach: the farthest rest-pose point of its subtree from its
// pivot, in mm, i.e. how far a unit rotation error of the joint moves something.
struct Geometry {
  BvhPoints skeleton;
  std::vector<double> reach_mm;
  double mm_per_unit = 0;

  std::size_t joints() const { return skeleton.joints(); }
  std::size_t points() const { return skeleton.points(); }
  const DVec3& offset(std::size_t j) const { return skeleton.offset[j]; }

  bool build(const BvhSkeleton& s, double height_m) {
    if (!make_bvh_points(s, skeleton)) return false;
    std::vector<DVec3> rest(points());
    bvh_rest_points(skeleton, rest);
    const double height = extent_along(rest, 1);
    if (!(height > 1e-12)) return false;
    mm_per_unit = height_m / height * 1000.0;  // as compare_motion: scale * 1000
    const std::size_t n = joints();
    reach_mm.assign(n, 0.0);
    for (std::size_t i = 0; i < rest.size(); ++i) {
      // A joint's own rotation does not move it; its ancestors' rotations do.
      int a = i < n ? skeleton.parent[i] : skeleton.end_parent[i - n];
      for (; a >= 0; a = skeleton.parent[std::size_t(a)])
        reach_mm[std::size_t(a)] = std::max(
            reach_mm[std::size_t(a)], glm::distance(rest[i], rest[std::size_t(a)]) * mm_per_unit);
    }
    return true;
  }

  // Model-space positions (source units) of joints then End Sites: local rotations q, root
  // translation t[0] and joint translations t[j] (source units). Sizes as bvh_points wants.
  void fk(const std::vector<DQuat>& q, const std::vector<DVec3>& t, std::vector<DQuat>& world,
          DVec3* out) const {
    world.resize(joints());
    (void)bvh_points(skeleton, q, t, world, std::span(out, points()));
  }
  // The distance of two positions in mm, as compare_motion takes it.
  double distance_mm(const DVec3& a, const DVec3& b) const {
    return glm::distance(a, b) * mm_per_unit;
  }
};

// The keyed channel table of a clip: root position, root orientation, a rotation per joint
// that turns, then a class 4 channel per streamed translation; ids in channel order.
struct KeyedLayout {
  std::vector<codec::Channel> channels;
  std::vector<std::size_t> joint;       // per channel: the joint it moves (0 for the root's)
  std::vector<std::size_t> rotated;     // joint of each rotation channel, in channel order
  std::vector<std::size_t> translated;  // joint of each class 4 channel, in channel order
};

// The largest angle (radians) joint j turns from the identity in any frame of the clip.
double largest_turn(const Clip& clip, std::size_t j) {
  double a = 0;
  for (std::size_t f = 0; f < clip.frame_count; ++f) {
    const Quat q = clip.frame_rotations(f)[j];
    const double v = std::sqrt(double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z);
    a = std::max(a, 2.0 * std::atan2(v, std::abs(double(q.w))));
  }
  return a;
}

// Rotation channels are left out for joints a reader may leave at their rest pose (it does so
// for a joint the stream does not name), and every block saves the channel's record (its step,
// key count and first key): a joint that never turns (identity in every frame: CMU's hip and
// shoulder links, end joints of finger chains), and, within `leave_out_mm`, the joints whose
// largest turn moves their subtree least (2 sin(angle / 2) x reach, summed over all left out,
// so that together they take at most that much of the tolerance; none beyond `max_turn` rad).
// The search measures the error with them at rest, so the tolerance still holds.
KeyedLayout keyed_layout(const Clip& clip, const Geometry& g, double threshold_mm, bool enable,
                         bool drop_still, double leave_out_mm, double max_turn) {
  KeyedLayout l;
  const std::size_t nj = clip.joint_count();
  const std::string root = channel_name(clip.joint_names[0]);
  auto add = [&](std::size_t j, const std::string& name, codec::ChannelType type,
                 codec::ChannelClass cls, codec::Compression comp) {
    l.channels.push_back({static_cast<std::uint16_t>(l.channels.size()), name, type, cls, comp});
    l.joint.push_back(j);
  };
  add(0, root, codec::ChannelType::SFVec3f, codec::ChannelClass::RootPosition,
      codec::Compression::KeyedVec);
  add(0, root, codec::ChannelType::SFRotation, codec::ChannelClass::RootOrientation,
      codec::Compression::KeyedQuat);
  l.rotated.push_back(0);
  std::vector<bool> out(nj, false);
  std::vector<std::pair<double, std::size_t>> movers;  // how far each joint's turn moves, joint
  for (std::size_t j = 1; j < nj && drop_still; ++j) {
    const double a = largest_turn(clip, j);
    if (a <= 1e-6)
      out[j] = true;
    else if (g.reach_mm[j] > 0 && a <= max_turn)
      movers.push_back({2 * std::sin(std::min(a, std::numbers::pi) / 2) * g.reach_mm[j], j});
  }
  std::sort(movers.begin(), movers.end());
  double spent = 0;
  for (const auto& [mm, j] : movers) {
    if (spent + mm > leave_out_mm) break;
    spent += mm;
    out[j] = true;
  }
  for (std::size_t j = 1; j < nj; ++j) {
    if (out[j]) continue;
    add(j, channel_name(clip.joint_names[j]), codec::ChannelType::SFRotation,
        codec::ChannelClass::JointRotation, codec::Compression::KeyedQuat);
    l.rotated.push_back(j);
  }
  if (!enable || clip.translations.empty()) return l;
  for (std::size_t j = 1; j < nj; ++j) {
    double dev = 0;
    for (std::size_t f = 0; f < clip.frame_count; ++f)
      dev = std::max(dev, glm::distance(d3(clip.translations[f * nj + j]), g.offset(j)));
    if (dev * g.mm_per_unit <= threshold_mm) continue;
    l.translated.push_back(j);
    add(j, channel_name(clip.joint_names[j]), codec::ChannelType::SFVec3f,
        codec::ChannelClass::JointTranslation, codec::Compression::KeyedVec);
  }
  return l;
}

class KeyedClipEncoder {
 public:
  KeyedClipEncoder(const Clip& clip, const Geometry& g, const KeyedLayout& l,
                   const KeyedTargets& targets)
      : clip_(clip), g_(g), l_(l), targets_(targets), nj_(clip.joint_count()) {}

  // One block's packet and what its search found.
  struct BlockResult {
    codec::ErrorCode error = codec::ErrorCode::Ok;
    std::vector<std::uint8_t> bytes;
    codec::PacketSizes sizes;
    bool missed = false;
    double error_mm = 0;
  };

  // Searches and writes the block of frames first .. first + F - 1 (fewer at the clip's end),
  // with its own encoder: a block depends on nothing but the definition, so any thread may code
  // any block and the bytes are the same.
  BlockResult block(const codec::StreamDefinition& def, std::size_t first) {
    BlockResult r;
    auto created = codec::Encoder::create(def, first);
    if (!created) {
      r.error = created.error();
      return r;
    }
    codec::Encoder& enc = *created;
    const std::size_t F = def.frames_per_block, vpf = enc.values_per_frame();
    const double fps = def.rate.fps();
    reference_.resize(F * g_.points());
    const std::size_t count = std::min(F, clip_.frame_count - first);
    frames_.resize(count * vpf);
    for (std::size_t f = 0; f < count; ++f) {
      frame_values(first + f, frames_.data() + f * vpf);
      reference_fk(first + f, reference_.data() + f * g_.points());
    }
    relax_.assign(l_.channels.size(), 1.0);
    // A short last block gets the bytes of the time it covers, but at least a second's (or a
    // whole block's when blocks are shorter): its fixed costs are a block's, and a 4 s budget
    // for the last half second of a clip would buy it a precision the rate does not pay for.
    const double seconds = std::max(double(count), std::min(double(F), fps)) / fps;
    const double budget = targets_.rate_bytes_per_s * seconds;
    const Choice c = targets_.rate_bytes_per_s > 0 ? fit_rate(enc, count, budget)
                     : targets_.tolerance_mm > 0   ? fit_error(enc, count)
                                                   : evaluate(enc, count, 0.1);
    if (!c.ok) {
      r.error = c.error;
      return r;
    }
    r.missed = c.missed;
    r.error_mm = c.error_mm;
    relax_ = c.relax;
    (void)enc.set_tolerances(tolerances(c.scale));
    auto sizes = enc.encode_block(frames_, r.bytes);
    if (!sizes) {
      r.error = sizes.error();
      return r;
    }
    r.sizes = *sizes;
    return r;
  }

 private:
  struct Choice {
    bool ok = false;
    codec::ErrorCode error = codec::ErrorCode::Ok;
    double scale = 0, error_mm = 0;
    double p99_mm = 0;  // rate control only
    std::size_t bytes = 0;
    bool missed = false;
    std::vector<double> relax;  // per-channel factors on the scale's bounds (empty: all 1)
  };

  // Channel bounds for one scale (mm): rotations scale / reach (radians), capped by the degree
  // tolerance (or 10 degrees: a joint whose turn moves nothing still should not spin);
  // translations half the scale, as they move their whole subtree by their own error.
  std::vector<double> tolerances(double scale) const {
    if (targets_.tolerance_mm == 0 && targets_.rate_bytes_per_s == 0) {
      // Degrees only: every rotation to that, translations to 0.1 mm.
      std::vector<double> t;
      for (const codec::Channel& c : l_.channels)
        t.push_back(c.type == codec::ChannelType::SFVec3f
                        ? 0.1 / g_.mm_per_unit
                        : targets_.tolerance_deg * std::numbers::pi / 180.0);
      return t;
    }
    const double cap =
        (targets_.tolerance_deg > 0 ? targets_.tolerance_deg : 10.0) * std::numbers::pi / 180.0;
    std::vector<double> t;
    for (std::size_t i = 0; i < l_.channels.size(); ++i) {
      if (l_.channels[i].type == codec::ChannelType::SFVec3f) {
        t.push_back(std::max(0.5 * scale / g_.mm_per_unit, 1e-9));
        continue;
      }
      const std::size_t j = l_.joint[i];
      const double reach = g_.reach_mm[j];
      t.push_back(std::max(reach > 0 ? std::min(cap, scale / reach) : cap, 1e-7));
    }
    for (std::size_t i = 0; i < t.size() && i < relax_.size(); ++i) t[i] *= relax_[i];
    return t;
  }

  void frame_values(std::size_t f, float* o) const {
    const Vec3 r = clip_.root_translation[f];
    o[0] = r.x, o[1] = r.y, o[2] = r.z;
    const Quat* q = clip_.frame_rotations(f);
    float* v = o + 3;
    for (const std::size_t j : l_.rotated) {
      Vec3 axis;
      float angle;
      quat_to_axis_angle(q[j], axis, angle);
      v[0] = axis.x, v[1] = axis.y, v[2] = axis.z, v[3] = angle;
      v += 4;
    }
    for (const std::size_t j : l_.translated) {
      const Vec3 t = clip_.translations[f * nj_ + j];
      v[0] = t.x, v[1] = t.y, v[2] = t.z;
      v += 3;
    }
  }

  void reference_fk(std::size_t f, DVec3* out) {
    q_.resize(nj_);
    t_.resize(nj_);
    const Quat* q = clip_.frame_rotations(f);
    for (std::size_t j = 0; j < nj_; ++j) {
      q_[j] = DQuat(q[j]);
      t_[j] = j == 0                       ? d3(clip_.root_translation[f])
              : clip_.translations.empty() ? g_.offset(j)
                                           : d3(clip_.translations[f * nj_ + j]);
    }
    g_.fk(q_, t_, world_, out);
  }

  // Largest distance between the decoded block's frames and the reference, mm; p99: the 99th
  // percentile of all those distances (what the rate controller minimises: the metric of
  // issue 4's target (a); the largest alone would let most points drift to spare one).
  double measure(const codec::DecodedBlock& b, double* p99 = nullptr) {
    q_.resize(nj_);
    t_.resize(nj_);
    points_.resize(g_.points());
    distances_.clear();
    double worst = 0;
    for (std::size_t f = 0; f < b.frame_count; ++f) {
      const float* v = b.values.data() + f * b.values_per_frame;
      t_[0] = {v[0], v[1], v[2]};
      for (std::size_t j = 1; j < nj_; ++j) q_[j] = DQuat(1, 0, 0, 0), t_[j] = g_.offset(j);
      const float* tv = v + 3;
      for (const std::size_t j : l_.rotated) {  // quaternions x y z w
        q_[j] = DQuat(tv[3], tv[0], tv[1], tv[2]);
        tv += 4;
      }
      for (const std::size_t j : l_.translated) t_[j] = {tv[0], tv[1], tv[2]}, tv += 3;
      g_.fk(q_, t_, world_, points_.data());
      const DVec3* ref = reference_.data() + f * g_.points();
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const double d = g_.distance_mm(points_[i], ref[i]);
        worst = std::max(worst, d);
        if (p99) distances_.push_back(d);
      }
    }
    if (p99 && !distances_.empty()) {
      const std::size_t at =
          std::min(distances_.size() - 1, std::size_t(0.99 * double(distances_.size())));
      std::nth_element(distances_.begin(), distances_.begin() + std::ptrdiff_t(at),
                       distances_.end());
      *p99 = distances_[at];
    }
    return worst;
  }

  Choice evaluate(codec::Encoder& enc, std::size_t count, double scale) {
    Choice c;
    c.scale = scale;
    (void)enc.set_tolerances(tolerances(scale));
    auto trial = enc.trial_block(std::span(frames_).first(count * enc.values_per_frame()),
                                 codec::RotationOutput::Quaternion);
    if (!trial) {
      c.error = trial.error();
      return c;
    }
    c.ok = true;
    c.bytes = trial->sizes.packet_bytes;
    c.error_mm = measure(trial->decoded, targets_.rate_bytes_per_s > 0 ? &c.p99_mm : nullptr);
    c.relax = relax_;
    return c;
  }

  // The cheapest block within tolerance_mm: bracket the largest passing scale, then bisect.
  Choice fit_error(codec::Encoder& enc, std::size_t count) {
    Choice b = bisect(enc, count);
    if (!b.ok || b.missed) return b;
    return refine(enc, count, b);
  }

  Choice bisect(codec::Encoder& enc, std::size_t count) {
    const double tol = targets_.tolerance_mm;
    Choice best, lowest;
    auto consider = [&](const Choice& c) {
      const bool pass = c.error_mm <= tol;
      if (pass && (!best.ok || c.bytes < best.bytes)) best = c;
      if (!lowest.ok || c.scale < lowest.scale) lowest = c;
      return pass;
    };
    double lo = 0, hi = 0, s = tol;
    Choice c = evaluate(enc, count, s);
    if (!c.ok) return c;
    if (consider(c)) {
      lo = s;
      for (int i = 0; i < 4 && hi == 0; ++i) {
        s *= 2;
        c = evaluate(enc, count, s);
        if (!c.ok) return c;
        (consider(c) ? lo : hi) = s;
      }
    } else {
      hi = s;
      for (int i = 0; i < 12 && lo == 0; ++i) {
        s /= 2;
        c = evaluate(enc, count, s);
        if (!c.ok) return c;
        if (consider(c)) lo = s;
      }
    }
    for (int i = 0; i < 4 && lo > 0 && hi > 0; ++i) {
      s = std::sqrt(lo * hi);
      c = evaluate(enc, count, s);
      if (!c.ok) return c;
      (consider(c) ? lo : hi) = s;
    }
    if (!best.ok) {
      lowest.missed = true;
      return lowest;
    }
    return best;
  }

  // One pass over the channels in `order`: each loosened by `factor` where the block stays
  // within the tolerance and gets cheaper. Returns false on a codec error (in `c`).
  bool loosen_pass(codec::Encoder& enc, std::size_t count, Choice& best, double factor,
                   const std::vector<std::size_t>& order, std::size_t& accepted, Choice& c) {
    const double tol = targets_.tolerance_mm;
    for (const std::size_t i : order) {
      const double kept = relax_[i];
      relax_[i] *= factor;
      c = evaluate(enc, count, best.scale);
      if (!c.ok) return false;
      if (c.error_mm <= tol && c.bytes < best.bytes) {
        best = c;
        ++accepted;
      } else {
        relax_[i] = kept;
      }
    }
    return true;
  }

  // The one scale is set by the worst point; most channels could be coarser. Loosen each in
  // turn while the block stays within the bound and gets cheaper, coarse factors first. Cheap:
  // the encoder re-codes only the channel whose bound changed.
  Choice refine(codec::Encoder& enc, std::size_t count, Choice best) {
    std::vector<std::size_t> all(l_.channels.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    Choice c;
    for (const double factor : {2.0, 2.0, 2.0, 1.4, 1.4, 1.2}) {
      std::size_t accepted = 0;
      if (!loosen_pass(enc, count, best, factor, all, accepted, c)) return c;
    }
    return best;
  }

  // The most accurate block that fits `budget` bytes: the smallest scale that fits; then each
  // channel loosened in turn where that costs no accuracy (the worst point is elsewhere) and
  // saves bytes, and the scale searched again to spend what was saved.
  Choice fit_rate(codec::Encoder& enc, std::size_t count, double budget) {
    Choice best = smallest_fitting_scale(enc, count, budget);
    if (!best.ok || best.missed) return best;
    for (int round = 0; round < 2; ++round) {
      relax_ = best.relax;
      bool loosened = false;
      for (std::size_t i = 0; i < l_.channels.size(); ++i) {
        const double kept = relax_[i];
        relax_[i] *= 2.0;
        const Choice c = evaluate(enc, count, best.scale);
        if (!c.ok) return c;
        if (c.p99_mm <= best.p99_mm && c.bytes < best.bytes) {
          best = c;
          loosened = true;
        } else {
          relax_[i] = kept;
        }
      }
      if (!loosened) break;
      const Choice again = smallest_fitting_scale(enc, count, budget);
      if (!again.ok) return again;
      if (again.missed || again.p99_mm >= best.p99_mm) break;
      best = again;
    }
    return best;
  }

  Choice smallest_fitting_scale(codec::Encoder& enc, std::size_t count, double budget) {
    Choice best, cheapest;
    auto consider = [&](const Choice& c) {
      const bool fits = double(c.bytes) <= budget;
      if (fits && (!best.ok || c.p99_mm < best.p99_mm)) best = c;
      if (!cheapest.ok || c.bytes < cheapest.bytes) cheapest = c;
      return fits;
    };
    double lo = 0, hi = 0, s = 10.0;  // lo: a scale too fine to fit; hi: one that fits
    Choice c = evaluate(enc, count, s);
    if (!c.ok) return c;
    if (consider(c)) {
      hi = s;
      for (int i = 0; i < 10 && lo == 0; ++i) {
        s /= 4;
        c = evaluate(enc, count, s);
        if (!c.ok) return c;
        consider(c) ? (hi = s) : (lo = s);
      }
    } else {
      lo = s;
      for (int i = 0; i < 10 && hi == 0; ++i) {
        s *= 4;
        c = evaluate(enc, count, s);
        if (!c.ok) return c;
        consider(c) ? (hi = s) : (lo = s);
      }
    }
    for (int i = 0; i < 6 && lo > 0 && hi > 0; ++i) {
      s = std::sqrt(lo * hi);
      c = evaluate(enc, count, s);
      if (!c.ok) return c;
      consider(c) ? (hi = s) : (lo = s);
    }
    if (best.ok) return best;
    cheapest.missed = true;
    return cheapest;
  }

  const Clip& clip_;
  const Geometry& g_;
  const KeyedLayout& l_;
  KeyedTargets targets_;
  std::size_t nj_;
  std::vector<double> relax_;  // per-channel factors of the block being fitted
  std::vector<float> frames_;
  std::vector<DVec3> reference_, points_, t_;
  std::vector<double> distances_;
  std::vector<DQuat> q_, world_;
};

}  // namespace

namespace {

// Every block of the clip, on run.threads threads (each with its own search state), the packets
// put together in block order after the definition.
codec::Result<EncodedStream> encode_blocks(const Clip& clip, const Geometry& g,
                                           const KeyedLayout& layout, const KeyedTargets& targets,
                                           const codec::Mode& mode, const KeyedRun& run) {
  auto def = codec::make_definition(mode, frame_rate_for(clip.frame_rate), layout.channels);
  if (!def) return def.error();
  auto created = codec::Encoder::create(*def);
  if (!created) return created.error();
  EncodedStream out;
  out.definition = *def;
  out.definition_sizes = created->write_definition(out.bytes);
  const std::size_t F = def->frames_per_block;
  const std::size_t blocks = (clip.frame_count + F - 1) / F;
  const double fps = def->rate.fps();
  using Block = KeyedClipEncoder::BlockResult;
  std::vector<Block> results(blocks);
  EncodeProgress progress;
  progress.blocks_total = blocks;
  progress.motion_seconds_total = double(clip.frame_count) / fps;
  auto seconds_of = [&](std::size_t done_frames) { return double(done_frames) / fps; };

  unsigned threads = run.threads ? run.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = unsigned(std::min<std::size_t>(threads, std::max<std::size_t>(blocks, 1)));
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
  threads = 1;  // no threads in a single-threaded WebAssembly build
#endif
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex m;
  std::condition_variable cv;
  std::size_t done = 0, done_frames = 0;
  auto work = [&] {
    KeyedClipEncoder coder(clip, g, layout, targets);
    for (std::size_t b; !failed && (b = next++) < blocks;) {
      Block r = coder.block(*def, b * F);
      if (r.error != codec::ErrorCode::Ok) failed = true;
      const std::size_t frames = std::min(F, clip.frame_count - b * F);
      results[b] = std::move(r);
      std::lock_guard lock(m);
      ++done;
      done_frames += frames;
      cv.notify_one();
    }
    std::lock_guard lock(m);
    cv.notify_one();
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; threads > 1 && i < threads; ++i) {
    try {
      pool.emplace_back(work);
    } catch (...) {  // no more threads to be had (std::system_error): fewer work
      break;
    }
  }
  if (pool.empty()) {
    KeyedClipEncoder coder(clip, g, layout, targets);
    for (std::size_t b = 0; b < blocks; ++b) {
      results[b] = coder.block(*def, b * F);
      if (results[b].error != codec::ErrorCode::Ok) return results[b].error;
      progress.blocks_done = b + 1;
      progress.motion_seconds_done = seconds_of(std::min(clip.frame_count, (b + 1) * F));
      if (run.progress) run.progress(progress);
    }
  } else {
    {
      std::unique_lock lock(m);
      while (done < blocks && !failed) {
        cv.wait_for(lock, std::chrono::milliseconds(100));
        progress.blocks_done = done;
        progress.motion_seconds_done = seconds_of(done_frames);
        if (run.progress && done < blocks) {
          lock.unlock();
          run.progress(progress);
          lock.lock();
        }
      }
    }
    for (std::thread& t : pool) t.join();
    for (const Block& r : results)
      if (r.error != codec::ErrorCode::Ok) return r.error;
    progress.blocks_done = blocks;
    progress.motion_seconds_done = progress.motion_seconds_total;
    if (run.progress) run.progress(progress);
  }
  for (Block& r : results) {
    if (r.missed) ++out.missed_blocks;
    out.max_error_mm = std::max(out.max_error_mm, r.error_mm);
    out.bytes.insert(out.bytes.end(), r.bytes.begin(), r.bytes.end());
    out.data_sizes += r.sizes;
    ++out.blocks;
  }
  return out;
}

}  // namespace

codec::Result<EncodedStream> encode_clip_keyed(const Clip& clip, const BvhSkeleton& skeleton,
                                               const codec::Mode& mode, const KeyedTargets& targets,
                                               const KeyedRun& run) {
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0; };
  if (mode.method != codec::Method::Keyed || bad(targets.tolerance_mm) ||
      bad(targets.tolerance_deg) || bad(targets.rate_bytes_per_s) || !(targets.height_m > 0))
    return codec::ErrorCode::InvalidArgument;
  const std::size_t nj = clip.joint_count();
  if (nj == 0 || nj != skeleton.joints.size() || clip.root_translation.size() < clip.frame_count ||
      clip.rotations.size() < clip.frame_count * nj ||
      (!clip.translations.empty() && clip.translations.size() < clip.frame_count * nj))
    return codec::ErrorCode::InvalidArgument;
  for (std::size_t j = 0; j < nj; ++j)
    if (clip.joint_names[j] != skeleton.joints[j].name) return codec::ErrorCode::InvalidArgument;
  Geometry g;
  if (!g.build(skeleton, targets.height_m)) return codec::ErrorCode::InvalidArgument;
  // Translations that stray less than this from their OFFSET are file noise: not streamed.
  const double threshold = std::max(0.01, 0.02 * targets.tolerance_mm);
  const KeyedLayout layout =
      keyed_layout(clip, g, threshold, targets.joint_translations, targets.drop_still_joints,
                   targets.leave_out_share * targets.tolerance_mm,
                   targets.tolerance_deg > 0 ? targets.tolerance_deg * std::numbers::pi / 180.0
                                             : std::numbers::pi);
  KeyedTargets t = targets;
  if (t.tolerance_mm == 0 && t.rate_bytes_per_s == 0 && t.tolerance_deg == 0)
    t.tolerance_deg = 0.01;
  return encode_blocks(clip, g, layout, t, mode, run);
}

}  // namespace hanim::stream
