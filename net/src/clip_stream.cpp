#include "hanim/net/clip_stream.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace hanim::net {

std::string channel_name(const std::string& joint_name) {
  std::string s = joint_name.substr(0, codec::kMaxNameBytes);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7e) c = '_';
  return s.empty() ? std::string("joint") : s;
}

std::size_t position_joint(const Clip& clip) {
  const std::size_t nj = clip.joint_count();
  if (clip.translations.empty() || clip.frame_count < 2) return 0;
  // How far a translation strays from its first value over the clip.
  auto range = [&](auto at) {
    float r = 0;
    for (std::size_t f = 1; f < clip.frame_count; ++f) r = std::max(r, length(at(f) - at(0)));
    return r;
  };
  const float root = range([&](std::size_t f) { return clip.root_translation[f]; });
  std::size_t best = 0;
  float first = 0, second = 0;
  for (std::size_t j = 1; j < nj; ++j) {
    const float r = range([&](std::size_t f) { return clip.translations[f * nj + j]; });
    if (r > first)
      second = first, first = r, best = j;
    else
      second = std::max(second, r);
  }
  // Files store position channels on every joint with float noise in the static ones, so
  // "moves" means: far more than any other joint, and the root does not move at all.
  return root == 0 && first > 0 && first > 100 * second ? best : 0;
}

std::vector<codec::Channel> clip_channels(const Clip& clip) {
  std::vector<codec::Channel> ch;
  if (clip.joint_count() == 0) return ch;
  const std::string root = channel_name(clip.joint_names[0]);
  ch.push_back({0, channel_name(clip.joint_names[position_joint(clip)]),
                codec::ChannelType::SFVec3f, codec::ChannelClass::RootPosition,
                codec::Compression::Raw});
  ch.push_back({1, root, codec::ChannelType::SFRotation, codec::ChannelClass::RootOrientation,
                codec::Compression::Raw});
  for (std::size_t j = 1; j < clip.joint_count(); ++j)
    ch.push_back({static_cast<std::uint16_t>(1 + j), channel_name(clip.joint_names[j]),
                  codec::ChannelType::SFRotation, codec::ChannelClass::JointRotation,
                  codec::Compression::Raw});
  return ch;
}

codec::FrameRate frame_rate_for(double fps) {
  const double r = std::round(fps);
  if (std::fabs(fps - r) < 1e-6 && r >= 1) return {static_cast<std::uint32_t>(r), 1};
  for (double base : {24.0, 30.0, 60.0, 120.0})
    if (std::fabs(fps - base * 1000 / 1001) < 1e-4)
      return {static_cast<std::uint32_t>(base * 1000), 1001};
  return {static_cast<std::uint32_t>(std::llround(fps * 1000)), 1000};
}

void clip_frame_values(const Clip& clip, std::size_t f, std::span<float> out) {
  const std::size_t pj = position_joint(clip);
  const Vec3 p = pj ? clip.translations[f * clip.joint_count() + pj] : clip.root_translation[f];
  out[0] = p.x, out[1] = p.y, out[2] = p.z;
  const Quat* q = clip.frame_rotations(f);
  for (std::size_t j = 0; j < clip.joint_count(); ++j) {
    Vec3 axis;
    float angle;
    quat_to_axis_angle(q[j], axis, angle);
    float* o = out.data() + 3 + 4 * j;
    o[0] = axis.x, o[1] = axis.y, o[2] = axis.z, o[3] = angle;
  }
}

codec::Result<EncodedStream> encode_clip(const Clip& clip, const codec::Mode& mode) {
  auto def = codec::make_definition(mode, frame_rate_for(clip.frame_rate), clip_channels(clip));
  if (!def) return def.error();
  auto enc = codec::Encoder::create(*def);
  if (!enc) return enc.error();
  if (mode.method == codec::Method::Keyed) {
    std::vector<double> tol;
    for (const codec::Channel& c : def->channels)
      tol.push_back(c.type == codec::ChannelType::SFRotation ? 0.01 * std::numbers::pi / 180
                                                             : 1e-4);
    (void)enc->set_tolerances(tol);
  }
  EncodedStream out;
  out.definition = *def;
  out.definition_sizes = enc->write_definition(out.bytes);
  std::vector<float> frame(enc->values_per_frame());
  for (std::size_t f = 0; f < clip.frame_count; ++f) {
    clip_frame_values(clip, f, frame);
    auto sizes = enc->add_frame(frame, out.bytes);
    if (!sizes) return sizes.error();
    if (sizes->packet_bytes) ++out.blocks, out.data_sizes += *sizes;
  }
  auto last = enc->flush(out.bytes);
  if (!last) return last.error();
  if (last->packet_bytes) ++out.blocks, out.data_sizes += *last;
  return out;
}

namespace {

using D3 = std::array<double, 3>;
using D4 = std::array<double, 4>;  // quaternion x, y, z, w

D4 qmul(const D4& a, const D4& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}
D3 qrotate(const D4& q, const D3& v) {
  const D3 u{q[0], q[1], q[2]};
  const D3 t{2 * (u[1] * v[2] - u[2] * v[1]), 2 * (u[2] * v[0] - u[0] * v[2]),
             2 * (u[0] * v[1] - u[1] * v[0])};
  return {v[0] + q[3] * t[0] + (u[1] * t[2] - u[2] * t[1]),
          v[1] + q[3] * t[1] + (u[2] * t[0] - u[0] * t[2]),
          v[2] + q[3] * t[2] + (u[0] * t[1] - u[1] * t[0])};
}
D3 d3(Vec3 v) {
  return {v.x, v.y, v.z};
}
double dist(const D3& a, const D3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// The skeleton as the error metric sees it: OFFSETs and End Sites, the scale that makes the rest
// pose height_m tall (Y up, as hanim eval), and each joint's reach: the farthest rest-pose point
// of its subtree from its pivot, in mm, i.e. how far a unit rotation error of the joint moves
// something.
struct Geometry {
  std::vector<int> parent;
  std::vector<D3> offset;
  std::vector<int> end_parent;
  std::vector<D3> end_offset;
  std::vector<double> reach_mm;
  double mm_per_unit = 0;

  std::size_t points() const { return parent.size() + end_parent.size(); }

  bool build(const BvhSkeleton& s, double height_m) {
    const std::size_t n = s.joints.size();
    std::vector<D3> rest(n + s.end_sites.size());
    for (std::size_t j = 0; j < n; ++j) {
      parent.push_back(s.joints[j].parent);
      offset.push_back(d3(s.joints[j].offset));
      const int p = parent[j];
      if (p >= int(j)) return false;
      for (int k = 0; k < 3; ++k) rest[j][k] = offset[j][k] + (p >= 0 ? rest[p][k] : 0.0);
    }
    for (const BvhEndSite& e : s.end_sites) {
      if (e.parent < 0 || std::size_t(e.parent) >= n) return false;
      end_parent.push_back(e.parent);
      end_offset.push_back(d3(e.offset));
      D3& r = rest[n + end_parent.size() - 1];
      for (int k = 0; k < 3; ++k) r[k] = end_offset.back()[k] + rest[e.parent][k];
    }
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const D3& r : rest) lo = std::min(lo, r[1]), hi = std::max(hi, r[1]);
    if (!(hi - lo > 1e-12)) return false;
    mm_per_unit = height_m / (hi - lo) * 1000.0;
    reach_mm.assign(n, 0.0);
    for (std::size_t i = 0; i < rest.size(); ++i) {
      // A joint's own rotation does not move it; its ancestors' rotations do.
      int a = i < n ? parent[i] : end_parent[i - n];
      for (; a >= 0; a = parent[a])
        reach_mm[a] = std::max(reach_mm[a], dist(rest[i], rest[a]) * mm_per_unit);
    }
    return true;
  }

  // Model-space positions in mm of joints then End Sites: local rotations q, root translation
  // t[0] and joint translations t[j] (source units).
  void fk(const D4* q, const D3* t, std::vector<D4>& world, D3* out) const {
    const std::size_t n = parent.size();
    world.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const int p = parent[j];
      if (p < 0) {
        world[j] = q[j];
        out[j] = t[j];
      } else {
        world[j] = qmul(world[p], q[j]);
        const D3 r = qrotate(world[p], t[j]);
        for (int k = 0; k < 3; ++k) out[j][k] = out[p][k] + r[k];
      }
    }
    for (std::size_t e = 0; e < end_parent.size(); ++e) {
      const D3 r = qrotate(world[end_parent[e]], end_offset[e]);
      for (int k = 0; k < 3; ++k) out[n + e][k] = out[end_parent[e]][k] + r[k];
    }
    for (std::size_t i = 0; i < n + end_parent.size(); ++i)
      for (double& x : out[i]) x *= mm_per_unit;
  }
};

// The keyed channel table of a clip: root position, root orientation, joint rotations (ids 0,
// 1, 1 + j as clip_channels), then a class 4 channel (id 1 + J + k) per streamed translation.
struct KeyedLayout {
  std::vector<codec::Channel> channels;
  std::vector<std::size_t> translated;  // joint of each class 4 channel, in channel order
};

KeyedLayout keyed_layout(const Clip& clip, const Geometry& g, double threshold_mm, bool enable) {
  KeyedLayout l;
  const std::size_t nj = clip.joint_count();
  const std::string root = channel_name(clip.joint_names[0]);
  l.channels.push_back({0, root, codec::ChannelType::SFVec3f, codec::ChannelClass::RootPosition,
                        codec::Compression::KeyedVec});
  l.channels.push_back({1, root, codec::ChannelType::SFRotation,
                        codec::ChannelClass::RootOrientation, codec::Compression::KeyedQuat});
  for (std::size_t j = 1; j < nj; ++j)
    l.channels.push_back({static_cast<std::uint16_t>(1 + j), channel_name(clip.joint_names[j]),
                          codec::ChannelType::SFRotation, codec::ChannelClass::JointRotation,
                          codec::Compression::KeyedQuat});
  if (!enable || clip.translations.empty()) return l;
  for (std::size_t j = 1; j < nj; ++j) {
    double dev = 0;
    for (std::size_t f = 0; f < clip.frame_count; ++f)
      dev = std::max(dev, dist(d3(clip.translations[f * nj + j]), g.offset[j]));
    if (dev * g.mm_per_unit <= threshold_mm) continue;
    l.translated.push_back(j);
    l.channels.push_back({static_cast<std::uint16_t>(1 + nj + l.translated.size() - 1),
                          channel_name(clip.joint_names[j]), codec::ChannelType::SFVec3f,
                          codec::ChannelClass::JointTranslation, codec::Compression::KeyedVec});
  }
  return l;
}

class KeyedClipEncoder {
 public:
  KeyedClipEncoder(const Clip& clip, const Geometry& g, const KeyedLayout& l,
                   const KeyedTargets& targets)
      : clip_(clip), g_(g), l_(l), targets_(targets), nj_(clip.joint_count()) {}

  codec::Result<EncodedStream> run(const codec::Mode& mode) {
    auto def = codec::make_definition(mode, frame_rate_for(clip_.frame_rate), l_.channels);
    if (!def) return def.error();
    auto created = codec::Encoder::create(*def);
    if (!created) return created.error();
    codec::Encoder& enc = *created;
    EncodedStream out;
    out.definition = *def;
    out.definition_sizes = enc.write_definition(out.bytes);
    const std::size_t F = def->frames_per_block, vpf = enc.values_per_frame();
    const double fps = def->rate.fps();
    reference_.resize(F * g_.points());
    for (std::size_t first = 0; first < clip_.frame_count; first += F) {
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
      if (!c.ok) return c.error;
      if (c.missed) ++out.missed_blocks;
      out.max_error_mm = std::max(out.max_error_mm, c.error_mm);
      relax_ = c.relax;
      (void)enc.set_tolerances(tolerances(c.scale));
      auto sizes = enc.encode_block(frames_, out.bytes);
      if (!sizes) return sizes.error();
      ++out.blocks;
      out.data_sizes += *sizes;
    }
    return out;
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
    for (const codec::Channel& c : l_.channels) {
      if (c.type == codec::ChannelType::SFVec3f) {
        t.push_back(std::max(0.5 * scale / g_.mm_per_unit, 1e-9));
        continue;
      }
      const std::size_t j = c.id - 1u;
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
    for (std::size_t j = 0; j < nj_; ++j) {
      Vec3 axis;
      float angle;
      quat_to_axis_angle(q[j], axis, angle);
      float* v = o + 3 + 4 * j;
      v[0] = axis.x, v[1] = axis.y, v[2] = axis.z, v[3] = angle;
    }
    float* v = o + 3 + 4 * nj_;
    for (const std::size_t j : l_.translated) {
      const Vec3 t = clip_.translations[f * nj_ + j];
      v[0] = t.x, v[1] = t.y, v[2] = t.z;
      v += 3;
    }
  }

  void reference_fk(std::size_t f, D3* out) {
    q_.resize(nj_);
    t_.resize(nj_);
    const Quat* q = clip_.frame_rotations(f);
    for (std::size_t j = 0; j < nj_; ++j) {
      q_[j] = {q[j].x, q[j].y, q[j].z, q[j].w};
      t_[j] = j == 0                       ? d3(clip_.root_translation[f])
              : clip_.translations.empty() ? g_.offset[j]
                                           : d3(clip_.translations[f * nj_ + j]);
    }
    g_.fk(q_.data(), t_.data(), world_, out);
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
      for (std::size_t j = 0; j < nj_; ++j) {
        const float* r = v + 3 + 4 * j;
        q_[j] = {r[0], r[1], r[2], r[3]};
        if (j > 0) t_[j] = g_.offset[j];
      }
      const float* tv = v + 3 + 4 * nj_;
      for (const std::size_t j : l_.translated) t_[j] = {tv[0], tv[1], tv[2]}, tv += 3;
      g_.fk(q_.data(), t_.data(), world_, points_.data());
      const D3* ref = reference_.data() + f * g_.points();
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const double d = dist(points_[i], ref[i]);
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
    // The one scale is set by the worst point; most channels could be coarser. Loosen each in
    // turn while the block stays within the bound and gets cheaper, coarse factors first. Cheap:
    // the encoder re-codes only the channel whose bound changed.
    for (const double factor : {2.0, 2.0, 2.0, 1.4, 1.4, 1.2}) {
      for (std::size_t i = 0; i < l_.channels.size(); ++i) {
        const double kept = relax_[i];
        relax_[i] *= factor;
        c = evaluate(enc, count, best.scale);
        if (!c.ok) return c;
        if (c.error_mm <= tol && c.bytes < best.bytes)
          best = c;
        else
          relax_[i] = kept;
      }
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
  std::vector<D3> reference_, points_, t_;
  std::vector<double> distances_;
  std::vector<D4> q_, world_;
};

}  // namespace

codec::Result<EncodedStream> encode_clip_keyed(const Clip& clip, const BvhSkeleton& skeleton,
                                               const codec::Mode& mode,
                                               const KeyedTargets& targets) {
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
  const KeyedLayout layout = keyed_layout(clip, g, threshold, targets.joint_translations);
  KeyedTargets t = targets;
  if (t.tolerance_mm == 0 && t.rate_bytes_per_s == 0 && t.tolerance_deg == 0)
    t.tolerance_deg = 0.01;
  return KeyedClipEncoder(clip, g, layout, t).run(mode);
}

namespace {
class ClipSink : public codec::DecoderSink {
 public:
  explicit ClipSink(DecodedStream& out) : out_(out) {}
  void on_definition(const codec::StreamDefinition& d) override {
    ++out_.definitions;
    Clip& c = out_.clip;
    if (c.joint_names.empty()) {  // the first definition names the joints
      for (const codec::Channel& ch : d.channels) {
        if (ch.type == codec::ChannelType::SFRotation) c.joint_names.push_back(ch.name);
        if (ch.channel_class == codec::ChannelClass::RootPosition) out_.position_joint = ch.name;
      }
      c.joint_parents.assign(c.joint_names.size(), -1);
      c.frame_rate = d.rate.fps();
    }
    // Class 4 channels: the joint (by name) whose translation they carry.
    translation_joint_.assign(d.channels.size(), -1);
    for (std::size_t i = 0; i < d.channels.size(); ++i) {
      if (d.channels[i].channel_class != codec::ChannelClass::JointTranslation) continue;
      const int j = c.find_joint(d.channels[i].name);
      translation_joint_[i] = j;
      if (j > 0 && std::find(out_.translated_joints.begin(), out_.translated_joints.end(),
                             d.channels[i].name) == out_.translated_joints.end())
        out_.translated_joints.push_back(d.channels[i].name);
    }
  }
  void on_block(const codec::StreamDefinition& d, const codec::DecodedBlock& b) override {
    Clip& c = out_.clip;
    const std::size_t nj = c.joint_count();
    if (nj == 0) return;
    ++out_.blocks;
    out_.packet_bytes += b.packet_bytes;
    out_.payload_bytes += b.payload_bytes;
    const std::size_t end = b.first_frame + b.frame_count;
    if (end > c.frame_count) {
      // Frames a lost block left out repeat the last frame before them.
      const Vec3 hold_t = c.frame_count ? c.root_translation.back() : Vec3{};
      std::vector<Quat> hold(nj);
      if (c.frame_count) {
        const Quat* last = c.frame_rotations(c.frame_count - 1);
        hold.assign(last, last + nj);
      }
      c.root_translation.resize(end, hold_t);
      while (c.rotations.size() < end * nj)
        c.rotations.insert(c.rotations.end(), hold.begin(), hold.end());
      if (!out_.translated_joints.empty()) {
        std::vector<Vec3> hold_j(nj);
        if (c.frame_count && !c.translations.empty())
          hold_j.assign(c.translations.end() - std::ptrdiff_t(nj), c.translations.end());
        c.translations.resize(c.frame_count * nj);
        while (c.translations.size() < end * nj)
          c.translations.insert(c.translations.end(), hold_j.begin(), hold_j.end());
      }
      c.frame_count = end;
    }
    for (std::size_t f = 0; f < b.frame_count; ++f) {
      std::span<const float> v = b.frame(f);
      const std::size_t at = b.first_frame + f;
      Quat* q = c.frame_rotations(at);
      std::size_t k = 0;
      for (std::size_t i = 0; i < d.channels.size(); ++i) {
        const codec::Channel& ch = d.channels[i];
        if (ch.channel_class == codec::ChannelClass::JointTranslation) {
          const int j = i < translation_joint_.size() ? translation_joint_[i] : -1;
          if (j > 0 && c.translations.size() >= (at + 1) * nj)
            c.translations[at * nj + std::size_t(j)] = {v[k], v[k + 1], v[k + 2]};
          k += 3;
        } else if (ch.type == codec::ChannelType::SFVec3f) {
          c.root_translation[at] = {v[k], v[k + 1], v[k + 2]};
          k += 3;
        } else {
          const std::size_t j = ch.id >= 1 ? ch.id - 1u : 0u;
          if (j < nj) q[j] = quat_from_axis_angle({v[k], v[k + 1], v[k + 2]}, v[k + 3]);
          k += 4;
        }
      }
    }
  }
  void on_error(const codec::StreamError& e) override { out_.errors.push_back(e); }

 private:
  DecodedStream& out_;
  std::vector<int> translation_joint_;  // per channel of the definition in force, -1 if none
};
}  // namespace

DecodedStream decode_stream(std::span<const std::uint8_t> bytes, const codec::Limits& limits) {
  DecodedStream out;
  codec::Decoder dec(limits);
  ClipSink sink(out);
  dec.push(bytes);
  dec.finish();
  dec.drain(sink);
  return out;
}

bool clip_on_skeleton(const Clip& decoded, const BvhSkeleton& skeleton, Clip& out,
                      const std::string& position_joint_name,
                      const std::vector<std::string>& translated_joints) {
  const std::size_t n = skeleton.joints.size(), nd = decoded.joint_count();
  std::vector<int> from(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    const std::string name = channel_name(skeleton.joints[j].name);
    for (std::size_t k = 0; k < nd && from[j] < 0; ++k)
      if (decoded.joint_names[k] == name) from[j] = static_cast<int>(k);
  }
  if (n == 0 || from[0] != 0) return false;
  out = {};
  out.name = decoded.name;
  for (const BvhJoint& j : skeleton.joints) {
    out.joint_names.push_back(j.name);
    out.joint_parents.push_back(j.parent);
  }
  out.frame_rate = decoded.frame_rate;
  out.frame_count = decoded.frame_count;
  out.root_translation = decoded.root_translation;
  out.rotations.assign(out.frame_count * n, Quat{});
  // The stream carries no joint translations: joints with position channels get their OFFSET.
  bool positions = false;
  for (std::size_t j = 1; j < n; ++j)
    for (BvhChannel c : skeleton.joints[j].channels) positions |= c <= BvhChannel::Zposition;
  // The root-position channel may belong to another joint than the root (position_joint).
  std::size_t pj = 0;
  for (std::size_t j = 0; j < n; ++j)
    if (!position_joint_name.empty() &&
        channel_name(skeleton.joints[j].name) == position_joint_name)
      pj = j;
  if (positions || pj) {
    out.translations.resize(out.frame_count * n);
    for (std::size_t f = 0; f < out.frame_count; ++f)
      for (std::size_t j = 0; j < n; ++j) out.translations[f * n + j] = skeleton.joints[j].offset;
  }
  if (pj) {
    for (std::size_t f = 0; f < out.frame_count; ++f) {
      out.translations[f * n + pj] = decoded.root_translation[f];
      out.root_translation[f] = skeleton.joints[0].offset;
    }
  }
  // Translations the stream carried (class 4) replace the OFFSET.
  if (!translated_joints.empty() && decoded.translations.size() >= decoded.frame_count * nd) {
    if (out.translations.empty()) {
      out.translations.resize(out.frame_count * n);
      for (std::size_t f = 0; f < out.frame_count; ++f)
        for (std::size_t j = 0; j < n; ++j) out.translations[f * n + j] = skeleton.joints[j].offset;
    }
    for (std::size_t j = 1; j < n; ++j) {
      if (from[j] <= 0) continue;
      const std::string& name = decoded.joint_names[std::size_t(from[j])];
      if (std::find(translated_joints.begin(), translated_joints.end(), name) ==
          translated_joints.end())
        continue;
      for (std::size_t f = 0; f < out.frame_count; ++f)
        out.translations[f * n + j] = decoded.translations[f * nd + std::size_t(from[j])];
    }
  }
  for (std::size_t f = 0; f < out.frame_count; ++f)
    for (std::size_t j = 0; j < n; ++j)
      if (from[j] >= 0) out.rotations[f * n + j] = decoded.frame_rotations(f)[from[j]];
  return true;
}

}  // namespace hanim::net
