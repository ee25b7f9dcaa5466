// The manifest reader's errors (one line naming what is wrong) and its numbers under a locale
// whose decimal separator is a comma.
#include <gtest/gtest.h>

#include <clocale>
#include <string>

#include "hanim/net/manifest.hpp"

namespace hanim::net {
namespace {

ManifestError refusal(const std::string& text) {
  ManifestError e;
  EXPECT_FALSE(parse_manifest(text, e)) << text;
  EXPECT_EQ(e.message.find('\n'), std::string::npos) << e.message;
  return e;
}

TEST(Manifest, ErrorsNameWhatIsWrong) {
  ManifestError e = refusal("{");
  EXPECT_EQ(e.code, ManifestErrorCode::Syntax);
  EXPECT_EQ(e.message,
            "parse error at line 1, column 2: syntax error while parsing object key - unexpected "
            "end of input; expected string literal");

  e = refusal("{\"representations\":[{\"url\":\"x\"},]}");
  EXPECT_EQ(e.code, ManifestErrorCode::Syntax);
  EXPECT_NE(e.message.find("line 1, column 33"), std::string::npos) << e.message;

  e = refusal("{\"representations\": 3}");
  EXPECT_EQ(e.code, ManifestErrorCode::WrongType);
  EXPECT_EQ(e.message, "representations: expected an array, got a number");

  e = refusal("{\"representations\":[{\"url\":\"x\"},{\"url\":\"y\",\"channels\":\"18\"}]}");
  EXPECT_EQ(e.code, ManifestErrorCode::WrongType);
  EXPECT_EQ(e.message, "representations[1].channels: expected a number, got a string");

  e = refusal("{\"live\":1,\"representations\":[]}");
  EXPECT_EQ(e.message, "live: expected a boolean, got a number");

  e = refusal("{\"representations\":[{\"url\":\"x\",\"bytes_per_s\":1e400}]}");
  EXPECT_EQ(e.code, ManifestErrorCode::OutOfRange);
  EXPECT_EQ(e.message, "number overflow parsing '1e400'");

  e = refusal("{\"representations\":[{\"id\":\"raw\"}]}");
  EXPECT_EQ(e.code, ManifestErrorCode::MissingKey);
  EXPECT_EQ(e.message, "representations[0].url: missing or empty");

  EXPECT_EQ(refusal("{}").code, ManifestErrorCode::MissingKey);
  EXPECT_EQ(refusal("[1]").message, "expected an object, got an array");
  EXPECT_EQ(refusal(std::string(kMaxManifestBytes + 1, ' ')).code, ManifestErrorCode::TooLarge);

  // Well-formed but deep: refused by the depth bound, not by the syntax.
  const std::string deep = "{\"representations\":[]," + std::string("\"x\":") +
                           std::string(40, '[') + std::string(40, ']') + "}";
  EXPECT_EQ(refusal(deep).code, ManifestErrorCode::TooDeep);
  const std::string shallow =
      "{\"representations\":[],\"x\":" + std::string(20, '[') + std::string(20, ']') + "}";
  EXPECT_TRUE(parse_manifest(shallow));

  // A missing or null key keeps its default; unknown keys are ignored.
  auto m = parse_manifest(
      "{\"name\":null,\"other\":{\"a\":[1,2]},\"representations\":[{\"url\":\"u\","
      "\"max_error_mm\":null,\"channels\":70000,\"bytes\":18446744073709551615}]}");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->name, "");
  EXPECT_EQ(m->representations[0].max_error_mm, -1);
  EXPECT_EQ(m->representations[0].channels, 65535u);          // clamped
  EXPECT_EQ(m->representations[0].bytes, 1000000000000000u);  // clamped to 1e15
}

TEST(Manifest, WritesExactNumbersAndEscapes) {
  Manifest m;
  m.name = "a\"b\\c\n";
  m.duration_s = 0.1;
  Representation r;
  r.id = "keyed-600";
  r.url = "keyed-600.hms";
  r.bytes_per_s = 599.8765432109876;
  r.bytes = 1234567890123;
  r.max_error_mm = 1.0 / 3.0;
  m.representations.push_back(r);
  const std::string text = manifest_to_json(m);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_NE(text.find("\"name\":\"a\\\"b\\\\c\\n\""), std::string::npos) << text;
  auto back = parse_manifest(text);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->name, m.name);
  EXPECT_EQ(back->duration_s, m.duration_s);  // exact: shortest round-trip text
  EXPECT_EQ(back->representations[0].bytes_per_s, r.bytes_per_s);
  EXPECT_EQ(back->representations[0].max_error_mm, r.max_error_mm);
  EXPECT_EQ(back->representations[0].bytes, r.bytes);
  EXPECT_EQ(manifest_to_json(*back), text);
}

// LC_NUMERIC with a decimal comma must change nothing: the writer once printed "%g" (0,5 under
// de_DE), which no JSON reader takes. scripts/deps.sh generates the locale.
TEST(Manifest, NumbersIgnoreTheLocale) {
  Manifest m;
  m.duration_s = 8.5;
  Representation r;
  r.id = "raw";
  r.url = "raw";
  r.bytes_per_s = 1234.5;
  r.block_seconds = 0.5;
  r.frame_rate = 29.97;
  r.max_error_mm = 0.25;
  m.representations.push_back(r);
  const std::string in_c = manifest_to_json(m);

  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr)
      << "the de_DE.UTF-8 locale is missing: run scripts/deps.sh (it generates it)";
  ASSERT_EQ(std::string(std::localeconv()->decimal_point), ",");  // the locale does bite
  const std::string in_de = manifest_to_json(m);
  ManifestError e;
  auto back = parse_manifest(in_de, e);
  std::setlocale(LC_ALL, saved.c_str());

  EXPECT_EQ(in_de, in_c);
  EXPECT_NE(in_de.find("\"bytes_per_s\":1234.5"), std::string::npos) << in_de;
  ASSERT_TRUE(back) << e.message;
  EXPECT_EQ(back->duration_s, 8.5);
  EXPECT_EQ(back->representations[0].bytes_per_s, 1234.5);
  EXPECT_EQ(back->representations[0].block_seconds, 0.5);
  EXPECT_EQ(back->representations[0].frame_rate, 29.97);
}

}  // namespace
}  // namespace hanim::net
