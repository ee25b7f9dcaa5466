#include "hanim/net/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "hanim/codec/format.hpp"

namespace hanim::net {

namespace {

std::string quote(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", unsigned(c));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string num(double d) {
  if (!std::isfinite(d)) return "0";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", d);
  return b;
}

// A JSON value, only as much as the manifest needs. Depth is bounded by the parser.
struct Value {
  enum Kind { Null, Bool, Number, String, Array, Object } kind = Null;
  double number = 0;
  bool boolean = false;
  std::string string;
  std::vector<Value> array;
  std::map<std::string, Value> object;
  const Value* get(const std::string& k) const {
    auto it = object.find(k);
    return it == object.end() ? nullptr : &it->second;
  }
  double num_or(const std::string& k, double d) const {
    const Value* v = get(k);
    return v && v->kind == Number ? v->number : d;
  }
  std::string str_or(const std::string& k) const {
    const Value* v = get(k);
    return v && v->kind == String ? v->string : std::string();
  }
};

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}
  bool parse(Value& v) {
    if (!value(v, 0)) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r'))
      ++i_;
  }
  bool lit(std::string_view w) {
    if (s_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }
  bool str(std::string& out) {
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    ++i_;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) return false;
      c = s_[i_++];
      if (c == 'u') {
        if (i_ + 4 > s_.size()) return false;
        unsigned cp = 0;
        auto r = std::from_chars(s_.data() + i_, s_.data() + i_ + 4, cp, 16);
        if (r.ptr != s_.data() + i_ + 4) return false;
        i_ += 4;
        out += cp < 0x80 ? char(cp) : '?';  // the manifest's own text is ASCII
      } else {
        out += c == 'n'   ? '\n'
               : c == 't' ? '\t'
               : c == 'r' ? '\r'
               : c == 'b' ? '\b'
               : c == 'f' ? '\f'
                          : c;
      }
    }
    if (i_ >= s_.size()) return false;
    ++i_;
    return true;
  }
  bool value(Value& v, int depth) {
    if (depth > 32) return false;
    ws();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      v.kind = Value::Object;
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
      for (;;) {
        ws();
        std::string k;
        if (!str(k)) return false;
        ws();
        if (i_ >= s_.size() || s_[i_++] != ':') return false;
        if (!value(v.object[k], depth + 1)) return false;
        ws();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
        return false;
      }
    }
    if (c == '[') {
      v.kind = Value::Array;
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
      for (;;) {
        v.array.emplace_back();
        if (!value(v.array.back(), depth + 1)) return false;
        ws();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
        return false;
      }
    }
    if (c == '"') return v.kind = Value::String, str(v.string);
    if (lit("true")) return v.kind = Value::Bool, v.boolean = true, true;
    if (lit("false")) return v.kind = Value::Bool, true;
    if (lit("null")) return true;
    v.kind = Value::Number;
    auto r = std::from_chars(s_.data() + i_, s_.data() + s_.size(), v.number);
    // from_chars also reads "nan" and "inf", which JSON does not have (and which no count can
    // be converted from).
    if (r.ec != std::errc() || !std::isfinite(v.number)) return false;
    i_ = std::size_t(r.ptr - s_.data());
    return true;
  }
  std::string_view s_;
  std::size_t i_ = 0;
};

std::uint64_t read_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

}  // namespace

std::string manifest_to_json(const Manifest& m) {
  std::string o = "{\"name\":" + quote(m.name) + ",\"live\":" + (m.live ? "true" : "false") +
                  ",\"duration_s\":" + num(m.duration_s) +
                  ",\"lead_blocks\":" + std::to_string(m.lead_blocks) +
                  ",\"skeleton_url\":" + quote(m.skeleton_url) + ",\"representations\":[";
  for (std::size_t i = 0; i < m.representations.size(); ++i) {
    const Representation& r = m.representations[i];
    if (i) o += ",";
    o += "\n{\"id\":" + quote(r.id) + ",\"mode\":" + quote(r.mode) +
         ",\"target\":" + quote(r.target) + ",\"bytes_per_s\":" + num(r.bytes_per_s) +
         ",\"max_error_mm\":" + num(r.max_error_mm) +
         ",\"frames_per_block\":" + std::to_string(r.frames_per_block) +
         ",\"block_seconds\":" + num(r.block_seconds) + ",\"frame_rate\":" + num(r.frame_rate) +
         ",\"channels\":" + std::to_string(r.channels) +
         ",\"compression\":" + quote(r.compression) + ",\"bytes\":" + std::to_string(r.bytes) +
         ",\"blocks\":" + std::to_string(r.blocks) + ",\"url\":" + quote(r.url) + "}";
  }
  return o + "]}\n";
}

std::optional<Manifest> parse_manifest(std::string_view json) {
  if (json.size() > (1u << 20)) return std::nullopt;
  Value v;
  if (!Parser(json).parse(v) || v.kind != Value::Object) return std::nullopt;
  const Value* reps = v.get("representations");
  if (!reps || reps->kind != Value::Array) return std::nullopt;
  Manifest m;
  m.name = v.str_or("name");
  const Value* live = v.get("live");
  m.live = live && live->kind == Value::Bool && live->boolean;
  m.duration_s = v.num_or("duration_s", 0);
  m.lead_blocks = std::uint32_t(std::clamp(v.num_or("lead_blocks", 2), 0.0, 100.0));
  m.skeleton_url = v.str_or("skeleton_url");
  for (const Value& r : reps->array) {
    if (r.kind != Value::Object) return std::nullopt;
    Representation x;
    x.id = r.str_or("id");
    x.mode = r.str_or("mode");
    x.target = r.str_or("target");
    x.bytes_per_s = r.num_or("bytes_per_s", 0);
    x.max_error_mm = r.num_or("max_error_mm", -1);
    x.frames_per_block = std::uint32_t(std::clamp(r.num_or("frames_per_block", 0), 0.0, 65535.0));
    x.block_seconds = r.num_or("block_seconds", 0);
    x.frame_rate = r.num_or("frame_rate", 0);
    x.channels = std::uint32_t(std::clamp(r.num_or("channels", 0), 0.0, 65535.0));
    x.compression = r.str_or("compression");
    x.bytes = std::uint64_t(std::clamp(r.num_or("bytes", 0), 0.0, 1e15));
    x.blocks = std::uint32_t(std::clamp(r.num_or("blocks", 0), 0.0, 4e9));
    x.url = r.str_or("url");
    if (x.url.empty()) return std::nullopt;
    m.representations.push_back(std::move(x));
  }
  return m;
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
    if (!p.definition) {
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

}  // namespace hanim::net
