// Several characters in one stream (format version 5, FORMAT.md 4.3 and 5.1): the writers, and
// the decoder's handling of definitions per character and of data packets with a block per
// character. A bad definition or block costs only itself: the other characters keep decoding.
#include "hanim/codec/scene.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "byte_io.hpp"
#include "hanim/codec/crc32c.hpp"
#include "hanim/codec/decoder.hpp"
#include "interp.hpp"

namespace hanim::codec {

namespace {

std::size_t payload_limit(const Limits& limits) {
  return std::min<std::size_t>(limits.max_payload_bytes, kMaxPayloadBytes);
}

}  // namespace

ErrorCode append_character_definition(const StreamDefinition& def, std::uint8_t character,
                                      std::size_t count, std::vector<std::uint8_t>& out,
                                      const Limits& limits) {
  if (count == 0 || count > kMaxCharacters || character >= count) return ErrorCode::InvalidArgument;
  if (const ErrorCode e = validate_definition(def, limits); e != ErrorCode::Ok) return e;
  std::vector<std::uint8_t> payload{character, static_cast<std::uint8_t>(count)};
  append_definition_payload(def, payload, kFormatVersion3);
  return append_packet(PacketType::ChannelDefinition, payload, out, kSceneFormatVersion);
}

ErrorCode append_scene_data(std::uint64_t first_frame, std::span<const SceneBlock> blocks,
                            std::vector<std::uint8_t>& out, const Limits& limits) {
  if (blocks.empty() || blocks.size() > kMaxCharacters) return ErrorCode::InvalidArgument;
  std::vector<std::uint8_t> payload;
  detail::put_u64(payload, first_frame);
  detail::put_u8(payload, static_cast<std::uint8_t>(blocks.size()));
  for (const SceneBlock& b : blocks) {
    if (b.frame_count == 0 || b.frame_count > kMaxFramesPerBlock ||
        b.body.size() > kMaxPayloadBytes)
      return ErrorCode::InvalidArgument;
    detail::put_u8(payload, b.character);
    detail::put_varint(payload, b.definition_id);
    detail::put_varint(payload, b.frame_count);
    detail::put_varint(payload, static_cast<std::uint32_t>(b.body.size()));
    payload.insert(payload.end(), b.body.begin(), b.body.end());
  }
  if (payload.size() > payload_limit(limits)) return ErrorCode::LimitExceeded;
  return append_packet(PacketType::Data, payload, out, kSceneFormatVersion);
}

bool scene_data_extent(std::span<const std::uint8_t> payload, std::uint64_t& first_frame,
                       std::uint32_t& frame_count) {
  detail::Reader r(payload);
  first_frame = r.u64();
  const std::uint8_t count = r.u8();
  frame_count = 0;
  for (std::size_t b = 0; b < count; ++b) {
    std::uint32_t id = 0, frames = 0, length = 0;
    (void)r.u8();
    if (!detail::get_varint(r, 0xFFFF, id) || !detail::get_varint(r, 0xFFFF, frames) ||
        !detail::get_varint(r, std::uint32_t(std::min<std::size_t>(r.remaining(), UINT32_MAX)),
                            length))
      return false;
    (void)r.take(length);
    if (frames <= kMaxFramesPerBlock) frame_count = std::max(frame_count, frames);
  }
  return r.at_end() && count > 0;
}

Result<SceneStream> join_streams(std::span<const std::vector<std::uint8_t>> streams,
                                 const Limits& limits) {
  if (streams.empty() || streams.size() > kMaxCharacters) return ErrorCode::InvalidArgument;
  struct Block {
    std::uint16_t frames;
    std::uint8_t version;
    std::span<const std::uint8_t> body;
  };
  std::vector<StreamDefinition> defs(streams.size());
  // first frame -> character -> its block (ordered: packets by time, blocks by character)
  std::map<std::uint64_t, std::map<std::uint8_t, Block>> timeline;
  for (std::size_t i = 0; i < streams.size(); ++i) {
    const std::span<const std::uint8_t> s(streams[i]);
    bool have_def = false;
    for (std::size_t at = 0; at < s.size();) {
      const Result<PacketHeader> h = parse_packet_header(s.subspan(at));
      if (!h || h->payload_length > s.size() - at - kPacketHeaderBytes || h->reserved != 0 ||
          h->version < kOldestFormatVersion || h->version > kFormatVersion4)
        return ErrorCode::InvalidArgument;
      const auto packet = s.subspan(at, kPacketHeaderBytes + h->payload_length);
      const auto payload = packet.subspan(kPacketHeaderBytes);
      if (crc32c(payload, crc32c(packet.first(16))) != h->packet_crc)
        return ErrorCode::InvalidArgument;
      at += packet.size();
      if (h->type == std::uint8_t(PacketType::ChannelDefinition)) {
        Result<StreamDefinition> d = parse_definition_payload(payload, limits, h->version);
        if (!d) return d.error();
        if (have_def && *d != defs[i]) return ErrorCode::InvalidArgument;
        defs[i] = std::move(d).value();
        have_def = true;
      } else if (h->type == std::uint8_t(PacketType::Data)) {
        if (!have_def || payload.size() < kBlockHeaderBytes) return ErrorCode::InvalidArgument;
        // A version 5 block's keyed segment is version 4's layout.
        if (has_variable_channels(defs[i]) && h->version != kFormatVersion4)
          return ErrorCode::InvalidArgument;
        const std::uint64_t first = detail::load_u64(payload.data());
        const std::uint16_t frames = detail::load_u16(payload.data() + 10);
        if (detail::load_u16(payload.data() + 8) != defs[i].id || frames == 0 ||
            frames > defs[i].frames_per_block)
          return ErrorCode::InvalidArgument;
        auto& at_frame = timeline[first];
        if (at_frame.count(std::uint8_t(i))) return ErrorCode::InvalidArgument;
        at_frame[std::uint8_t(i)] = {frames, h->version, payload.subspan(kBlockHeaderBytes)};
      }
    }
    if (!have_def) return ErrorCode::InvalidArgument;
    if (defs[i].rate != defs[0].rate || defs[i].frames_per_block != defs[0].frames_per_block)
      return ErrorCode::InvalidArgument;
  }
  SceneStream out;
  for (std::size_t i = 0; i < defs.size(); ++i)
    if (const ErrorCode e =
            append_character_definition(defs[i], std::uint8_t(i), defs.size(), out.bytes, limits);
        e != ErrorCode::Ok)
      return e;
  out.definition_bytes = out.bytes.size();
  std::vector<SceneBlock> blocks;
  for (const auto& [first, chars] : timeline) {
    blocks.clear();
    for (const auto& [c, b] : chars) blocks.push_back({c, defs[c].id, b.frames, b.body});
    if (const ErrorCode e = append_scene_data(first, blocks, out.bytes, limits); e != ErrorCode::Ok)
      return e;
    ++out.data_packets;
  }
  out.data_bytes = out.bytes.size() - out.definition_bytes;
  out.definitions = std::move(defs);
  return out;
}

// ---- Decoder: definitions and blocks per character.

const StreamDefinition* Decoder::definition(std::size_t c) const {
  if (c >= characters_.size() || !characters_[c]->def) return nullptr;
  return &*characters_[c]->def;
}

void Decoder::select(std::uint8_t character) {
  character_ = character;
  Character& slot = *characters_[character];
  def_ = slot.def ? &*slot.def : nullptr;
  plan_ = slot.plan.get();
}

std::optional<DecodeEvent> Decoder::on_definition(std::span<const std::uint8_t> payload,
                                                  std::uint8_t version, std::uint64_t offset,
                                                  std::size_t size) {
  // Versions 1 to 4: character 0 of a stream of one.
  std::uint8_t character = 0;
  std::size_t count = 1;
  if (version >= kFormatVersion5) {
    if (payload.size() < 2) return fail(ErrorCode::BadDefinition, offset, size);
    character = payload[0];
    count = payload[1];
    if (count == 0) return fail(ErrorCode::BadDefinition, offset, size);
    if (character >= count) return fail(ErrorCode::CharacterOutOfRange, offset, size);
    payload = payload.subspan(2);
  }
  Result<StreamDefinition> parsed = parse_definition_payload(payload, limits_, version);
  if (!parsed) return fail(parsed.error(), offset, size);
  const bool first_of_stream =
      std::none_of(characters_.begin(), characters_.end(), [](const auto& c) { return c->def; });
  if (first_of_stream) {
    // The first definition sets the count (a stream of one replacing a scene of several, or
    // the other way round, is a new stream: the old characters are forgotten only then).
    characters_.clear();
    for (std::size_t c = 0; c < count; ++c) characters_.push_back(std::make_unique<Character>());
  } else if (count != characters_.size()) {
    return fail(ErrorCode::InconsistentCharacter, offset, size);
  }
  Character& slot = *characters_[character];
  if (slot.def && *slot.def == parsed.value()) return std::nullopt;  // sent again
  if (!first_of_stream) {
    for (std::size_t c = 0; c < characters_.size(); ++c) {
      const auto& other = characters_[c]->def;
      // One data packet holds every character's block: one timeline, one block length.
      if (c != character && other &&
          (other->rate != parsed->rate || other->frames_per_block != parsed->frames_per_block))
        return fail(ErrorCode::InconsistentCharacter, offset, size);
    }
    // Blocks name their definition by id: a changed definition under the same id would make
    // them ambiguous. (Versions 1 to 4 replace it, as they always did.)
    if (version >= kFormatVersion5 && slot.def && slot.def->id == parsed->id)
      return fail(ErrorCode::DuplicateCharacter, offset, size);
  }
  // Timestamps count frames at the definition's rate; a new rate starts a new timeline.
  if (first_of_stream || (slot.def && slot.def->rate != parsed->rate)) have_last_ = false;
  slot.def = std::move(parsed).value();
  if (!slot.plan) slot.plan = std::make_unique<detail::DefinitionPlan>();
  slot.plan->build(*slot.def);
  select(character);
  return DecodeEvent::Definition;
}

DecodeEvent Decoder::pop_queued() {
  Queued& q = queue_[queued_++];
  if (q.event == DecodeEvent::Block) {
    select(q.block.character);
    std::swap(block_, q.block);
    return DecodeEvent::Block;
  }
  error_ = q.error;
  return q.event;
}

DecodeEvent Decoder::on_scene_data(std::span<const std::uint8_t> payload, std::uint64_t offset,
                                   std::size_t size) {
  if (std::none_of(characters_.begin(), characters_.end(), [](const auto& c) { return c->def; }))
    return fail(ErrorCode::NoDefinition, offset, size);
  struct Entry {
    std::uint8_t character;
    std::uint32_t id, frames;
    std::size_t at, bytes;  // the block's header within the payload, and its size with it
    std::span<const std::uint8_t> body;
  };
  detail::Reader r(payload);
  const std::uint64_t first = r.u64();
  const std::uint8_t count = r.u8();
  if (!r.ok()) return fail(ErrorCode::LengthMismatch, offset, size);
  if (count == 0) return fail(ErrorCode::BadBlock, offset, size);
  // At least 4 bytes per block header: bounds the table by the payload.
  if (std::size_t(count) * 4 > r.remaining()) return fail(ErrorCode::LengthMismatch, offset, size);
  std::vector<Entry> entries;
  entries.reserve(count);
  std::uint64_t frames_max = 0;
  for (std::size_t b = 0; b < count; ++b) {
    Entry e{};
    e.at = payload.size() - r.remaining();
    e.character = r.u8();
    std::uint32_t length = 0;
    if (!detail::get_varint(r, 0xFFFF, e.id) || !detail::get_varint(r, 0xFFFF, e.frames) ||
        !detail::get_varint(r, std::uint32_t(std::min<std::size_t>(r.remaining(), UINT32_MAX)),
                            length))
      return fail(ErrorCode::LengthMismatch, offset, size);
    e.body = {r.take(length), length};
    e.bytes = payload.size() - r.remaining() - e.at;
    if (e.frames >= 1 && e.frames <= kMaxFramesPerBlock)
      frames_max = std::max<std::uint64_t>(frames_max, e.frames);
    entries.push_back(e);
  }
  if (!r.at_end()) return fail(ErrorCode::LengthMismatch, offset, size);
  if (first > std::numeric_limits<std::uint64_t>::max() - kMaxFramesPerBlock)
    return fail(ErrorCode::BadBlock, offset, size);
  if (have_last_ && first < next_frame_)
    return fail(ErrorCode::OutOfOrder, offset, size, next_frame_);

  queue_.clear();
  queued_ = 0;
  if (have_last_ && first > next_frame_)
    queue_.push_back(
        {DecodeEvent::Error, {ErrorCode::BlocksMissing, offset, 0, first - next_frame_}, {}});
  if (frames_max > 0) {
    have_last_ = true;
    next_frame_ = first + frames_max;
  }
  bool seen[256] = {};
  std::uint64_t values = 0;
  std::size_t last_block = SIZE_MAX;
  for (const Entry& e : entries) {
    const std::uint64_t at = offset + kPacketHeaderBytes + e.at;
    const auto lost = [&](ErrorCode code) {
      queue_.push_back({DecodeEvent::Error, {code, at, e.bytes, 0}, {}});
    };
    if (e.character >= characters_.size()) {
      lost(ErrorCode::UnknownCharacter);
      continue;
    }
    if (seen[e.character]) {
      lost(ErrorCode::DuplicateCharacter);
      continue;
    }
    seen[e.character] = true;
    Character& slot = *characters_[e.character];
    if (!slot.def) {
      lost(ErrorCode::MissingCharacterDefinition);
      continue;
    }
    if (e.id != slot.def->id) {
      lost(ErrorCode::DefinitionMismatch);
      continue;
    }
    select(e.character);
    const std::size_t fixed = plan_->payload_bytes;
    if (plan_->keyed.empty() ? e.body.size() != fixed : e.body.size() < fixed) {
      lost(ErrorCode::LengthMismatch);
      continue;
    }
    if (e.frames == 0 || e.frames > def_->frames_per_block) {
      lost(ErrorCode::BadBlock);
      continue;
    }
    // What one packet may make the decoder hold at once: every block's frames.
    values += std::uint64_t(e.frames) * plan_->values_per_frame;
    if (values > limits_.max_block_values) {
      lost(ErrorCode::LimitExceeded);
      continue;
    }
    // Each block's bytes are a version 4 data payload's after its block header.
    if (!decode_channels(e.body.data(), e.frames, e.body.subspan(fixed), kFormatVersion5)) {
      lost(ErrorCode::BadBlock);
      continue;
    }
    block_.definition_id = slot.def->id;
    block_.first_frame = first;
    block_.frame_count = e.frames;
    block_.values_per_frame = plan_->values_per_frame;
    block_.format_version = kFormatVersion5;
    block_.character = e.character;
    block_.last_in_packet = false;
    block_.packet_bytes = e.bytes;
    block_.payload_bytes = e.body.size();
    last_block = queue_.size();
    queue_.push_back({DecodeEvent::Block, {}, std::move(block_)});
    block_ = {};
  }
  if (last_block != SIZE_MAX) queue_[last_block].block.last_in_packet = true;
  return pop_queued();  // every block listed gave an event
}

}  // namespace hanim::codec
