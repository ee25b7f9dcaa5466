#include "hanim/stream/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "hanim/codec/format.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/core/diagnostics.hpp"

namespace hanim::stream {

namespace {
constexpr core::CodeText<ManifestErrorCode> kManifestRows[] = {
    {ManifestErrorCode::TooLarge, "too-large", "manifest over the size limit"},
    {ManifestErrorCode::Syntax, "syntax", "not JSON"},
    {ManifestErrorCode::TooDeep, "too-deep", "JSON nested too deeply"},
    {ManifestErrorCode::NotAnObject, "not-an-object", "manifest is not a JSON object"},
    {ManifestErrorCode::MissingKey, "missing-key", "required key missing"},
    {ManifestErrorCode::WrongType, "wrong-type", "key holds the wrong JSON type"},
    {ManifestErrorCode::OutOfRange, "out-of-range", "number out of range"},
};
constexpr core::CodeTable kManifestCodes(kManifestRows);
static_assert(kManifestCodes.distinct(), "a code, name or text twice in the manifest table");
}  // namespace

std::string_view code_name(ManifestErrorCode code) {
  return kManifestCodes.name(code);
}

std::string_view message_text(ManifestErrorCode code) {
  return kManifestCodes.text(code);
}

namespace {

using nlohmann::json;

const char* type_text(const json& v) {
  switch (v.type()) {
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::null:
      return "null";
    default:
      return v.is_number() ? "a number" : "something else";
  }
}

// Checked reads of one object's known keys: a missing or null key keeps the default, any other
// wrong type is an error naming the key (with `where` before it: "representations[2].").
class Reader {
 public:
  Reader(const json& object, std::string where, ManifestError& error)
      : o_(object), where_(std::move(where)), error_(error) {}
  bool ok() const { return ok_; }
  void str(const char* key, std::string& out) {
    if (const json* v = get(key, json::value_t::string, "a string")) out = v->get<std::string>();
  }
  void boolean(const char* key, bool& out) {
    if (const json* v = get(key, json::value_t::boolean, "a boolean")) out = v->get<bool>();
  }
  void number(const char* key, double& out) {
    const json* v = get(key, json::value_t::number_float, "a number");
    if (!v) return;
    const double d = v->get<double>();
    if (!std::isfinite(d)) return fail(ManifestErrorCode::OutOfRange, key, "out of range");
    out = d;
  }
  // A count clamped to [0, hi]; integers are read exactly.
  template <typename T>
  void count(const char* key, T& out, double hi) {
    const json* v = get(key, json::value_t::number_float, "a number");
    if (!v) return;
    if (v->is_number_unsigned()) {
      out = T(std::min<std::uint64_t>(v->get<std::uint64_t>(), std::uint64_t(hi)));
      return;
    }
    double d = 0;
    number(key, d);
    out = T(std::clamp(d, 0.0, hi));
  }

 private:
  const json* get(const char* key, json::value_t want, const char* want_text) {
    if (!ok_) return nullptr;
    auto it = o_.find(key);
    if (it == o_.end() || it->is_null()) return nullptr;
    const bool fits = want == json::value_t::number_float ? it->is_number() : it->type() == want;
    if (fits) return &*it;
    fail(ManifestErrorCode::WrongType, key,
         std::string("expected ") + want_text + ", got " + type_text(*it));
    return nullptr;
  }
  void fail(ManifestErrorCode code, const char* key, const std::string& what) {
    ok_ = false;
    error_ = {code, where_ + key + ": " + what};
  }
  const json& o_;
  std::string where_;
  ManifestError& error_;
  bool ok_ = true;
};

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string parse_error_text(const json::exception& e) {
  std::string s = e.what();
  const std::size_t at = s.find("] ");
  return at == std::string::npos ? s : s.substr(at + 2);
}

double finite_or_zero(double d) {
  return std::isfinite(d) ? d : 0;
}

std::uint64_t read_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

}  // namespace

std::string manifest_to_json(const Manifest& m) {
  nlohmann::ordered_json reps = nlohmann::ordered_json::array();
  for (const Representation& r : m.representations) {
    reps.push_back({{"id", r.id},
                    {"mode", r.mode},
                    {"target", r.target},
                    {"bytes_per_s", finite_or_zero(r.bytes_per_s)},
                    {"max_error_mm", finite_or_zero(r.max_error_mm)},
                    {"frames_per_block", r.frames_per_block},
                    {"block_seconds", finite_or_zero(r.block_seconds)},
                    {"frame_rate", finite_or_zero(r.frame_rate)},
                    {"channels", r.channels},
                    {"compression", r.compression},
                    {"bytes", r.bytes},
                    {"blocks", r.blocks},
                    {"url", r.url}});
    // Only when offered: a manifest without them reads as before (and is written as before).
    nlohmann::ordered_json& x = reps.back();
    if (!r.definition_url.empty()) x["definition_url"] = r.definition_url;
    if (!r.block_url.empty()) x["block_url"] = r.block_url;
    if (r.live_edge >= 0) x["live_edge"] = r.live_edge;
    if (r.oldest_block >= 0) x["oldest_block"] = r.oldest_block;
    if (r.characters > 1) x["characters"] = r.characters;
  }
  const nlohmann::ordered_json o = {{"name", m.name},
                                    {"live", m.live},
                                    {"duration_s", finite_or_zero(m.duration_s)},
                                    {"lead_blocks", m.lead_blocks},
                                    {"skeleton_url", m.skeleton_url},
                                    {"representations", std::move(reps)}};
  // Strings that are not UTF-8 (a stream named from a Latin-1 file) get U+FFFD, not an exception.
  return o.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::optional<Manifest> parse_manifest(std::string_view text, ManifestError& error) {
  if (text.size() > kMaxManifestBytes) {
    error = {ManifestErrorCode::TooLarge, "over " + std::to_string(kMaxManifestBytes) + " bytes"};
    return std::nullopt;
  }
  // nlohmann's parser is not recursive, but what it builds is freed recursively: the depth
  // stays bounded. Values deeper than the bound are dropped as they are read.
  bool too_deep = false;
  const json::parser_callback_t depth_bound = [&too_deep](int depth, json::parse_event_t, json&) {
    if (depth <= kMaxManifestDepth) return true;
    too_deep = true;
    return false;
  };
  json v;
  try {
    v = json::parse(text.begin(), text.end(), depth_bound);
  } catch (const json::out_of_range& e) {  // a number no double holds: "1e400"
    error = {ManifestErrorCode::OutOfRange, parse_error_text(e)};
    return std::nullopt;
  } catch (const json::exception& e) {  // parse_error; nothing escapes the library
    error = {ManifestErrorCode::Syntax, parse_error_text(e)};
    return std::nullopt;
  }
  if (too_deep) {
    error = {ManifestErrorCode::TooDeep,
             "nested deeper than " + std::to_string(kMaxManifestDepth) + " levels"};
    return std::nullopt;
  }
  if (!v.is_object()) {
    error = {ManifestErrorCode::NotAnObject,
             std::string("expected an object, got ") + type_text(v)};
    return std::nullopt;
  }
  const auto reps = v.find("representations");
  if (reps == v.end()) {
    error = {ManifestErrorCode::MissingKey, "representations: missing"};
    return std::nullopt;
  }
  if (!reps->is_array()) {
    error = {ManifestErrorCode::WrongType,
             std::string("representations: expected an array, got ") + type_text(*reps)};
    return std::nullopt;
  }
  Manifest m;
  Reader top(v, "", error);
  top.str("name", m.name);
  top.boolean("live", m.live);
  top.number("duration_s", m.duration_s);
  top.count("lead_blocks", m.lead_blocks, 100);
  top.str("skeleton_url", m.skeleton_url);
  if (!top.ok()) return std::nullopt;
  for (std::size_t i = 0; i < reps->size(); ++i) {
    const json& r = (*reps)[i];
    const std::string where = "representations[" + std::to_string(i) + "]";
    if (!r.is_object()) {
      error = {ManifestErrorCode::WrongType, where + ": expected an object, got " + type_text(r)};
      return std::nullopt;
    }
    Representation x;
    Reader in(r, where + ".", error);
    in.str("id", x.id);
    in.str("mode", x.mode);
    in.str("target", x.target);
    in.number("bytes_per_s", x.bytes_per_s);
    in.number("max_error_mm", x.max_error_mm);
    in.count("frames_per_block", x.frames_per_block, 65535);
    in.number("block_seconds", x.block_seconds);
    in.number("frame_rate", x.frame_rate);
    in.count("channels", x.channels, 65535);
    in.str("compression", x.compression);
    in.count("bytes", x.bytes, 1e15);
    in.count("blocks", x.blocks, 4e9);
    in.str("url", x.url);
    in.str("definition_url", x.definition_url);
    in.str("block_url", x.block_url);
    in.count("characters", x.characters, 255);
    double edge = -1, oldest = -1;  // -1 (absent) or a count
    in.number("live_edge", edge);
    in.number("oldest_block", oldest);
    if (!in.ok()) return std::nullopt;
    x.live_edge = edge < 0 ? -1 : std::int64_t(std::min(edge, 9e15));
    x.oldest_block = oldest < 0 ? -1 : std::int64_t(std::min(oldest, 9e15));
    // A template without its number, or one of the pair alone, is not block addressing.
    if (x.block_url.find("{seq}") == std::string::npos || x.definition_url.empty())
      x.block_url.clear(), x.definition_url.clear();
    if (x.url.empty()) {
      error = {ManifestErrorCode::MissingKey, where + ".url: missing or empty"};
      return std::nullopt;
    }
    m.representations.push_back(std::move(x));
  }
  return m;
}

std::optional<Manifest> parse_manifest(std::string_view text) {
  ManifestError ignored;
  return parse_manifest(text, ignored);
}

PacketIndex index_packets(std::span<const std::uint8_t> bytes) {
  PacketIndex idx;
  std::size_t at = 0;
  while (at + codec::kPacketHeaderBytes <= bytes.size()) {
    auto h = codec::parse_packet_header(bytes.subspan(at));
    if (!h) return idx;
    const std::size_t size = codec::kPacketHeaderBytes + h->payload_length;
    if (size > bytes.size() - at) return idx;
    PacketRef p;
    p.offset = at;
    p.size = size;
    p.definition = h->type == std::uint8_t(codec::PacketType::ChannelDefinition);
    if (p.definition && !idx.packets.empty() && idx.packets.back().definition &&
        idx.packets.back().offset + idx.packets.back().size == at &&
        h->version >= codec::kSceneFormatVersion) {
      // Several characters: their definitions in a row are one slice (what a reader needs
      // before any block), so packets[0] is every character's.
      idx.packets.back().size += size;
      at += size;
      continue;
    }
    if (!p.definition && h->version >= codec::kSceneFormatVersion) {
      if (!codec::scene_data_extent(
              bytes.subspan(at + codec::kPacketHeaderBytes, h->payload_length), p.first_frame,
              p.frame_count))
        return idx;
    } else if (!p.definition) {
      if (h->payload_length < codec::kBlockHeaderBytes) return idx;
      const std::uint8_t* b = bytes.data() + at + codec::kPacketHeaderBytes;
      p.first_frame = read_u64(b);
      p.frame_count = std::uint32_t(b[10]) | (std::uint32_t(b[11]) << 8);
    }
    idx.packets.push_back(p);
    at += size;
  }
  idx.complete = at == bytes.size();
  return idx;
}

bool safe_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name == "." || name == "..") return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}

std::string stream_name_from_path(std::string_view path) {
  while (!path.empty() && path.back() == '/') path.remove_suffix(1);
  const std::size_t slash = path.rfind('/');
  if (slash != std::string_view::npos) path.remove_prefix(slash + 1);
  const std::size_t dot = path.find('.');
  if (dot != std::string_view::npos && dot > 0) path = path.substr(0, dot);
  std::string s;
  for (char c : path.substr(0, 64))
    s += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return s;
}

}  // namespace hanim::stream
