// Codec golden streams (tests/data/codec/) are write-once: a golden that exists is never written
// again, whatever the environment says, so a stream of an old format version stays exactly as
// that version's encoder wrote it (docs/FORMAT.md section 12). A new golden (a new format
// version's) is written only when it does not exist yet and HANIM_WRITE_CODEC_GOLDEN=1;
// HANIM_UPDATE_GOLDEN, which rewrites the render goldens, does nothing here.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace hanim::codec::test {

struct GoldenFile {
  std::vector<std::uint8_t> bytes;  // the golden's bytes (empty when missing)
  bool written = false;             // this call created it from the encoder's bytes
  std::string problem;              // why there is no golden, or "" when bytes holds it
};

inline bool write_codec_golden_requested() {
  const char* env = std::getenv("HANIM_WRITE_CODEC_GOLDEN");
  return env != nullptr && std::string(env) == "1";
}

// The golden at `path`. Missing: written from `encoded` when `allow_write` (then reread), else
// a problem naming the switch. Never opens an existing golden for writing.
inline GoldenFile load_codec_golden(const std::filesystem::path& path,
                                    const std::vector<std::uint8_t>& encoded, bool allow_write) {
  GoldenFile g;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    if (!allow_write) {
      g.problem = path.string() +
                  " is missing; a new golden is written (once) with HANIM_WRITE_CODEC_GOLDEN=1";
      return g;
    }
    // "x" (C11): exclusive creation, so a file that appeared meanwhile is not truncated.
    std::FILE* out = std::fopen(path.string().c_str(), "wbx");
    if (out == nullptr) {
      g.problem = "cannot create " + path.string();
      return g;
    }
    const bool ok = std::fwrite(encoded.data(), 1, encoded.size(), out) == encoded.size();
    if (std::fclose(out) != 0 || !ok) {
      g.problem = "cannot write " + path.string();
      return g;
    }
    g.written = true;
  }
  std::ifstream in(path, std::ios::binary);
  g.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (g.bytes.empty()) g.problem = path.string() + " is empty or unreadable";
  return g;
}

}  // namespace hanim::codec::test
