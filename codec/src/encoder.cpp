#include "hanim/codec/encoder.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "byte_io.hpp"
#include "hanim/codec/rotation.hpp"
#include "keyed.hpp"

namespace hanim::codec {

namespace {
bool all_finite(std::span<const float> values) {
  return std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
}
}  // namespace

Result<Encoder> Encoder::create(StreamDefinition definition, std::uint64_t first_frame,
                                const Limits& limits) {
  if (const ErrorCode e = validate_definition(definition, limits); e != ErrorCode::Ok) return e;
  Encoder enc;
  enc.def_ = std::move(definition);
  enc.limits_ = limits;
  enc.next_frame_ = first_frame;
  enc.prepare();
  return enc;
}

void Encoder::prepare() {
  values_per_frame_ = codec::values_per_frame(def_);
  offsets_.clear();
  for (std::size_t i = 0; i < def_.channels.size(); ++i) offsets_.push_back(value_offset(def_, i));
  block_.assign(std::size_t(def_.frames_per_block) * values_per_frame_, 0.0f);
  pending_ = 0;
  tolerances_.assign(def_.channels.size(), 1e-4);
  keyed_cache_ = std::make_shared<detail::KeyedEncodeCache>();
}

ErrorCode Encoder::set_format_version(std::uint8_t version) {
  if (version < kFormatVersion2 || version > kFormatVersion) return ErrorCode::InvalidArgument;
  version_ = version;
  return ErrorCode::Ok;
}

std::uint8_t Encoder::format_version() const {
  return version_ != 0 && has_variable_channels(def_) ? version_ : format_version_for(def_);
}

ErrorCode Encoder::set_tolerances(std::span<const double> tolerances) {
  if (tolerances.size() != def_.channels.size()) return ErrorCode::InvalidArgument;
  for (const double t : tolerances)
    if (!std::isfinite(t) || !(t > 0)) return ErrorCode::InvalidArgument;
  tolerances_.assign(tolerances.begin(), tolerances.end());
  return ErrorCode::Ok;
}

Result<BlockTrial> Encoder::trial_block(std::span<const float> frames,
                                        RotationOutput output) const {
  if (values_per_frame_ == 0 || frames.size() % values_per_frame_ != 0)
    return ErrorCode::InvalidArgument;
  const std::size_t count = frames.size() / values_per_frame_;
  if (count == 0 || count > def_.frames_per_block) return ErrorCode::InvalidArgument;
  if (!all_finite(frames)) return ErrorCode::InvalidFrame;
  std::vector<std::uint8_t> bytes, payload;
  write_definition(bytes);  // for a private decoder
  Result<PacketSizes> sizes = write_block(frames.data(), count, bytes, 0, payload);
  if (!sizes) return sizes.error();
  // Decoding the packet is the only way to be sure the trial shows what a reader rebuilds.
  Decoder dec(limits_);
  dec.set_rotation_output(output);
  dec.push(bytes);
  dec.finish();
  BlockTrial trial;
  trial.sizes = *sizes;
  for (DecodeEvent e; (e = dec.next()) != DecodeEvent::NeedInput;) {
    if (e == DecodeEvent::Block) trial.decoded = dec.block();
    if (e == DecodeEvent::Error) return dec.error().code;
  }
  if (trial.decoded.frame_count != count) return ErrorCode::InvalidArgument;
  return trial;
}

PacketSizes Encoder::write_definition(std::vector<std::uint8_t>& out) const {
  std::vector<std::uint8_t> payload;
  const std::uint8_t version = format_version();
  append_definition_payload(def_, payload, version);
  // validate_definition bounded the payload, so append_packet cannot refuse it.
  (void)append_packet(PacketType::ChannelDefinition, payload, out, version);
  return definition_packet_sizes(def_, version);
}

Result<PacketSizes> Encoder::add_frame(std::span<const float> frame,
                                       std::vector<std::uint8_t>& out) {
  if (frame.size() != values_per_frame_ || !all_finite(frame)) return ErrorCode::InvalidFrame;
  std::copy(frame.begin(), frame.end(), block_.begin() + pending_ * values_per_frame_);
  if (++pending_ < def_.frames_per_block) return PacketSizes{};
  const std::size_t count = pending_;
  pending_ = 0;
  return write_and_advance(block_.data(), count, out);
}

Result<PacketSizes> Encoder::flush(std::vector<std::uint8_t>& out) {
  if (pending_ == 0) return PacketSizes{};
  const std::size_t count = pending_;
  pending_ = 0;
  return write_and_advance(block_.data(), count, out);
}

Result<PacketSizes> Encoder::write_and_advance(const float* frames, std::size_t count,
                                               std::vector<std::uint8_t>& out) {
  Result<PacketSizes> sizes = write_block(frames, count, out, next_frame_, payload_);
  if (sizes) next_frame_ += count;
  return sizes;
}

Result<PacketSizes> Encoder::encode_block(std::span<const float> frames,
                                          std::vector<std::uint8_t>& out) {
  if (pending_ != 0 || values_per_frame_ == 0 || frames.size() % values_per_frame_ != 0)
    return ErrorCode::InvalidArgument;
  const std::size_t count = frames.size() / values_per_frame_;
  if (count == 0 || count > def_.frames_per_block) return ErrorCode::InvalidArgument;
  if (!all_finite(frames)) return ErrorCode::InvalidFrame;
  return write_and_advance(frames.data(), count, out);
}

Result<PacketSizes> Encoder::redefine(StreamDefinition definition, std::vector<std::uint8_t>& out) {
  definition.id = static_cast<std::uint16_t>(def_.id + 1);
  if (const ErrorCode e = validate_definition(definition, limits_); e != ErrorCode::Ok) return e;
  Result<PacketSizes> flushed = flush(out);  // a keyed block may be over the payload limit
  if (!flushed) return flushed.error();
  PacketSizes sizes = *flushed;
  def_ = std::move(definition);
  prepare();
  sizes += write_definition(out);
  return sizes;
}

// One data packet from `count` frames (1..F) at `frames`; frames count..F-1 repeat the last one.
// Fixed-size channels first, in definition order, then the keyed channels' shared segment.
Result<PacketSizes> Encoder::write_block(const float* frames, std::size_t count,
                                         std::vector<std::uint8_t>& out, std::uint64_t first_frame,
                                         std::vector<std::uint8_t>& payload) const {
  using detail::put_f32;
  const std::size_t vpf = values_per_frame_;
  const std::size_t last = count - 1;
  auto frame_at = [&](std::size_t f) { return frames + std::min(f, last) * vpf; };

  payload.clear();
  detail::put_u64(payload, first_frame);
  detail::put_u16(payload, def_.id);
  detail::put_u16(payload, static_cast<std::uint16_t>(count));
  std::vector<detail::KeyedChannel> keyed;
  std::vector<double> keyed_tolerance;
  for (std::size_t ci = 0; ci < def_.channels.size(); ++ci) {
    const Channel& c = def_.channels[ci];
    const std::size_t off = offsets_[ci];
    if (is_variable(c.compression)) {
      keyed.push_back({c.type == ChannelType::SFRotation, off});
      keyed_tolerance.push_back(tolerances_[ci]);
      continue;
    }
    const std::size_t n = value_count(c.type);
    const bool nodes = uses_nodes(c.compression);
    const std::size_t samples = nodes ? def_.nodes.size() : def_.frames_per_block;
    for (std::size_t s = 0; s < samples; ++s) {
      const float* v = frame_at(nodes ? def_.nodes[s] : s) + off;
      if (is_polar(c.compression)) {
        const Polar8 q = quantize_polar({v[0], v[1], v[2], v[3]});
        payload.push_back(q.theta);
        payload.push_back(q.gamma);
        payload.push_back(q.angle);
      } else {
        for (std::size_t k = 0; k < n; ++k) put_f32(payload, v[k]);
      }
    }
  }
  PacketSizes sizes = data_packet_sizes(def_);
  if (!keyed.empty()) {
    const std::size_t F = def_.frames_per_block;
    std::vector<float> padded(F * vpf);
    for (std::size_t f = 0; f < F; ++f) std::copy(frame_at(f), frame_at(f) + vpf, &padded[f * vpf]);
    const std::size_t before = payload.size();
    std::unique_lock lock(keyed_cache_->mutex, std::try_to_lock);
    if (!detail::encode_keyed_segment(keyed, keyed_tolerance, padded.data(), vpf, F, count, payload,
                                      lock.owns_lock() ? keyed_cache_.get() : nullptr,
                                      format_version()))
      return ErrorCode::InvalidFrame;
    sizes.payload_bytes += payload.size() - before;
    sizes.packet_bytes += payload.size() - before;
    if (payload.size() > std::min<std::size_t>(limits_.max_payload_bytes, kMaxPayloadBytes))
      return ErrorCode::LimitExceeded;
  }
  // Bounded above or by validate_definition.
  (void)append_packet(PacketType::Data, payload, out, format_version());
  return sizes;
}

}  // namespace hanim::codec
