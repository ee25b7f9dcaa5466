// A 3x5 pixel font for contact-sheet labels ("0042", "T=1.40S"): enough to tell frames apart
// without a font library.
#include <cctype>
#include <cstdint>

#include "hanim/render/image.hpp"

namespace hanim::render {

namespace {

// Five rows of three bits, top row first, leftmost pixel in the high bit.
constexpr std::uint16_t glyph(int r0, int r1, int r2, int r3, int r4) {
  return static_cast<std::uint16_t>(r0 << 12 | r1 << 9 | r2 << 6 | r3 << 3 | r4);
}

struct Glyph {
  char c;
  std::uint16_t bits;
};

constexpr Glyph kGlyphs[] = {
    {'0', glyph(0b111, 0b101, 0b101, 0b101, 0b111)},
    {'1', glyph(0b010, 0b110, 0b010, 0b010, 0b111)},
    {'2', glyph(0b111, 0b001, 0b111, 0b100, 0b111)},
    {'3', glyph(0b111, 0b001, 0b111, 0b001, 0b111)},
    {'4', glyph(0b101, 0b101, 0b111, 0b001, 0b001)},
    {'5', glyph(0b111, 0b100, 0b111, 0b001, 0b111)},
    {'6', glyph(0b111, 0b100, 0b111, 0b101, 0b111)},
    {'7', glyph(0b111, 0b001, 0b001, 0b001, 0b001)},
    {'8', glyph(0b111, 0b101, 0b111, 0b101, 0b111)},
    {'9', glyph(0b111, 0b101, 0b111, 0b001, 0b111)},
    {'A', glyph(0b010, 0b101, 0b111, 0b101, 0b101)},
    {'B', glyph(0b110, 0b101, 0b110, 0b101, 0b110)},
    {'C', glyph(0b011, 0b100, 0b100, 0b100, 0b011)},
    {'D', glyph(0b110, 0b101, 0b101, 0b101, 0b110)},
    {'E', glyph(0b111, 0b100, 0b110, 0b100, 0b111)},
    {'F', glyph(0b111, 0b100, 0b110, 0b100, 0b100)},
    {'G', glyph(0b011, 0b100, 0b101, 0b101, 0b011)},
    {'H', glyph(0b101, 0b101, 0b111, 0b101, 0b101)},
    {'I', glyph(0b111, 0b010, 0b010, 0b010, 0b111)},
    {'J', glyph(0b001, 0b001, 0b001, 0b101, 0b010)},
    {'K', glyph(0b101, 0b101, 0b110, 0b101, 0b101)},
    {'L', glyph(0b100, 0b100, 0b100, 0b100, 0b111)},
    {'M', glyph(0b101, 0b111, 0b111, 0b101, 0b101)},
    {'N', glyph(0b110, 0b101, 0b101, 0b101, 0b101)},
    {'O', glyph(0b010, 0b101, 0b101, 0b101, 0b010)},
    {'P', glyph(0b110, 0b101, 0b110, 0b100, 0b100)},
    {'Q', glyph(0b010, 0b101, 0b101, 0b110, 0b011)},
    {'R', glyph(0b110, 0b101, 0b110, 0b101, 0b101)},
    {'S', glyph(0b011, 0b100, 0b010, 0b001, 0b110)},
    {'T', glyph(0b111, 0b010, 0b010, 0b010, 0b010)},
    {'U', glyph(0b101, 0b101, 0b101, 0b101, 0b111)},
    {'V', glyph(0b101, 0b101, 0b101, 0b101, 0b010)},
    {'W', glyph(0b101, 0b101, 0b111, 0b111, 0b101)},
    {'X', glyph(0b101, 0b101, 0b010, 0b101, 0b101)},
    {'Y', glyph(0b101, 0b101, 0b010, 0b010, 0b010)},
    {'Z', glyph(0b111, 0b001, 0b010, 0b100, 0b111)},
    {' ', glyph(0, 0, 0, 0, 0)},
    {'.', glyph(0, 0, 0, 0, 0b010)},
    {':', glyph(0, 0b010, 0, 0b010, 0)},
    {'=', glyph(0, 0b111, 0, 0b111, 0)},
    {'-', glyph(0, 0, 0b111, 0, 0)},
    {'/', glyph(0b001, 0b001, 0b010, 0b100, 0b100)},
    {'_', glyph(0, 0, 0, 0, 0b111)},
    {'(', glyph(0b001, 0b010, 0b010, 0b010, 0b001)},
    {')', glyph(0b100, 0b010, 0b010, 0b010, 0b100)},
    {'#', glyph(0b101, 0b111, 0b101, 0b111, 0b101)},
};

constexpr std::uint16_t kUnknown = glyph(0b111, 0b111, 0b111, 0b111, 0b111);

std::uint16_t lookup(char c) {
  c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const Glyph& g : kGlyphs)
    if (g.c == c) return g.bits;
  return kUnknown;
}

}  // namespace

void draw_label(Image& image, int x, int y, std::string_view text, const std::uint8_t rgba[4],
                int scale) {
  if (scale < 1) scale = 1;
  int pen = x;
  for (char c : text) {
    std::uint16_t bits = lookup(c);
    for (int row = 0; row < 5; ++row)
      for (int col = 0; col < 3; ++col) {
        if (!(bits >> ((4 - row) * 3 + (2 - col)) & 1)) continue;
        for (int dy = 0; dy < scale; ++dy)
          for (int dx = 0; dx < scale; ++dx) {
            int px = pen + col * scale + dx, py = y + row * scale + dy;
            if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
            std::uint8_t* p = image.pixel(px, py);
            for (int k = 0; k < 4; ++k) p[k] = rgba[k];
          }
      }
    pen += 4 * scale;  // 3 pixels of glyph and 1 of spacing
  }
}

}  // namespace hanim::render
