// libFuzzer target: the BVH reader, writer and clip conversion on any bytes. Invariants beyond
// "no crash": a document that reads back writes as text that reads back equal, and converts to
// a clip and back to channel values without failing.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hanim/hanim/bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hanim;
  if (size > (1u << 20)) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  BvhReadResult r = read_bvh(text, "fuzz.bvh");
  if (!r.ok) return 0;
  // Keep the work per input bounded: huge frame counts are valid but slow to round-trip.
  if (r.document.values.size() > 200'000) return 0;
  BvhReadResult again = read_bvh(write_bvh(r.document), "again.bvh");
  if (!again.ok || !(again.document == r.document)) __builtin_trap();
  Clip clip = bvh_to_clip(r.document);
  BvhDocument back;
  std::vector<Diagnostic> ds;
  if (!clip_to_bvh(clip, r.document.skeleton, back, ds)) __builtin_trap();
  return 0;
}
