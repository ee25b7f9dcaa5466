// libFuzzer target: the VRML97 parser on any bytes (plain or gzip: the input layer inflates a
// gzip stream wherever it finds one at the start). Nothing outside memory is read: the resolver
// refuses every URL. Invariant beyond "no crash": a world that parses without errors writes back
// as text that parses without errors again.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hanim/vrml/parser.hpp"
#include "hanim/vrml/writer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hanim::vrml;
  ParseOptions options;
  options.resolver = [](std::string_view, std::string_view) -> ResolveResult { return {}; };
  options.limits.max_nodes = 200'000;
  options.limits.max_input_bytes = 4u << 20;
  options.limits.max_array_elements = 1u << 20;
  options.limits.max_string_bytes = 1u << 20;
  options.limits.max_memory_bytes = 256u << 20;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  ParseResult r = parse_string(text, "fuzz.wrl", options);
  if (r.ok()) {
    const std::string again = write_vrml(*r.scene);
    ParseResult r2 = parse_string(again, "fuzz.wrl", options);
    if (!r2.ok()) __builtin_trap();  // the writer produced a world its own parser rejects
  }
  return 0;
}
