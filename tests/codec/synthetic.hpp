// Synthetic motion and small helpers for the codec tests and benchmark: a 22-joint humanoid
// (HumanoidRoot + 21 joints = 23 channels) moving by smooth sinusoids, so the codec is tested
// without any motion file reader. Deterministic: the same frames on every run.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "hanim/codec/codec.hpp"

namespace hanim::codec::test {

// The 21 joints besides HumanoidRoot (H-Anim names).
inline const std::vector<std::string>& joint_names() {
  static const std::vector<std::string> names = {"sacroiliac",  "l_hip",
                                                 "l_knee",      "l_ankle",
                                                 "l_midtarsal", "r_hip",
                                                 "r_knee",      "r_ankle",
                                                 "r_midtarsal", "vl5",
                                                 "vt10",        "vc7",
                                                 "skullbase",   "l_sternoclavicular",
                                                 "l_shoulder",  "l_elbow",
                                                 "l_wrist",     "r_sternoclavicular",
                                                 "r_shoulder",  "r_elbow",
                                                 "r_wrist"};
  return names;
}

// Channels: id 0 root position, id 1 root orientation, ids 2.. the joints (compression Raw;
// make_definition sets it from the mode). `joints` limits the joint count (21 = full humanoid).
inline std::vector<Channel> humanoid_channels(std::size_t joints = 21) {
  std::vector<Channel> ch;
  ch.push_back({0, "HumanoidRoot", ChannelType::SFVec3f, ChannelClass::RootPosition, {}});
  ch.push_back({1, "HumanoidRoot", ChannelType::SFRotation, ChannelClass::RootOrientation, {}});
  for (std::size_t j = 0; j < joints && j < joint_names().size(); ++j)
    ch.push_back({static_cast<std::uint16_t>(2 + j),
                  joint_names()[j],
                  ChannelType::SFRotation,
                  ChannelClass::JointRotation,
                  {}});
  return ch;
}

// Rotation of joint j at time t seconds: an axis wandering on a band away from the poles and an
// angle swinging between 0.2 and 1.2 rad, each joint with its own phase and speed.
inline AxisAngle joint_rotation(std::size_t j, double t) {
  const double theta = 0.9 + 0.4 * std::sin(0.7 * t + double(j));
  const double gamma = 1.3 * double(j) + 0.5 * std::sin(0.5 * t);
  const double angle = 0.7 + 0.5 * std::sin(2.0 * std::numbers::pi * 0.8 * t + 0.37 * double(j));
  return {static_cast<float>(std::sin(theta) * std::cos(gamma)),
          static_cast<float>(std::sin(theta) * std::sin(gamma)),
          static_cast<float>(std::cos(theta)), static_cast<float>(angle)};
}

inline AxisAngle root_rotation(double t) {
  const double x = 0.1 * std::sin(t), y = 1.0, z = 0.1 * std::cos(t);
  const double n = std::sqrt(x * x + y * y + z * z);
  return {static_cast<float>(x / n), static_cast<float>(y / n), static_cast<float>(z / n),
          static_cast<float>(0.5 + 0.4 * std::sin(0.9 * t))};
}

// `frames` frames at `fps` for channels made by humanoid_channels, frame-major.
inline std::vector<float> synthetic_clip(const std::vector<Channel>& channels, std::size_t frames,
                                         double fps) {
  std::vector<float> v;
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = double(f) / fps;
    for (const Channel& c : channels) {
      if (c.channel_class == ChannelClass::RootPosition) {
        v.push_back(static_cast<float>(0.5 * std::sin(0.6 * t)));
        v.push_back(static_cast<float>(0.9 + 0.03 * std::sin(6.0 * t)));
        v.push_back(static_cast<float>(0.4 * t));
        continue;
      }
      const AxisAngle r = c.channel_class == ChannelClass::RootOrientation
                              ? root_rotation(t)
                              : joint_rotation(std::size_t(c.id) - 2, t);
      v.insert(v.end(), {r.x, r.y, r.z, r.angle});
    }
  }
  return v;
}

// Everything a decoder reported, in order.
struct Decoded {
  enum class Kind { Definition, Block, Error };
  std::vector<Kind> kinds;
  std::vector<StreamDefinition> definitions;
  std::vector<DecodedBlock> blocks;
  std::vector<StreamError> errors;
};

inline void collect(Decoder& d, Decoded& out) {
  for (;;) {
    switch (d.next()) {
      case DecodeEvent::NeedInput:
        return;
      case DecodeEvent::Definition:
        out.kinds.push_back(Decoded::Kind::Definition);
        out.definitions.push_back(*d.definition());
        break;
      case DecodeEvent::Block:
        out.kinds.push_back(Decoded::Kind::Block);
        out.blocks.push_back(d.block());
        break;
      case DecodeEvent::Error:
        out.kinds.push_back(Decoded::Kind::Error);
        out.errors.push_back(d.error());
        break;
    }
  }
}

// Decodes a whole stream given at once, then finishes it.
inline Decoded decode_all(std::span<const std::uint8_t> bytes, const Limits& limits = {}) {
  Decoder d(limits);
  Decoded out;
  d.push(bytes);
  collect(d, out);
  d.finish();
  collect(d, out);
  return out;
}

// Start and size of each packet of a well-formed stream.
struct PacketSpan {
  std::size_t offset = 0;
  std::size_t size = 0;
  std::uint8_t type = 0;
};
inline std::vector<PacketSpan> packet_spans(std::span<const std::uint8_t> bytes) {
  std::vector<PacketSpan> spans;
  std::size_t pos = 0;
  while (pos + kPacketHeaderBytes <= bytes.size()) {
    const auto h = parse_packet_header(bytes.subspan(pos));
    if (!h) break;
    spans.push_back({pos, kPacketHeaderBytes + h->payload_length, h->type});
    pos += kPacketHeaderBytes + h->payload_length;
  }
  return spans;
}

// A stream of a whole clip: the definition, then every block (the last one flushed).
inline std::vector<std::uint8_t> encode_clip(const StreamDefinition& def,
                                             std::span<const float> frames) {
  std::vector<std::uint8_t> out;
  auto enc = Encoder::create(def);
  if (!enc) return out;
  enc->write_definition(out);
  const std::size_t vpf = enc->values_per_frame();
  for (std::size_t i = 0; i + vpf <= frames.size(); i += vpf)
    (void)enc->add_frame(frames.subspan(i, vpf), out);
  (void)enc->flush(out);
  return out;
}

// Angle in radians of the rotation taking a to b (0 when equal).
inline double rotation_distance(const AxisAngle& a, const AxisAngle& b) {
  const Quaternion p = to_quaternion(a), q = to_quaternion(b);
  const double dot = std::abs(p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w);
  return 2.0 * std::acos(std::min(1.0, dot));
}

inline AxisAngle rotation_at(std::span<const float> v) {
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace hanim::codec::test
