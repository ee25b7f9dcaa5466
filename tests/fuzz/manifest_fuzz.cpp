// libFuzzer target: the manifest reader (what a client parses from any server) on any bytes.
// Invariant beyond "no crash": what it accepts writes back as JSON that reads back to the same
// manifest (writing twice gives the same text), so a client never acts on a manifest it would
// print differently.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hanim/net/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hanim::net;
  const auto m = parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!m) return 0;
  const std::string once = manifest_to_json(*m);
  const auto again = parse_manifest(once);
  if (!again) __builtin_trap();  // the writer produced a manifest its own reader rejects
  if (manifest_to_json(*again) != once) __builtin_trap();
  return 0;
}
