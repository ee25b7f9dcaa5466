#include "hanim/codec/format.hpp"

#include <algorithm>
#include <cstring>

#include "byte_io.hpp"
#include "hanim/codec/crc32c.hpp"

namespace hanim::codec {

using detail::put_u16;
using detail::put_u32;
using detail::put_u8;

bool is_known(Compression c) {
  switch (c) {
    case Compression::Raw:
    case Compression::Float32NodesCubic:
    case Compression::Float32NodesLinear:
    case Compression::Polar8:
    case Compression::Polar8NodesCubic:
    case Compression::Polar8NodesLinear:
    case Compression::Polar8NodesQuatCubic:
    case Compression::Polar8NodesQuatLinear:
    case Compression::KeyedQuat:
    case Compression::KeyedVec:
      return true;
  }
  return false;
}

bool is_variable(Compression c) {
  return c == Compression::KeyedQuat || c == Compression::KeyedVec;
}

bool uses_nodes(Compression c) {
  return is_known(c) && c != Compression::Raw && c != Compression::Polar8 && !is_variable(c);
}

bool is_polar(Compression c) {
  const auto v = static_cast<std::uint8_t>(c);
  return is_known(c) && v >= 0x10 && v <= 0x1F;
}

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::Raw:
      return "raw";
    case Compression::Float32NodesCubic:
      return "float32-nodes-cubic";
    case Compression::Float32NodesLinear:
      return "float32-nodes-linear";
    case Compression::Polar8:
      return "polar8";
    case Compression::Polar8NodesCubic:
      return "polar8-nodes-cubic";
    case Compression::Polar8NodesLinear:
      return "polar8-nodes-linear";
    case Compression::Polar8NodesQuatCubic:
      return "polar8-nodes-quat-cubic";
    case Compression::Polar8NodesQuatLinear:
      return "polar8-nodes-quat-linear";
    case Compression::KeyedQuat:
      return "keyed-quat";
    case Compression::KeyedVec:
      return "keyed-vec";
  }
  return "reserved";
}

std::size_t value_count(ChannelType type) {
  return type == ChannelType::SFVec3f ? 3 : 4;
}

namespace {

bool valid_type(ChannelType t) {
  return t == ChannelType::SFVec3f || t == ChannelType::SFRotation;
}

bool valid_class(ChannelClass c) {
  return c == ChannelClass::RootPosition || c == ChannelClass::RootOrientation ||
         c == ChannelClass::JointRotation || c == ChannelClass::JointTranslation;
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameBytes) return false;
  for (const char ch : name) {
    const auto b = static_cast<unsigned char>(ch);
    if (b < 0x21 || b > 0x7E) return false;  // VRML identifiers: no spaces or controls
  }
  return true;
}

std::size_t effective_max_payload(const Limits& limits) {
  return std::min<std::size_t>(limits.max_payload_bytes, kMaxPayloadBytes);
}

// Fixed part of a definition payload, and of one channel entry (without the name bytes).
constexpr std::size_t kDefinitionFixedBytes = 2 + 4 + 4 + 2 + 2 + 2;
constexpr std::size_t kChannelFixedBytes = 2 + 4 + 1 + 1 + 1 + 1;

}  // namespace

std::size_t values_per_frame(const StreamDefinition& def) {
  std::size_t n = 0;
  for (const Channel& c : def.channels) n += value_count(c.type);
  return n;
}

std::size_t value_offset(const StreamDefinition& def, std::size_t index) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < index && i < def.channels.size(); ++i)
    n += value_count(def.channels[i].type);
  return n;
}

std::size_t channel_data_size(const StreamDefinition& def, const Channel& c) {
  if (is_variable(c.compression)) return kVariableDataSize;
  const std::size_t samples = uses_nodes(c.compression) ? def.nodes.size() : def.frames_per_block;
  const std::size_t per_sample = is_polar(c.compression) ? 3 : 4 * value_count(c.type);
  return samples * per_sample;
}

PacketSizes& PacketSizes::operator+=(const PacketSizes& o) {
  packet_bytes += o.packet_bytes;
  header_bytes += o.header_bytes;
  payload_bytes += o.payload_bytes;
  return *this;
}

bool has_variable_channels(const StreamDefinition& def) {
  return std::any_of(def.channels.begin(), def.channels.end(),
                     [](const Channel& c) { return is_variable(c.compression); });
}

std::uint8_t format_version_for(const StreamDefinition& def) {
  return has_variable_channels(def) ? kFormatVersion : kFormatVersion1;
}

std::span<const std::string_view> definition_name_table() {
  static constexpr std::string_view kNames[] = {
#include "name_table.inc"
  };
  return kNames;
}

PacketSizes data_packet_sizes(const StreamDefinition& def) {
  PacketSizes s;
  for (const Channel& c : def.channels)
    if (!is_variable(c.compression)) s.payload_bytes += channel_data_size(def, c);
  s.header_bytes = kPacketHeaderBytes + kBlockHeaderBytes;
  s.packet_bytes = s.header_bytes + s.payload_bytes;
  return s;
}

PacketSizes definition_packet_sizes(const StreamDefinition& def) {
  return definition_packet_sizes(def, format_version_for(def));
}

PacketSizes definition_packet_sizes(const StreamDefinition& def, std::uint8_t version) {
  PacketSizes s;
  if (version >= kFormatVersion3) {
    std::vector<std::uint8_t> payload;
    append_definition_payload(def, payload, kFormatVersion3);
    // Version 5 (4.3): the character and the character count before version 3's body.
    s.payload_bytes = payload.size() + (version >= kFormatVersion5 ? 2 : 0);
  } else {
    s.payload_bytes = kDefinitionFixedBytes + 2 * def.nodes.size();
    for (const Channel& c : def.channels) s.payload_bytes += kChannelFixedBytes + c.name.size();
  }
  s.header_bytes = kPacketHeaderBytes;
  s.packet_bytes = s.header_bytes + s.payload_bytes;
  return s;
}

ErrorCode validate_definition(const StreamDefinition& def, const Limits& limits) {
  if (def.rate.numerator == 0 || def.rate.denominator == 0) return ErrorCode::BadDefinition;
  if (def.frames_per_block == 0) return ErrorCode::BadDefinition;
  if (def.frames_per_block > kMaxFramesPerBlock) return ErrorCode::LimitExceeded;
  const auto& n = def.nodes;
  if (n.empty() || n.front() != 0 || n.back() != def.frames_per_block - 1)
    return ErrorCode::BadDefinition;
  for (std::size_t i = 1; i < n.size(); ++i)
    if (n[i] <= n[i - 1]) return ErrorCode::BadDefinition;
  if (def.channels.empty()) return ErrorCode::BadDefinition;
  if (def.channels.size() > kMaxChannels) return ErrorCode::LimitExceeded;

  for (const Channel& c : def.channels) {
    if (!valid_name(c.name) || !valid_type(c.type) || !valid_class(c.channel_class))
      return ErrorCode::BadDefinition;
    const bool is_vec = c.type == ChannelType::SFVec3f;
    const bool vec_class = c.channel_class == ChannelClass::RootPosition ||
                           c.channel_class == ChannelClass::JointTranslation;
    if (is_vec != vec_class) return ErrorCode::BadDefinition;
    if (!is_known(c.compression)) return ErrorCode::UnsupportedCompression;
    if (is_vec && is_polar(c.compression)) return ErrorCode::BadDefinition;
    if (c.compression == Compression::KeyedQuat && is_vec) return ErrorCode::BadDefinition;
    if (c.compression == Compression::KeyedVec && !is_vec) return ErrorCode::BadDefinition;
    // Joint translations came with the keyed codings; the v1 paper modes never carry them.
    if (c.channel_class == ChannelClass::JointTranslation && c.compression != Compression::KeyedVec)
      return ErrorCode::BadDefinition;
  }
  std::vector<std::uint16_t> ids;
  ids.reserve(def.channels.size());
  for (const Channel& c : def.channels) ids.push_back(c.id);
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) return ErrorCode::BadDefinition;

  const std::size_t max_payload = effective_max_payload(limits);
  const PacketSizes data = data_packet_sizes(def);
  if (kBlockHeaderBytes + data.payload_bytes > max_payload) return ErrorCode::LimitExceeded;
  if (definition_packet_sizes(def).payload_bytes > max_payload) return ErrorCode::LimitExceeded;
  if (std::size_t(def.frames_per_block) * values_per_frame(def) > limits.max_block_values)
    return ErrorCode::LimitExceeded;
  return ErrorCode::Ok;
}

std::vector<std::uint16_t> default_node_pattern(std::uint16_t frames) {
  std::vector<std::uint16_t> nodes;
  if (frames <= 4) {
    for (std::uint16_t f = 0; f < frames; ++f) nodes.push_back(f);
    return nodes;
  }
  // Nodes 0 and F-1, and between 2 and F-3 about every third frame, evenly spread, rounding
  // halves down. This reproduces the paper's patterns for 30 and 15 frames and gives
  // {0,2,3,5} for 6 (see FORMAT.md "Node patterns").
  const long span = frames - 5;                             // from frame 2 to frame F-3
  const long intervals = std::max(1L, (2 * span + 3) / 6);  // round(span / 3)
  nodes.push_back(0);
  for (long i = 0; i <= intervals; ++i) {
    const long num = 2 * i * span - intervals;  // ceil(i*span/intervals - 1/2)
    const long den = 2 * intervals;
    const long offset = num >= 0 ? (num + den - 1) / den : -((-num) / den);
    const auto f = static_cast<std::uint16_t>(2 + offset);
    if (f != nodes.back()) nodes.push_back(f);
  }
  nodes.push_back(static_cast<std::uint16_t>(frames - 1));
  return nodes;
}

std::optional<Mode> mode_from_name(std::string_view name) {
  struct Named {
    std::string_view name;
    Mode mode;
  };
  static constexpr Named kModes[] = {
      {"raw", {Method::Raw, 30, Interpolation::Cubic}},
      {"paper30", {Method::Paper, 30, Interpolation::Cubic}},
      {"paper15", {Method::Paper, 15, Interpolation::Cubic}},
      {"paper6", {Method::Paper, 6, Interpolation::Cubic}},
      {"paper30q", {Method::PaperQuaternion, 30, Interpolation::Cubic}},
      {"paper15q", {Method::PaperQuaternion, 15, Interpolation::Cubic}},
      {"paper6q", {Method::PaperQuaternion, 6, Interpolation::Cubic}},
      {"keyed", {Method::Keyed, 30, Interpolation::Cubic}},
  };
  for (const Named& m : kModes)
    if (m.name == name) return m.mode;
  return std::nullopt;
}

Compression compression_for(const Mode& mode, ChannelClass channel_class) {
  const bool linear = mode.interpolation == Interpolation::Linear;
  if (mode.method == Method::Raw) return Compression::Raw;
  if (mode.method == Method::Keyed)
    return channel_class == ChannelClass::RootPosition ||
                   channel_class == ChannelClass::JointTranslation
               ? Compression::KeyedVec
               : Compression::KeyedQuat;
  switch (channel_class) {
    case ChannelClass::RootPosition:
    case ChannelClass::JointTranslation:  // (rejected by validate_definition outside Keyed)
      return linear ? Compression::Float32NodesLinear : Compression::Float32NodesCubic;
    case ChannelClass::RootOrientation:
      return Compression::Polar8;
    case ChannelClass::JointRotation:
      break;
  }
  if (mode.method == Method::PaperQuaternion)
    return linear ? Compression::Polar8NodesQuatLinear : Compression::Polar8NodesQuatCubic;
  return linear ? Compression::Polar8NodesLinear : Compression::Polar8NodesCubic;
}

Result<StreamDefinition> make_definition(const Mode& mode, FrameRate rate,
                                         std::vector<Channel> channels, std::uint16_t id) {
  StreamDefinition def;
  def.id = id;
  def.rate = rate;
  def.frames_per_block = mode.frames_per_block;
  def.nodes = default_node_pattern(mode.frames_per_block);
  def.channels = std::move(channels);
  for (Channel& c : def.channels) c.compression = compression_for(mode, c.channel_class);
  if (const ErrorCode e = validate_definition(def); e != ErrorCode::Ok) return e;
  return def;
}

ErrorCode append_packet(PacketType type, std::span<const std::uint8_t> payload,
                        std::vector<std::uint8_t>& out, std::uint8_t version) {
  if (payload.size() > kMaxPayloadBytes) return ErrorCode::InvalidArgument;
  const std::size_t start = out.size();
  out.insert(out.end(), kMagic.begin(), kMagic.end());
  put_u8(out, version);
  put_u8(out, static_cast<std::uint8_t>(type));
  put_u16(out, 0);
  put_u32(out, static_cast<std::uint32_t>(payload.size()));
  put_u32(out, 0);  // header CRC, below
  put_u32(out, 0);  // packet CRC, below
  std::uint8_t* h = out.data() + start;
  detail::store_u32(h + 12, crc32c({h, 12}));
  const std::uint32_t crc = crc32c(payload, crc32c({h, 16}));
  detail::store_u32(h + 16, crc);
  out.insert(out.end(), payload.begin(), payload.end());
  return ErrorCode::Ok;
}

Result<PacketHeader> parse_packet_header(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kPacketHeaderBytes) return ErrorCode::InvalidArgument;
  if (std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) return ErrorCode::SkippedBytes;
  const std::uint8_t* p = bytes.data();
  PacketHeader h;
  h.version = p[4];
  h.type = p[5];
  h.reserved = detail::load_u16(p + 6);
  h.payload_length = detail::load_u32(p + 8);
  h.header_crc = detail::load_u32(p + 12);
  h.packet_crc = detail::load_u32(p + 16);
  if (crc32c(bytes.first(12)) != h.header_crc) return ErrorCode::HeaderCrcMismatch;
  return h;
}

namespace {

// ---- Version 3's compact definition (FORMAT.md 4.2).

constexpr std::uint8_t kExplicitNodes = 0x01;  // definition flags
constexpr std::uint8_t kHasCompression = 0x04, kHasId = 0x08, kHasPrefix = 0x10;  // channel flags
constexpr std::uint8_t kLiteralName = 255;

int table_index(std::string_view name) {
  const auto table = definition_name_table();
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i] == name) return int(i);
  return -1;
}

// The cheapest (prefix length, suffix) coding of `name` after `previous`: a shared prefix costs a
// byte, a suffix in the table one byte, another suffix 2 + its length. Ties: the shorter prefix.
std::size_t best_prefix(std::string_view name, std::string_view previous) {
  std::size_t shared = 0;
  while (shared < name.size() && shared < previous.size() && name[shared] == previous[shared])
    ++shared;
  std::size_t best = 0, best_cost = SIZE_MAX;
  for (std::size_t p = 0; p <= shared; ++p) {
    const std::string_view suffix = name.substr(p);
    const std::size_t cost = (p ? 1 : 0) + (table_index(suffix) >= 0 ? 1 : 2 + suffix.size());
    if (cost < best_cost) best = p, best_cost = cost;
  }
  return best;
}

void append_definition_v3(const StreamDefinition& def, std::vector<std::uint8_t>& out) {
  put_u16(out, def.id);
  detail::put_varint(out, def.rate.numerator);
  detail::put_varint(out, def.rate.denominator);
  detail::put_varint(out, def.frames_per_block);
  const bool explicit_nodes = def.nodes != default_node_pattern(def.frames_per_block);
  put_u8(out, explicit_nodes ? kExplicitNodes : 0);
  if (explicit_nodes) {
    detail::put_varint(out, static_cast<std::uint32_t>(def.nodes.size()));
    for (std::size_t k = 1; k < def.nodes.size(); ++k)
      detail::put_varint(out, std::uint32_t(def.nodes[k] - def.nodes[k - 1]));
  }
  detail::put_varint(out, static_cast<std::uint32_t>(def.channels.size()));
  const Channel* prev = nullptr;
  for (const Channel& c : def.channels) {
    const bool compression = !prev || prev->compression != c.compression;
    const bool id = c.id != (prev ? prev->id + 1 : 0);
    const std::size_t p = best_prefix(c.name, prev ? std::string_view(prev->name) : "");
    put_u8(out, static_cast<std::uint8_t>((static_cast<std::uint8_t>(c.channel_class) - 1) & 3) |
                    (compression ? kHasCompression : 0) | (id ? kHasId : 0) | (p ? kHasPrefix : 0));
    if (compression) put_u8(out, static_cast<std::uint8_t>(c.compression));
    if (id) detail::put_varint(out, c.id);
    if (p) put_u8(out, static_cast<std::uint8_t>(p));
    const std::string_view suffix = std::string_view(c.name).substr(p);
    if (const int i = table_index(suffix); i >= 0) {
      put_u8(out, static_cast<std::uint8_t>(i));
    } else {
      put_u8(out, kLiteralName);
      put_u8(out, static_cast<std::uint8_t>(suffix.size()));
      out.insert(out.end(), suffix.begin(), suffix.end());
    }
    prev = &c;
  }
}

Result<StreamDefinition> parse_definition_v3(std::span<const std::uint8_t> payload,
                                             const Limits& limits) {
  detail::Reader r(payload);
  StreamDefinition def;
  def.id = r.u16();
  std::uint32_t num = 0, den = 0, frames = 0, count = 0;
  if (!detail::get_varint(r, UINT32_MAX, num) || !detail::get_varint(r, UINT32_MAX, den) ||
      !detail::get_varint(r, UINT32_MAX, frames))
    return ErrorCode::BadDefinition;
  def.rate = {num, den};
  if (frames > kMaxFramesPerBlock) return ErrorCode::LimitExceeded;
  def.frames_per_block = static_cast<std::uint16_t>(frames);
  const std::uint8_t flags = r.u8();
  if (!r.ok() || (flags & ~kExplicitNodes) != 0) return ErrorCode::BadDefinition;
  if (flags & kExplicitNodes) {
    if (!detail::get_varint(r, frames, count) || count == 0) return ErrorCode::BadDefinition;
    if (count - 1 > r.remaining()) return ErrorCode::BadDefinition;  // a byte per gap at least
    def.nodes.assign(1, 0);
    for (std::uint32_t k = 1; k < count; ++k) {
      std::uint32_t gap = 0;
      if (!detail::get_varint(r, frames, gap) || gap == 0 || def.nodes.back() + gap >= frames)
        return ErrorCode::BadDefinition;
      def.nodes.push_back(static_cast<std::uint16_t>(def.nodes.back() + gap));
    }
  } else {
    def.nodes = default_node_pattern(def.frames_per_block);
  }
  if (!detail::get_varint(r, UINT32_MAX, count)) return ErrorCode::BadDefinition;
  if (count > kMaxChannels) return ErrorCode::LimitExceeded;
  // Every entry has at least a flags byte and a name byte.
  if (std::size_t(count) * 2 > r.remaining()) return ErrorCode::BadDefinition;
  def.channels.resize(count);
  const auto table = definition_name_table();
  for (std::size_t i = 0; i < count; ++i) {
    Channel& c = def.channels[i];
    const Channel* prev = i ? &def.channels[i - 1] : nullptr;
    const std::uint8_t f = r.u8();
    if (!r.ok() || (f & 0xE0) != 0) return ErrorCode::BadDefinition;
    c.channel_class = static_cast<ChannelClass>((f & 3) + 1);
    c.type = c.channel_class == ChannelClass::RootPosition ||
                     c.channel_class == ChannelClass::JointTranslation
                 ? ChannelType::SFVec3f
                 : ChannelType::SFRotation;
    if (f & kHasCompression)
      c.compression = static_cast<Compression>(r.u8());
    else if (prev)
      c.compression = prev->compression;
    else
      return ErrorCode::BadDefinition;
    std::uint32_t id = prev ? prev->id + 1u : 0u;
    if ((f & kHasId) && !detail::get_varint(r, 0xFFFF, id)) return ErrorCode::BadDefinition;
    if (id > 0xFFFF) return ErrorCode::BadDefinition;
    c.id = static_cast<std::uint16_t>(id);
    std::size_t p = 0;
    if (f & kHasPrefix) {
      p = r.u8();
      if (!r.ok() || !prev || p == 0 || p > prev->name.size()) return ErrorCode::BadDefinition;
      c.name.assign(prev->name, 0, p);
    }
    const std::uint8_t code = r.u8();
    if (!r.ok()) return ErrorCode::BadDefinition;
    if (code == kLiteralName) {
      const std::uint8_t length = r.u8();
      const std::uint8_t* bytes = r.take(length);
      if (!r.ok()) return ErrorCode::BadDefinition;
      c.name.append(reinterpret_cast<const char*>(bytes), length);
    } else if (code < table.size()) {
      c.name.append(table[code]);
    } else {
      return ErrorCode::BadDefinition;
    }
    if (c.name.size() > kMaxNameBytes) return ErrorCode::BadDefinition;
  }
  if (!r.at_end()) return ErrorCode::BadDefinition;
  if (const ErrorCode e = validate_definition(def, limits); e != ErrorCode::Ok) return e;
  return def;
}

}  // namespace

void append_definition_payload(const StreamDefinition& def, std::vector<std::uint8_t>& out) {
  append_definition_payload(def, out, format_version_for(def));
}

void append_definition_payload(const StreamDefinition& def, std::vector<std::uint8_t>& out,
                               std::uint8_t version) {
  if (version >= kFormatVersion3) return append_definition_v3(def, out);
  put_u16(out, def.id);
  put_u32(out, def.rate.numerator);
  put_u32(out, def.rate.denominator);
  put_u16(out, def.frames_per_block);
  put_u16(out, static_cast<std::uint16_t>(def.nodes.size()));
  for (const std::uint16_t n : def.nodes) put_u16(out, n);
  put_u16(out, static_cast<std::uint16_t>(def.channels.size()));
  for (const Channel& c : def.channels) {
    put_u16(out, c.id);
    put_u32(out, static_cast<std::uint32_t>(channel_data_size(def, c)));
    put_u8(out, static_cast<std::uint8_t>(c.name.size()));
    out.insert(out.end(), c.name.begin(), c.name.end());
    put_u8(out, static_cast<std::uint8_t>(c.type));
    put_u8(out, static_cast<std::uint8_t>(c.channel_class));
    put_u8(out, static_cast<std::uint8_t>(c.compression));
  }
}

namespace {
Result<StreamDefinition> parse_definition_v1(std::span<const std::uint8_t> payload,
                                             const Limits& limits) {
  detail::Reader r(payload);
  StreamDefinition def;
  def.id = r.u16();
  def.rate.numerator = r.u32();
  def.rate.denominator = r.u32();
  def.frames_per_block = r.u16();
  const std::uint16_t node_count = r.u16();
  if (!r.ok()) return ErrorCode::BadDefinition;
  if (def.frames_per_block > kMaxFramesPerBlock) return ErrorCode::LimitExceeded;
  if (node_count == 0 || node_count > def.frames_per_block) return ErrorCode::BadDefinition;
  if (std::size_t(node_count) * 2 > r.remaining()) return ErrorCode::BadDefinition;
  def.nodes.resize(node_count);
  for (auto& n : def.nodes) n = r.u16();

  const std::uint16_t channel_count = r.u16();
  if (!r.ok()) return ErrorCode::BadDefinition;
  if (channel_count > kMaxChannels) return ErrorCode::LimitExceeded;
  // Every entry has at least a one-byte name, so this bounds the allocation by the payload.
  if (std::size_t(channel_count) * (kChannelFixedBytes + 1) > r.remaining())
    return ErrorCode::BadDefinition;
  std::vector<std::uint32_t> sizes(channel_count);
  def.channels.resize(channel_count);
  for (std::size_t i = 0; i < channel_count; ++i) {
    Channel& c = def.channels[i];
    c.id = r.u16();
    sizes[i] = r.u32();
    const std::uint8_t name_length = r.u8();
    const std::uint8_t* name = r.take(name_length);
    c.type = static_cast<ChannelType>(r.u8());
    c.channel_class = static_cast<ChannelClass>(r.u8());
    c.compression = static_cast<Compression>(r.u8());
    if (!r.ok()) return ErrorCode::BadDefinition;
    c.name.assign(reinterpret_cast<const char*>(name), name_length);
  }
  if (!r.at_end()) return ErrorCode::BadDefinition;
  if (const ErrorCode e = validate_definition(def, limits); e != ErrorCode::Ok) return e;
  for (std::size_t i = 0; i < channel_count; ++i)
    if (sizes[i] != channel_data_size(def, def.channels[i])) return ErrorCode::BadDefinition;
  return def;
}

}  // namespace

Result<StreamDefinition> parse_definition_payload(std::span<const std::uint8_t> payload,
                                                  const Limits& limits, std::uint8_t version) {
  if (version >= kFormatVersion3) return parse_definition_v3(payload, limits);
  Result<StreamDefinition> def = parse_definition_v1(payload, limits);
  if (version == 0 && !def) {
    Result<StreamDefinition> v3 = parse_definition_v3(payload, limits);
    if (v3) return v3;
  }
  return def;
}

}  // namespace hanim::codec
