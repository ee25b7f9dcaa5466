// The lexer's fast number paths must give bit-for-bit what the general path (from_chars) gives.
#include <gtest/gtest.h>

#include <charconv>
#include <clocale>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "hanim/vrml/parser.hpp"

namespace hanim::vrml {
namespace {

float reference_float(const std::string& text) {
  const char* b = text.data();
  if (*b == '+') ++b;
  float f = 0;
  std::from_chars(b, text.data() + text.size(), f);
  return f;
}

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

TEST(NumberParsing, FloatFastPathMatchesFromChars) {
  std::mt19937 rng(1998);
  for (int i = 0; i < 200000; ++i) {
    int digits = 1 + static_cast<int>(rng() % 9);  // crosses the 7-digit fast-path limit
    std::string text;
    if (rng() % 3 == 0) text += (rng() % 2) ? '-' : '+';
    std::string d;
    for (int k = 0; k < digits; ++k) d += static_cast<char>('0' + rng() % 10);
    int point = static_cast<int>(rng() % (digits + 2)) - 1;  // -1: no point
    if (point < 0)
      text += d;
    else
      text += d.substr(0, point) + "." + d.substr(point);
    if (text.back() == '.' && text.size() == 1) continue;
    if (rng() % 10 == 0) text += "e" + std::to_string(static_cast<int>(rng() % 20) - 10);
    Value v;
    ASSERT_TRUE(parse_field_value(FieldType::SFFloat, text, v)) << text;
    ASSERT_EQ(bits(std::get<float>(v)), bits(reference_float(text))) << text;
  }
}

TEST(NumberParsing, FloatForms) {
  const std::pair<const char*, float> cases[] = {
      {"1", 1.0f},
      {"1.", 1.0f},
      {".5", 0.5f},
      {"-.5", -0.5f},
      {"+2.25", 2.25f},
      {"0.13333", 0.13333f},
      {"1e3", 1000.0f},
      {"1.5E-2", 0.015f},
      {"0x10", 16.0f},
      {"0.0000001", 1e-7f},
      {"123456789", 123456789.0f},
  };
  for (const auto& [text, want] : cases) {
    Value v;
    ASSERT_TRUE(parse_field_value(FieldType::SFFloat, text, v)) << text;
    EXPECT_EQ(bits(std::get<float>(v)), bits(want)) << text;
  }
  for (const char* bad : {"1.5abc", "-", ".", "e5", "1..2", "--1", "nan", "inf"}) {
    Value v;
    EXPECT_FALSE(parse_field_value(FieldType::SFFloat, bad, v)) << bad;
  }
}

// Numbers out of float or double range: the largest finite value or zero, with the sign. These
// took a strtod fallback, which reads the decimal point of LC_NUMERIC.
const std::pair<const char*, double> kOutOfRange[] = {
    {"1.5e50", std::numeric_limits<float>::max()},
    {"-2.5e60", -std::numeric_limits<float>::max()},
    {"1.5e-50", 0.0},
    {"-0.5e-60", -0.0},
    {"0.000001e-45", 0.0},
    {"123456.7e40", std::numeric_limits<float>::max()},
    // Exponents past 32 bits (wasm32's long): the saturation must not wrap the sign.
    {"1.5e3000000000", std::numeric_limits<float>::max()},
    {"-1.5e-3000000000", -0.0},
    {"0.001e99999999999999999999", std::numeric_limits<float>::max()},
};

void expect_out_of_range_values() {
  for (const auto& [text, want] : kOutOfRange) {
    Value v;
    ASSERT_TRUE(parse_field_value(FieldType::SFFloat, text, v)) << text;
    EXPECT_EQ(bits(std::get<float>(v)), bits(static_cast<float>(want))) << text;
  }
  const std::pair<const char*, double> doubles[] = {
      {"1.5e400", std::numeric_limits<double>::max()},
      {"-1.5e400", -std::numeric_limits<double>::max()},
      {"2.5e-400", 0.0},
      {"1.25", 1.25},
  };
  for (const auto& [text, want] : doubles) {
    Value v;
    ASSERT_TRUE(parse_field_value(FieldType::SFTime, text, v)) << text;
    EXPECT_EQ(std::get<double>(v), want) << text;
    EXPECT_EQ(std::signbit(std::get<double>(v)), std::signbit(want)) << text;
  }
  // A whole world too: the fast path, the general path and the out-of-range path.
  auto r = parse_string(
      "#VRML V2.0 utf8\nTransform { translation 1.5 2.25e-3 1.5e50 "
      "scale 1.5e-50 0.123456789 1 }\n",
      "locale.wrl");
  ASSERT_TRUE(r.diagnostics.empty());
  const Node* t = r.scene->roots()[0];
  EXPECT_EQ(*t->get("translation"),
            Value(Vec3f{1.5f, 2.25e-3f, std::numeric_limits<float>::max()}));
  EXPECT_EQ(*t->get("scale"), Value(Vec3f{0.0f, 0.123456789f, 1.0f}));
}

TEST(NumberParsing, OutOfRangeNumbers) {
  expect_out_of_range_values();
}

// Number reading must not depend on LC_NUMERIC: under de_DE the decimal point is ','. The test
// fails, not skips, when the locale is missing (scripts/deps.sh generates it).
TEST(NumberParsing, SameNumbersUnderAGermanLocale) {
  const char* previous = std::setlocale(LC_ALL, nullptr);
  const std::string saved = previous ? previous : "C";
  ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr)
      << "locale de_DE.UTF-8 is not installed: run scripts/deps.sh (it runs localedef)";
  ASSERT_EQ(std::string(std::localeconv()->decimal_point), ",");
  expect_out_of_range_values();
  std::setlocale(LC_ALL, saved.c_str());
}

TEST(NumberParsing, Int32Forms) {
  const std::pair<const char*, std::int32_t> cases[] = {
      {"0", 0},
      {"-1", -1},
      {"+7", 7},
      {"2147483647", 2147483647},
      {"-2147483648", -2147483647 - 1},
      {"0x7F", 127},
      {"0XFF", 255},
      {"0xFFFFFFFF", -1},
  };
  for (const auto& [text, want] : cases) {
    Value v;
    ASSERT_TRUE(parse_field_value(FieldType::SFInt32, text, v)) << text;
    EXPECT_EQ(std::get<std::int32_t>(v), want) << text;
  }
  for (const char* bad : {"2147483648", "-2147483649", "1.5", "12abc", "0x", "99999999999999"}) {
    Value v;
    EXPECT_FALSE(parse_field_value(FieldType::SFInt32, bad, v)) << bad;
  }
}

TEST(NumberParsing, MFInt32RandomRoundTrip) {
  std::mt19937 rng(14772);
  std::vector<std::int32_t> want;
  std::string text = "[";
  for (int i = 0; i < 50000; ++i) {
    auto x = static_cast<std::int32_t>(rng());
    want.push_back(x);
    text += ' ' + std::to_string(x) + (i % 3 ? "," : "");
  }
  text += " ]";
  Value v;
  ASSERT_TRUE(parse_field_value(FieldType::MFInt32, text, v));
  EXPECT_EQ(std::get<std::vector<std::int32_t>>(v), want);
}

}  // namespace
}  // namespace hanim::vrml
