#include "hanim/codec/decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "byte_io.hpp"
#include "hanim/codec/crc32c.hpp"
#include "hanim/codec/rotation.hpp"
#include "interp.hpp"

namespace hanim::codec {

namespace detail {

void DefinitionPlan::build(const StreamDefinition& def) {
  channels.clear();
  keyed.clear();
  std::size_t data_offset = 0;
  std::size_t value_offset = 0;
  for (const Channel& c : def.channels) {
    ChannelPlan p;
    p.compression = c.compression;
    p.rotation = c.type == ChannelType::SFRotation;
    p.value_count = value_count(c.type);
    p.value_offset = value_offset;
    p.data_offset = data_offset;
    channels.push_back(p);
    value_offset += p.value_count;
    if (is_variable(c.compression))
      keyed.push_back({p.rotation, p.value_offset});
    else
      data_offset += channel_data_size(def, c);
  }
  keyed_scratch.reserve(keyed.empty() ? 0 : def.frames_per_block);
  payload_bytes = data_offset;
  values_per_frame = value_offset;
  frames_per_block = def.frames_per_block;
  cubic.build(def.nodes, frames_per_block, true);
  linear.build(def.nodes, frames_per_block, false);
  y.assign(def.nodes.size(), 0.0);
  m.assign(def.nodes.size(), 0.0);
  samples.assign(def.nodes.size() * 4, 0.0f);
  qnodes.assign(def.nodes.size() * 4, 0.0);
  quat.assign(frames_per_block * 4, 0.0f);
}

}  // namespace detail

namespace {

bool is_cubic(Compression c) {
  return c == Compression::Float32NodesCubic || c == Compression::Polar8NodesCubic ||
         c == Compression::Polar8NodesQuatCubic;
}

bool is_quaternion(Compression c) {
  return c == Compression::Polar8NodesQuatCubic || c == Compression::Polar8NodesQuatLinear;
}

Polar8 polar_at(const std::uint8_t* p) {
  return {p[0], p[1], p[2]};
}

void put_rotation(float* out, const AxisAngle& r) {
  out[0] = r.x;
  out[1] = r.y;
  out[2] = r.z;
  out[3] = r.angle;
}

// Interpolated axis/angle components: make the axis unit again. An axis that interpolated to
// (nearly) nothing, e.g. between opposite node axes, takes the previous node's axis.
void renormalise_axis(float* v, const float* fallback) {
  const double n = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
  if (n > 1e-6) {
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(v[k] / n);
  } else {
    for (int k = 0; k < 3; ++k) v[k] = fallback[k];
  }
}

// A raw channel's samples (n values a frame, frame after frame) into the block's frames, checked
// on their bits (exponent all ones: not finite) with no branch per value. N > 0 fixes the value
// count at compile time.
template <std::size_t N>
bool copy_raw(const std::uint8_t* src, std::size_t frames, float* out, std::size_t vpf,
              std::size_t n = N) {
  std::uint32_t not_finite = 0;
  for (std::size_t f = 0; f < frames; ++f, src += 4 * (N ? N : n), out += vpf)
    for (std::size_t k = 0; k < (N ? N : n); ++k) {
      const std::uint32_t bits = detail::load_u32(src + 4 * k);
      not_finite |= static_cast<std::uint32_t>((bits & 0x7F800000u) == 0x7F800000u);
      out[k] = __builtin_bit_cast(float, bits);
    }
  return not_finite == 0;
}

}  // namespace

Decoder::Decoder(const Limits& limits) : limits_(limits) {}
Decoder::~Decoder() = default;
Decoder::Decoder(Decoder&&) noexcept = default;
Decoder& Decoder::operator=(Decoder&&) noexcept = default;

void Decoder::push(std::span<const std::uint8_t> bytes) {
  // Drop consumed bytes once they are at least half the buffer, so the copying is amortised.
  if (pos_ > 0 && pos_ * 2 >= buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos_));
    base_ += pos_;
    pos_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  finished_ = false;
}

void Decoder::finish() {
  finished_ = true;
}

void Decoder::reset() {
  const Limits limits = limits_;
  const RotationOutput output = rotation_output_;
  *this = Decoder(limits);
  rotation_output_ = output;
}

DecodeEvent Decoder::fail(ErrorCode code, std::uint64_t offset, std::uint64_t length,
                          std::uint64_t detail) {
  error_ = {code, offset, length, detail};
  return DecodeEvent::Error;
}

void Decoder::start_dropping(ErrorCode code) {
  dropping_ = true;
  drop_code_ = code;
  drop_start_ = base_ + pos_;
}

DecodeEvent Decoder::end_dropping() {
  dropping_ = false;
  return fail(drop_code_, drop_start_, base_ + pos_ - drop_start_);
}

// Moves pos_ to the next full magic tag, or to a proper prefix of one at the very end (more
// bytes may complete it), or to the end. Skipped bytes start a SkippedBytes run unless they
// already belong to a damaged packet being dropped.
void Decoder::scan() {
  const std::size_t size = buffer_.size();
  std::size_t i = pos_;
  while (i < size) {
    const void* hit = std::memchr(buffer_.data() + i, kMagic[0], size - i);
    if (hit == nullptr) {
      i = size;
      break;
    }
    i = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - buffer_.data());
    const std::size_t n = std::min(kMagic.size(), size - i);
    // A proper prefix at the very end may still become a magic, unless the input has ended;
    // then it is kept only to be reported as a truncated packet, not inside a dropped run.
    if (std::memcmp(buffer_.data() + i, kMagic.data(), n) == 0 &&
        (n == kMagic.size() || !finished_ || !dropping_))
      break;
    ++i;
  }
  if (i != pos_ && !dropping_) start_dropping(ErrorCode::SkippedBytes);
  pos_ = i;
}

DecodeEvent Decoder::next() {
  if (pending_block_) {
    pending_block_ = false;
    return DecodeEvent::Block;
  }
  if (queued_ < queue_.size()) return pop_queued();
  const std::size_t max_payload = std::min(limits_.max_payload_bytes, kMaxPayloadBytes);
  for (;;) {
    scan();
    const std::size_t avail = buffer_.size() - pos_;
    if (avail < kPacketHeaderBytes) {
      if (!finished_) return DecodeEvent::NeedInput;
      if (dropping_) return end_dropping();
      if (avail == 0) return DecodeEvent::NeedInput;
      const std::uint64_t offset = base_ + pos_;
      pos_ = buffer_.size();
      return fail(ErrorCode::Truncated, offset, avail);
    }
    const std::uint8_t* p = buffer_.data() + pos_;
    const Result<PacketHeader> header = parse_packet_header({p, avail});
    if (!header) {
      // A damaged header, or a magic that is just data inside a damaged packet: either way not
      // a packet start; keep scanning one byte further.
      if (!dropping_) start_dropping(ErrorCode::HeaderCrcMismatch);
      ++pos_;
      continue;
    }
    // A trustworthy header ends any run of dropped bytes; report the run first.
    if (dropping_) return end_dropping();

    // Not trusted even with a valid header CRC: never buffer more than the limit.
    if (header->payload_length > max_payload) {
      start_dropping(ErrorCode::PacketTooLarge);
      ++pos_;
      continue;
    }
    const std::size_t size = kPacketHeaderBytes + header->payload_length;
    if (avail < size) {
      if (!finished_) return DecodeEvent::NeedInput;
      start_dropping(ErrorCode::Truncated);
      ++pos_;
      continue;
    }
    const std::span<const std::uint8_t> payload(p + kPacketHeaderBytes, header->payload_length);
    if (crc32c(payload, crc32c({p, 16})) != header->packet_crc) {
      // The length was right (the header checked out) but the packet may have been cut short and
      // followed by the next one, so rescan its bytes instead of skipping `size` of them.
      start_dropping(ErrorCode::PayloadCrcMismatch);
      ++pos_;
      continue;
    }

    // An intact packet: from here on it is consumed whole whatever it holds.
    const std::uint64_t offset = base_ + pos_;
    pos_ += size;
    // Versions 1 and 2 differ only in the keyed segment, 2 and 3 only in the definition's
    // layout, 3 and 4 in the keyed segment again: each packet is read by its own.
    if (header->version < kOldestFormatVersion || header->version > kNewestFormatVersion)
      return fail(ErrorCode::UnsupportedVersion, offset, size);
    if (header->reserved != 0) return fail(ErrorCode::BadHeader, offset, size);
    switch (static_cast<PacketType>(header->type)) {
      case PacketType::ChannelDefinition:
        if (auto ev = on_definition(payload, header->version, offset, size)) return *ev;
        continue;  // the definition in force, sent again
      case PacketType::Data:
        if (header->version >= kFormatVersion5) return on_scene_data(payload, offset, size);
        return on_data(payload, header->version, offset, size);
    }
    return fail(ErrorCode::UnknownPacketType, offset, size);
  }
}

std::size_t Decoder::drain(DecoderSink& sink) {
  std::size_t blocks = 0;
  for (;;) {
    switch (next()) {
      case DecodeEvent::NeedInput:
        return blocks;
      case DecodeEvent::Definition:
        sink.on_character_definition(character_, *def_);
        break;
      case DecodeEvent::Block:
        sink.on_block(*def_, block_);
        ++blocks;
        break;
      case DecodeEvent::Error:
        sink.on_error(error_);
        break;
    }
  }
}

DecodeEvent Decoder::on_data(std::span<const std::uint8_t> payload, std::uint8_t version,
                             std::uint64_t offset, std::size_t size) {
  // Versions 1 to 4 carry one character's blocks: character 0's.
  if (characters_.empty() || !characters_[0]->def)
    return fail(ErrorCode::NoDefinition, offset, size);
  select(0);
  if (payload.size() < kBlockHeaderBytes) return fail(ErrorCode::LengthMismatch, offset, size);
  const std::uint8_t* p = payload.data();
  const std::uint64_t first = detail::load_u64(p);
  const std::uint16_t id = detail::load_u16(p + 8);
  const std::uint16_t frames = detail::load_u16(p + 10);
  if (id != def_->id) return fail(ErrorCode::DefinitionMismatch, offset, size);
  const std::size_t fixed = kBlockHeaderBytes + plan_->payload_bytes;
  // Keyed channels share a segment after the fixed-size data: whatever length is left.
  if (plan_->keyed.empty() ? payload.size() != fixed : payload.size() < fixed)
    return fail(ErrorCode::LengthMismatch, offset, size);
  if (frames == 0 || frames > def_->frames_per_block ||
      first > std::numeric_limits<std::uint64_t>::max() - frames)
    return fail(ErrorCode::BadBlock, offset, size);
  if (have_last_ && first < next_frame_)
    return fail(ErrorCode::OutOfOrder, offset, size, next_frame_);
  if (!decode_channels(p + kBlockHeaderBytes, frames, payload.subspan(fixed), version))
    return fail(ErrorCode::BadBlock, offset, size);

  block_.definition_id = id;
  block_.first_frame = first;
  block_.frame_count = frames;
  block_.values_per_frame = plan_->values_per_frame;
  block_.format_version = version;
  block_.character = 0;
  block_.last_in_packet = true;
  block_.packet_bytes = size;
  block_.payload_bytes = payload.size() - kBlockHeaderBytes;
  const std::uint64_t gap = have_last_ ? first - next_frame_ : 0;
  have_last_ = true;
  next_frame_ = first + frames;
  if (gap > 0) {
    pending_block_ = true;  // the warning first, then the block it is about
    return fail(ErrorCode::BlocksMissing, offset, 0, gap);
  }
  return DecodeEvent::Block;
}

// Channel data of one block into block_.values (frames x values_per_frame). False for a
// non-finite float32 sample or a keyed segment that does not decode (values out of range).
bool Decoder::decode_channels(const std::uint8_t* data, std::size_t frames,
                              std::span<const std::uint8_t> segment, std::uint8_t version) {
  detail::DefinitionPlan& plan = *plan_;
  const std::size_t vpf = plan.values_per_frame;
  block_.values.resize(frames * vpf);
  float* values = block_.values.data();
  const bool quaternions = rotation_output_ == RotationOutput::Quaternion;
  if (!plan.keyed.empty()) {
    const bool ok =
        version == kFormatVersion1
            ? detail::decode_keyed_segment_v1(plan.keyed, segment, plan.frames_per_block, frames,
                                              values, vpf, quaternions, plan.keyed_scratch_v1)
            : detail::decode_keyed_segment(plan.keyed, segment, plan.frames_per_block, frames,
                                           values, vpf, quaternions, plan.keyed_scratch, version);
    if (!ok) return false;
  }

  for (const auto& ch : plan.channels) {
    if (is_variable(ch.compression)) continue;
    if (quaternions && ch.rotation) {
      // Decoded as axis/angle below, then converted (the paper's codings are axis/angle).
      if (!decode_fixed(ch, data, frames)) return false;
      for (std::size_t f = 0; f < frames; ++f) {
        float* v = values + f * vpf + ch.value_offset;
        const Quaternion q = to_quaternion({v[0], v[1], v[2], v[3]});
        v[0] = static_cast<float>(q.x), v[1] = static_cast<float>(q.y);
        v[2] = static_cast<float>(q.z), v[3] = static_cast<float>(q.w);
      }
      continue;
    }
    if (!decode_fixed(ch, data, frames)) return false;
  }
  return true;
}

// One fixed-size channel's data into block_.values. False for a non-finite float32 sample.
bool Decoder::decode_fixed(const detail::ChannelPlanRef& ch, const std::uint8_t* data,
                           std::size_t frames) {
  detail::DefinitionPlan& plan = *plan_;
  const std::size_t vpf = plan.values_per_frame;
  const std::size_t node_count = def_->nodes.size();
  float* values = block_.values.data();
  {
    const std::uint8_t* src = data + ch.data_offset;
    float* out = values + ch.value_offset;
    const std::size_t n = ch.value_count;
    switch (ch.compression) {
      case Compression::Raw:
        // Raw is the most bytes per pose, and in the web player this copy was most of its
        // decoding besides the CRC: a loop per value count, so each frame's copy unrolls.
        switch (n) {
          case 3:
            return copy_raw<3>(src, frames, out, vpf);
          case 4:
            return copy_raw<4>(src, frames, out, vpf);
          default:
            return copy_raw<0>(src, frames, out, vpf, n);
        }
      case Compression::Polar8:
        for (std::size_t f = 0; f < frames; ++f)
          put_rotation(out + f * vpf, dequantize_polar(polar_at(src + 3 * f)));
        return true;
      default:
        break;
    }

    // Node codings: samples at the node frames, then interpolation of each component.
    float* s = plan.samples.data();
    if (is_polar(ch.compression)) {
      for (std::size_t k = 0; k < node_count; ++k)
        put_rotation(s + 4 * k, dequantize_polar(polar_at(src + 3 * k)));
    } else {
      for (std::size_t k = 0; k < node_count; ++k)
        for (std::size_t j = 0; j < n; ++j) {
          const float v = detail::load_f32(src + (k * n + j) * 4);
          if (!std::isfinite(v)) return false;
          s[4 * k + j] = v;
        }
    }
    const detail::FramePlan& fp = is_cubic(ch.compression) ? plan.cubic : plan.linear;

    if (is_quaternion(ch.compression)) {
      // Node quaternions with continuous sign, so the spline never crosses the hemisphere
      // boundary (axis/angle flips near 180 degrees become small steps).
      double* qn = plan.qnodes.data();
      for (std::size_t k = 0; k < node_count; ++k) {
        Quaternion q = to_quaternion({s[4 * k], s[4 * k + 1], s[4 * k + 2], s[4 * k + 3]});
        if (k > 0 &&
            q.x * qn[4 * k - 4] + q.y * qn[4 * k - 3] + q.z * qn[4 * k - 2] + q.w * qn[4 * k - 1] <
                0.0)
          q = {-q.x, -q.y, -q.z, -q.w};
        qn[4 * k] = q.x;
        qn[4 * k + 1] = q.y;
        qn[4 * k + 2] = q.z;
        qn[4 * k + 3] = q.w;
      }
      float* q = plan.quat.data();
      for (std::size_t j = 0; j < 4; ++j) {
        for (std::size_t k = 0; k < node_count; ++k) plan.y[k] = qn[4 * k + j];
        fp.evaluate(plan.y.data(), plan.m.data(), q + j, 4, frames);
      }
      for (std::size_t f = 0; f < frames; ++f) {
        const int node = fp.node_at(f);
        if (node >= 0) {  // exactly the decoded node, not its round trip through a quaternion
          std::copy(s + 4 * node, s + 4 * node + 4, out + f * vpf);
          continue;
        }
        const float* qf = q + 4 * f;
        put_rotation(out + f * vpf, from_quaternion({qf[0], qf[1], qf[2], qf[3]}));
      }
      return true;
    }

    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t k = 0; k < node_count; ++k) plan.y[k] = s[4 * k + j];
      fp.evaluate(plan.y.data(), plan.m.data(), out + j, vpf, frames);
    }
    if (ch.rotation)
      for (std::size_t f = 0; f < frames; ++f)
        if (fp.node_at(f) < 0) renormalise_axis(out + f * vpf, s + 4 * fp.node_before(f));
  }
  return true;
}

}  // namespace hanim::codec
