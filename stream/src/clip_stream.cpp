#include "hanim/stream/clip_stream.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>

namespace hanim::stream {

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
// One character's clip, filled from its definitions and blocks.
class CharacterClip {
 public:
  explicit CharacterClip(DecodedStream& out) : out_(out) {}
  void on_definition(const codec::StreamDefinition& d) {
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
  void on_block(const codec::StreamDefinition& d, const codec::DecodedBlock& b) {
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
      std::size_t k = 0, j = 0;  // j: rotation channels so far, the joints in naming order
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
          if (j < nj) q[j] = quat_from_axis_angle({v[k], v[k + 1], v[k + 2]}, v[k + 3]);
          ++j;
          k += 4;
        }
      }
    }
  }

 private:
  DecodedStream& out_;
  std::vector<int> translation_joint_;  // per channel of the definition in force, -1 if none
};

// The decoder's events shared out to the characters' clips, in one pass: every character's
// (DecodedScene::characters grows to the highest character seen), or `only`'s when it is set.
class SceneSink {
 public:
  explicit SceneSink(std::optional<std::uint8_t> only) : only_(only) {}
  void on_definition(std::uint8_t character, const codec::StreamDefinition& d) {
    if (CharacterClip* c = clip(character)) c->on_definition(d);
  }
  void on_block(const codec::StreamDefinition& d, const codec::DecodedBlock& b) {
    if (CharacterClip* c = clip(b.character)) c->on_block(d, b);
  }
  std::vector<DecodedStream> take() {
    return {std::make_move_iterator(streams_.begin()), std::make_move_iterator(streams_.end())};
  }

 private:
  CharacterClip* clip(std::uint8_t character) {
    if (only_ && character != *only_) return nullptr;
    const std::size_t at = only_ ? 0 : character;
    // Deques: a character's DecodedStream stays where its CharacterClip points.
    while (streams_.size() <= at) {
      streams_.emplace_back();
      clips_.emplace_back(streams_.back());
    }
    return &clips_[at];
  }
  std::optional<std::uint8_t> only_;
  std::deque<DecodedStream> streams_;
  std::deque<CharacterClip> clips_;
};

DecodedScene decode(std::span<const std::uint8_t> bytes, const codec::Limits& limits,
                    std::optional<std::uint8_t> only) {
  DecodedScene out;
  codec::Decoder dec(limits);
  SceneSink sink(only);
  dec.push(bytes);
  dec.finish();
  // Decoder::drain, with the character count the first definition gives.
  bool defined = false;
  for (codec::DecodeEvent e; (e = dec.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Definition) {
      if (!defined) out.character_count = dec.character_count();
      defined = true;
      sink.on_definition(dec.character(), *dec.definition());
    } else if (e == codec::DecodeEvent::Block) {
      sink.on_block(*dec.definition(), dec.block());
    } else {
      out.errors.push_back(dec.error());
    }
  }
  out.characters = sink.take();
  return out;
}
}  // namespace

DecodedScene decode_scene(std::span<const std::uint8_t> bytes, const codec::Limits& limits) {
  return decode(bytes, limits, std::nullopt);
}

DecodedStream decode_stream(std::span<const std::uint8_t> bytes, const codec::Limits& limits,
                            std::uint8_t character) {
  DecodedScene scene = decode(bytes, limits, character);
  DecodedStream out;
  if (!scene.characters.empty()) out = std::move(scene.characters.front());
  out.errors = std::move(scene.errors);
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

}  // namespace hanim::stream
