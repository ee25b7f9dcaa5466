// Text and FontStyle (clauses 6.47, 6.20): fonts through fontconfig, outlines through FreeType
// (loaded unscaled, so a glyph's triangles are built once in em units and serve every size),
// flattened, triangulated with their holes (text_outline.cpp), then placed per line.
// HANIM_RENDER_FONTCONFIG=0 (the web, which has FreeType but no fontconfig): the DejaVu files
// fontconfig chooses on Debian for the generic families, looked for by name in a directory
// (kFontFiles below), so the same glyphs are drawn.
#include "hanim/render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_OUTLINE_H
#if HANIM_RENDER_FONTCONFIG
#include <fontconfig/fontconfig.h>
#endif

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>

#include "text_internal.hpp"

namespace hanim::render {

namespace {

using text_detail::P2;

// Curves are flattened to within this fraction of the em: at 100 pixels to the em, half a
// pixel. Coarser shows at large sizes; finer costs triangles, which is what a software
// rasteriser spends its time on with many glyphs (see PERFORMANCE.md).
constexpr double kFlatness = 1.0 / 200;
constexpr int kMaxCurveSegments = 16;
// Glyphs cached per TextFonts before the cache is dropped and starts again: a world of every
// CJK character cannot grow it without bound (a glyph is about 2 KB).
constexpr std::size_t kMaxCachedGlyphs = 65536;

#if HANIM_RENDER_FONTCONFIG
constexpr int kWeightRegular = FC_WEIGHT_REGULAR, kWeightBold = FC_WEIGHT_BOLD;
constexpr int kSlantRoman = FC_SLANT_ROMAN, kSlantItalic = FC_SLANT_ITALIC;
#else
// fontconfig's values, so the two builds read alike.
constexpr int kWeightRegular = 80, kWeightBold = 200;
constexpr int kSlantRoman = 0, kSlantItalic = 100;

// What Debian's fontconfig matches for each generic family and style with fonts-dejavu-core and
// fonts-dejavu-extra installed (fc-match serif:bold and so on), and the family names that
// match the same files exactly. The first file found in the directories is used.
struct FontFile {
  const char* generic;  // "serif", "sans-serif", "monospace"
  const char* family;   // the family name as a FontStyle may give it
  int weight, slant;
  const char* file;
};
constexpr FontFile kFontFiles[] = {
    {"serif", "DejaVu Serif", kWeightRegular, kSlantRoman, "DejaVuSerif.ttf"},
    {"serif", "DejaVu Serif", kWeightBold, kSlantRoman, "DejaVuSerif-Bold.ttf"},
    {"serif", "DejaVu Serif", kWeightRegular, kSlantItalic, "DejaVuSerif-Italic.ttf"},
    {"serif", "DejaVu Serif", kWeightBold, kSlantItalic, "DejaVuSerif-BoldItalic.ttf"},
    {"sans-serif", "DejaVu Sans", kWeightRegular, kSlantRoman, "DejaVuSans.ttf"},
    {"sans-serif", "DejaVu Sans", kWeightBold, kSlantRoman, "DejaVuSans-Bold.ttf"},
    {"sans-serif", "DejaVu Sans", kWeightRegular, kSlantItalic, "DejaVuSans-Oblique.ttf"},
    {"sans-serif", "DejaVu Sans", kWeightBold, kSlantItalic, "DejaVuSans-BoldOblique.ttf"},
    {"monospace", "DejaVu Sans Mono", kWeightRegular, kSlantRoman, "DejaVuSansMono.ttf"},
    {"monospace", "DejaVu Sans Mono", kWeightBold, kSlantRoman, "DejaVuSansMono-Bold.ttf"},
    {"monospace", "DejaVu Sans Mono", kWeightRegular, kSlantItalic, "DejaVuSansMono-Oblique.ttf"},
    {"monospace", "DejaVu Sans Mono", kWeightBold, kSlantItalic, "DejaVuSansMono-BoldOblique.ttf"},
};
#endif

struct Glyph {
  std::vector<vrml::Vec2f> points;  // em units, origin at the glyph's origin
  std::vector<std::uint32_t> indices;
  float advance = 0;  // em units
  double area = 0;
};

// A glyph of the texture font: FreeType's antialiased bitmap at kTextTexturePixels to the em,
// hinted, and its placement in pixels from the glyph's origin (y up).
struct GlyphBitmap {
  int left = 0, top = 0;  // the bitmap's top-left corner
  int width = 0, rows = 0;
  std::vector<std::uint8_t> coverage;  // rows top to bottom, `width` bytes each
  float advance = 0;                   // em units: the hinted advance, whole pixels of the em
};

struct Face {
  FT_Face ft = nullptr;
  bool sized = false;  // FT_Set_Pixel_Sizes done (the texture font's size)
  std::unordered_map<FT_UInt, GlyphBitmap> bitmaps;
  std::string file;
  double units = 2048;
  float ascender = 0.8f, descender = 0.2f;  // em units, both >= 0
  bool embolden = false;
  bool has_matrix = false;
  FT_Matrix matrix{};
  std::unordered_map<FT_UInt, Glyph> glyphs;
  std::unordered_map<char32_t, int> fallback_of;  // character -> face, -1 none
  std::string fc_family;                          // the pattern's family, for the sort
  int weight = kWeightRegular, slant = kSlantRoman;
#if HANIM_RENDER_FONTCONFIG
  // Fonts fontconfig sorts after this one for its pattern, for characters it lacks (lazily).
  bool sorted = false;
  std::vector<std::pair<FcPattern*, FcCharSet*>> fallbacks;
#endif
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

struct TextFonts::Impl {
  std::mutex mu;
  FT_Library ft = nullptr;
#if HANIM_RENDER_FONTCONFIG
  FcConfig* config = nullptr;
#else
  std::vector<std::string> dirs;  // where kFontFiles are looked for, in order
#endif
  std::vector<std::unique_ptr<Face>> faces;
  std::map<std::string, int> face_of_key;  // file|index|embolden|matrix -> faces
  std::map<std::string, int> match_of;     // family|weight|slant -> faces, -1 none
  std::size_t cached_glyphs = 0;

  // Between builds only (a build holds pointers to glyphs): drop the glyphs when there are many.
  void trim() {
    if (cached_glyphs < kMaxCachedGlyphs) return;
    for (auto& face : faces) face->glyphs.clear(), face->bitmaps.clear();
    cached_glyphs = 0;
  }

  ~Impl() {
    for (auto& f : faces) {
#if HANIM_RENDER_FONTCONFIG
      for (auto& [p, cs] : f->fallbacks) FcPatternDestroy(p);
#endif
      if (f->ft) FT_Done_Face(f->ft);
    }
    if (ft) FT_Done_FreeType(ft);
#if HANIM_RENDER_FONTCONFIG
    if (config) FcConfigDestroy(config);
#endif
  }

  // A 2x2 transform of the outlines (fontconfig's synthetic oblique), row-major.
  struct Matrix {
    double xx, xy, yx, yy;
  };

  // The face of `file` (its face `index`), opened once; -1 when FreeType cannot open it as
  // outlines.
  int open(const char* file, int index, bool embolden, const Matrix* mx) {
    std::string key = std::string(file) + "|" + std::to_string(index) + "|" + (embolden ? "b" : "");
    if (mx)
      key += "|" + std::to_string(mx->xx) + "," + std::to_string(mx->xy) + "," +
             std::to_string(mx->yx) + "," + std::to_string(mx->yy);
    if (auto it = face_of_key.find(key); it != face_of_key.end()) return it->second;
    const bool has_matrix = mx != nullptr;
    int result = -1;
    FT_Face face = nullptr;
    if (ft && FT_New_Face(ft, file, index, &face) == 0) {
      if (FT_IS_SCALABLE(face) && face->units_per_EM > 0) {
        auto f = std::make_unique<Face>();
        f->ft = face;
        f->file = file;
        f->units = face->units_per_EM;
        if (face->ascender > 0 || face->descender < 0) {
          f->ascender = float(face->ascender / f->units);
          f->descender = float(-face->descender / f->units);
        }
        f->embolden = embolden;
        if (has_matrix) {
          f->has_matrix = true;
          f->matrix = {FT_Fixed(mx->xx * 65536), FT_Fixed(mx->xy * 65536), FT_Fixed(mx->yx * 65536),
                       FT_Fixed(mx->yy * 65536)};
        }
        faces.push_back(std::move(f));
        result = static_cast<int>(faces.size() - 1);
      } else {
        FT_Done_Face(face);
      }
    }
    face_of_key[key] = result;
    return result;
  }

  // match()'s cache key.
  static std::string match_key(const std::string& family, int weight, int slant, bool exact) {
    return family + "|" + std::to_string(weight) + "|" + std::to_string(slant) +
           (exact ? "|e" : "");
  }

  // match()'s end: the face found notes the family and style it was first asked for (its
  // fallbacks are sorted for them), and the answer is cached.
  int matched(const std::string& key, int result, const std::string& family, int weight,
              int slant) {
    if (result >= 0) {
      Face& f = *faces[result];
      if (f.fc_family.empty()) f.fc_family = family, f.weight = weight, f.slant = slant;
    }
    match_of[key] = result;
    return result;
  }

#if HANIM_RENDER_FONTCONFIG
  // The face a matched pattern names (open()).
  int open(FcPattern* m) {
    FcChar8* file = nullptr;
    if (FcPatternGetString(m, FC_FILE, 0, &file) != FcResultMatch || !file) return -1;
    int index = 0;
    FcPatternGetInteger(m, FC_INDEX, 0, &index);
    FcBool embolden = FcFalse;
    FcPatternGetBool(m, FC_EMBOLDEN, 0, &embolden);
    FcMatrix* fm = nullptr;
    const bool has_matrix = FcPatternGetMatrix(m, FC_MATRIX, 0, &fm) == FcResultMatch && fm;
    Matrix mx{};
    if (has_matrix) mx = {fm->xx, fm->xy, fm->yx, fm->yy};
    return open(reinterpret_cast<const char*>(file), index, embolden, has_matrix ? &mx : nullptr);
  }

  // Fontconfig's best face for a family and style. `exact`: only when the face's family is the
  // one asked for or one fontconfig's configuration puts in its place (a metric-compatible
  // alias such as Liberation Sans for Arial), not a generic family's default; a generic name
  // takes whatever fontconfig gives.
  int match(const std::string& family, int weight, int slant, bool exact) {
    const std::string key = match_key(family, weight, slant, exact);
    if (auto it = match_of.find(key); it != match_of.end()) return it->second;
    int result = -1;
    if (config) {
      FcPattern* p = FcPatternCreate();
      FcPatternAddString(p, FC_FAMILY, reinterpret_cast<const FcChar8*>(family.c_str()));
      FcPatternAddInteger(p, FC_WEIGHT, weight);
      FcPatternAddInteger(p, FC_SLANT, slant);
      FcPatternAddBool(p, FC_SCALABLE, FcTrue);
      FcConfigSubstitute(config, p, FcMatchPattern);
      FcDefaultSubstitute(p);
      // The substituted pattern lists the family (bound strongly), the aliases that stand for
      // it (bound "same": metric-compatible ones), then weakly bound defaults.
      std::set<std::string> names;
      FcValue v;
      FcValueBinding binding;
      for (int i = 0;
           exact && FcPatternGetWithBinding(p, FC_FAMILY, i, &v, &binding) == FcResultMatch; ++i)
        if (v.type == FcTypeString && binding != FcValueBindingWeak)
          names.insert(lower(reinterpret_cast<const char*>(v.u.s)));
      FcChar8* name = nullptr;
      FcResult res = FcResultNoMatch;
      FcPattern* m = FcFontMatch(config, p, &res);
      if (m) {
        bool ok = !exact;
        for (int i = 0; !ok && FcPatternGetString(m, FC_FAMILY, i, &name) == FcResultMatch; ++i)
          ok = names.count(lower(reinterpret_cast<const char*>(name))) > 0;
        if (ok) result = open(m);
        FcPatternDestroy(m);
      }
      FcPatternDestroy(p);
    }
    return matched(key, result, family, weight, slant);
  }

  // A face that has character `c`, for text whose face `primary` lacks it; -1 when none does.
  int fallback(int primary, char32_t c) {
    Face& f = *faces[primary];
    if (auto it = f.fallback_of.find(c); it != f.fallback_of.end()) return it->second;
    if (!f.sorted && config) {
      f.sorted = true;
      FcPattern* p = FcPatternCreate();
      const std::string family = f.fc_family.empty() ? "serif" : f.fc_family;
      FcPatternAddString(p, FC_FAMILY, reinterpret_cast<const FcChar8*>(family.c_str()));
      FcPatternAddInteger(p, FC_WEIGHT, f.weight);
      FcPatternAddInteger(p, FC_SLANT, f.slant);
      FcPatternAddBool(p, FC_SCALABLE, FcTrue);
      FcConfigSubstitute(config, p, FcMatchPattern);
      FcDefaultSubstitute(p);
      FcResult res = FcResultNoMatch;
      if (FcFontSet* set = FcFontSort(config, p, FcTrue, nullptr, &res)) {
        for (int i = 0; i < set->nfont; ++i) {
          FcPattern* m = FcFontRenderPrepare(config, p, set->fonts[i]);
          FcCharSet* cs = nullptr;
          if (m && FcPatternGetCharSet(m, FC_CHARSET, 0, &cs) == FcResultMatch)
            f.fallbacks.emplace_back(m, cs);  // cs belongs to m
          else if (m)
            FcPatternDestroy(m);
        }
        FcFontSetDestroy(set);
      }
      FcPatternDestroy(p);
    }
    int result = -1;
    for (auto& [m, cs] : faces[primary]->fallbacks) {
      if (!FcCharSetHasChar(cs, c)) continue;
      const int face = open(m);
      if (face >= 0 && FT_Get_Char_Index(faces[face]->ft, c) != 0) {
        result = face;
        break;
      }
    }
    faces[primary]->fallback_of[c] = result;
    return result;
  }
#else
  // The first of kFontFiles for the family (generic, or by name when `exact`) and style that is
  // in one of the directories; else, as fontconfig does, the family's upright face slanted
  // (its oblique matrix) or its regular face emboldened; -1 when none is there.
  int match(const std::string& family, int weight, int slant, bool exact) {
    const std::string key = match_key(family, weight, slant, exact);
    if (auto it = match_of.find(key); it != match_of.end()) return it->second;
    const std::string want = lower(family);
    static constexpr Matrix kOblique{1, 0.2, 0, 1};  // fontconfig's synthetic oblique
    auto find = [&](int w, int sl, bool embolden, const Matrix* mx) {
      for (const FontFile& f : kFontFiles) {
        if (f.weight != w || f.slant != sl) continue;
        if (exact ? lower(f.family) != want : want != f.generic) continue;
        for (const std::string& d : dirs) {
          const std::string path = d + "/" + f.file;
          std::FILE* probe = std::fopen(path.c_str(), "rb");
          if (!probe) continue;
          std::fclose(probe);
          if (const int face = open(path.c_str(), 0, embolden, mx); face >= 0) return face;
        }
      }
      return -1;
    };
    const bool bold = weight == kWeightBold, italic = slant == kSlantItalic;
    int result = find(weight, slant, false, nullptr);
    if (result < 0 && italic) result = find(weight, kSlantRoman, false, &kOblique);
    if (result < 0 && bold) result = find(kWeightRegular, slant, true, nullptr);
    if (result < 0 && bold && italic) result = find(kWeightRegular, kSlantRoman, true, &kOblique);
    return matched(key, result, family, weight, slant);
  }

  // A face that has character `c`, for text whose face `primary` lacks it: the faces of the
  // other families of the same style, then of any style (as fontconfig's sort puts DejaVu's own
  // families first); -1 when none does.
  int fallback(int primary, char32_t c) {
    Face& f = *faces[primary];
    if (auto it = f.fallback_of.find(c); it != f.fallback_of.end()) return it->second;
    const int weight = f.weight, slant = f.slant;
    int result = -1;
    for (int pass = 0; pass < 2 && result < 0; ++pass)
      for (const FontFile& ff : kFontFiles) {
        if (pass == 0 && (ff.weight != weight || ff.slant != slant)) continue;
        const int face = match(ff.generic, ff.weight, ff.slant, false);
        if (face >= 0 && face != primary && FT_Get_Char_Index(faces[face]->ft, c) != 0) {
          result = face;
          break;
        }
      }
    faces[primary]->fallback_of[c] = result;
    return result;
  }
#endif

  // The texture font's bitmap of glyph `index`, rendered once: loaded hinted at
  // kTextTexturePixels to the em, emboldened and slanted as the outlines are, rasterised with
  // 256 levels of coverage.
  const GlyphBitmap& bitmap(Face& f, FT_UInt index) {
    if (auto it = f.bitmaps.find(index); it != f.bitmaps.end()) return it->second;
    ++cached_glyphs;
    GlyphBitmap& b = f.bitmaps[index];
    if (!f.sized) {
      if (FT_Set_Pixel_Sizes(f.ft, 0, kTextTexturePixels) != 0) return b;
      f.sized = true;
    }
    if (FT_Load_Glyph(f.ft, index, FT_LOAD_DEFAULT | FT_LOAD_NO_BITMAP) != 0) return b;
    FT_GlyphSlot slot = f.ft->glyph;
    FT_Pos advance = slot->advance.x;  // 26.6 pixels, whole pixels when hinted
    if (slot->format == FT_GLYPH_FORMAT_OUTLINE) {
      if (f.embolden) {
        // The outlines' strength (a 24th of the em), in whole 64ths of a pixel.
        const FT_Pos strength = FT_Pos(kTextTexturePixels * 64 / 24);
        FT_Outline_Embolden(&slot->outline, strength);
        advance += strength;
      }
      if (f.has_matrix) FT_Outline_Transform(&slot->outline, &f.matrix);
    }
    b.advance = float(double(advance) / 64 / kTextTexturePixels);
    if (FT_Render_Glyph(slot, FT_RENDER_MODE_NORMAL) != 0) return b;
    const FT_Bitmap& bm = slot->bitmap;
    if (bm.pixel_mode != FT_PIXEL_MODE_GRAY || bm.num_grays != 256) return b;
    b.left = slot->bitmap_left;
    b.top = slot->bitmap_top;
    b.width = static_cast<int>(bm.width);
    b.rows = static_cast<int>(bm.rows);
    b.coverage.resize(static_cast<std::size_t>(b.width) * b.rows);
    for (int y = 0; y < b.rows; ++y)
      std::memcpy(b.coverage.data() + static_cast<std::size_t>(y) * b.width,
                  bm.buffer + static_cast<std::ptrdiff_t>(y) * bm.pitch,
                  static_cast<std::size_t>(b.width));
    return b;
  }

  const Glyph& glyph(Face& f, FT_UInt index) {
    if (auto it = f.glyphs.find(index); it != f.glyphs.end()) return it->second;
    ++cached_glyphs;
    Glyph& g = f.glyphs[index];
    if (FT_Load_Glyph(f.ft, index, FT_LOAD_NO_SCALE) != 0) return g;
    FT_GlyphSlot slot = f.ft->glyph;
    g.advance = float(slot->advance.x / f.units);
    if (slot->format != FT_GLYPH_FORMAT_OUTLINE) return g;
    FT_Outline* outline = &slot->outline;
    if (f.embolden) {
      // As FreeType's FT_GlyphSlot_Embolden: a 24th of the em.
      const FT_Pos strength = FT_Pos(f.units / 24);
      FT_Outline_Embolden(outline, strength);
      g.advance += float(strength / f.units);
    }
    if (f.has_matrix) FT_Outline_Transform(outline, &f.matrix);
    struct Sink {
      std::vector<std::vector<P2>> contours;
      P2 at;
      double tolerance;
      void point(P2 p) {
        contours.back().push_back(p);
        at = p;
      }
      int segments(double deviation) const {
        const int n = static_cast<int>(std::ceil(std::sqrt(deviation / tolerance)));
        return std::clamp(n, 1, kMaxCurveSegments);
      }
    } sink;
    sink.tolerance = kFlatness * f.units;
    FT_Outline_Funcs funcs{};
    funcs.move_to = [](const FT_Vector* to, void* user) {
      auto* s = static_cast<Sink*>(user);
      s->contours.emplace_back();
      s->point({double(to->x), double(to->y)});
      return 0;
    };
    funcs.line_to = [](const FT_Vector* to, void* user) {
      static_cast<Sink*>(user)->point({double(to->x), double(to->y)});
      return 0;
    };
    funcs.conic_to = [](const FT_Vector* c, const FT_Vector* to, void* user) {
      auto* s = static_cast<Sink*>(user);
      const P2 a = s->at, b{double(c->x), double(c->y)}, e{double(to->x), double(to->y)};
      // The chord of a quadratic strays at most |a - 2b + e| / (4 n^2) from it with n steps.
      const double d = std::hypot(a.x - 2 * b.x + e.x, a.y - 2 * b.y + e.y) / 4;
      const int n = s->segments(d);
      for (int i = 1; i <= n; ++i) {
        const double t = double(i) / n, u = 1 - t;
        s->point({u * u * a.x + 2 * u * t * b.x + t * t * e.x,
                  u * u * a.y + 2 * u * t * b.y + t * t * e.y});
      }
      return 0;
    };
    funcs.cubic_to = [](const FT_Vector* c1, const FT_Vector* c2, const FT_Vector* to, void* user) {
      auto* s = static_cast<Sink*>(user);
      const P2 a = s->at, b{double(c1->x), double(c1->y)}, c{double(c2->x), double(c2->y)},
               e{double(to->x), double(to->y)};
      // A cubic's second derivative is at most 6 max(|a - 2b + c|, |b - 2c + e|); the chord
      // error is that times h^2 / 8.
      const double d = 0.75 * std::max(std::hypot(a.x - 2 * b.x + c.x, a.y - 2 * b.y + c.y),
                                       std::hypot(b.x - 2 * c.x + e.x, b.y - 2 * c.y + e.y));
      const int n = s->segments(d);
      for (int i = 1; i <= n; ++i) {
        const double t = double(i) / n, u = 1 - t;
        const double w0 = u * u * u, w1 = 3 * u * u * t, w2 = 3 * u * t * t, w3 = t * t * t;
        s->point(
            {w0 * a.x + w1 * b.x + w2 * c.x + w3 * e.x, w0 * a.y + w1 * b.y + w2 * c.y + w3 * e.y});
      }
      return 0;
    };
    if (FT_Outline_Decompose(outline, &funcs, &sink) != 0) return g;
    text_detail::OutlineMesh mesh = text_detail::triangulate_contours(std::move(sink.contours));
    const float scale = float(1 / f.units);
    g.points.reserve(mesh.points.size());
    for (const vrml::Vec2f& p : mesh.points) g.points.push_back({p.x * scale, p.y * scale});
    g.indices = std::move(mesh.indices);
    g.area = mesh.area / (f.units * f.units);
    return g;
  }
};

namespace {

std::mutex system_mutex;
std::unique_ptr<TextFonts> system_fonts;
#if !HANIM_RENDER_FONTCONFIG
const std::string kSystemFontDir = HANIM_RENDER_FONT_DIR;
#endif

}  // namespace

#if !HANIM_RENDER_FONTCONFIG
TextFonts::TextFonts() : TextFonts(std::span<const std::string>(&kSystemFontDir, 1)) {}

TextFonts::TextFonts(std::span<const std::string> dirs) : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->ft) != 0) impl_->ft = nullptr;
  impl_->dirs.assign(dirs.begin(), dirs.end());
}
#else
TextFonts::TextFonts() : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->ft) != 0) impl_->ft = nullptr;
  impl_->config = FcInitLoadConfigAndFonts();
}

TextFonts::TextFonts(std::span<const std::string> dirs) : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->ft) != 0) impl_->ft = nullptr;
  impl_->config = FcConfigCreate();
  if (impl_->config) {
    // The user's cache directory, as the system configuration names it: without one,
    // fontconfig complains on stderr that it has nowhere to write the directories' caches.
    static const char kCache[] =
        "<?xml version=\"1.0\"?><fontconfig><cachedir prefix=\"xdg\">fontconfig</cachedir>"
        "</fontconfig>";
    FcConfigParseAndLoadFromMemory(impl_->config, reinterpret_cast<const FcChar8*>(kCache),
                                   FcFalse);
    for (const std::string& d : dirs)
      FcConfigAppFontAddDir(impl_->config, reinterpret_cast<const FcChar8*>(d.c_str()));
    FcConfigBuildFonts(impl_->config);
  }
}
#endif

TextFonts::~TextFonts() = default;

TextFonts& TextFonts::system() {
  std::lock_guard lock(system_mutex);
  if (!system_fonts) system_fonts = std::make_unique<TextFonts>();
  return *system_fonts;
}

void TextFonts::reset_system() {
  std::lock_guard lock(system_mutex);
  system_fonts.reset();
}

namespace {

// Decodes UTF-8 strictly (no overlong forms, surrogates or values past U+10FFFF); each bad
// sequence gives one U+FFFD. Stops after `limit` characters.
std::vector<char32_t> decode_utf8(const std::string& s, std::size_t limit, std::size_t& bad) {
  std::vector<char32_t> out;
  out.reserve(std::min(s.size(), limit));
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n && out.size() < limit;) {
    const unsigned char c = p[i];
    if (c < 0x80) {
      out.push_back(c);
      ++i;
      continue;
    }
    int len = 0;
    char32_t v = 0, min = 0;
    if (c >= 0xC2 && c <= 0xDF)
      len = 2, v = c & 0x1F, min = 0x80;
    else if (c >= 0xE0 && c <= 0xEF)
      len = 3, v = c & 0x0F, min = 0x800;
    else if (c >= 0xF0 && c <= 0xF4)
      len = 4, v = c & 0x07, min = 0x10000;
    int k = 1;
    for (; len && k < len && i + k < n && (p[i + k] & 0xC0) == 0x80; ++k)
      v = (v << 6) | (p[i + k] & 0x3F);
    if (!len || k < len || v < min || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) {
      out.push_back(0xFFFD);
      ++bad;
      i += static_cast<std::size_t>(k);  // the lead and the continuation bytes read
      continue;
    }
    out.push_back(v);
    i += len;
  }
  return out;
}

bool finite(float v) {
  return std::isfinite(v);
}

// A placed glyph: which face's triangles, where along its line (em units of the line's size).
struct Placed {
  const Glyph* glyph = nullptr;         // outlines
  const GlyphBitmap* bitmap = nullptr;  // or the texture font's bitmap
  double pen = 0;                       // along the line, local units, before the line's scale
  float advance = 0;                    // em units
};

// Where each bitmap is in a glyph atlas: a shelf packing with kAtlasPadding clear texels around
// every bitmap (bilinear filtering at a quad's edge and the first mipmaps read only clear ones).
constexpr int kAtlasPadding = 2;
struct Atlas {
  std::unordered_map<const GlyphBitmap*, std::pair<int, int>> at;  // top-left texel
  int width = 0, height = 0;
};

Atlas pack(const std::vector<const GlyphBitmap*>& bitmaps) {
  Atlas a;
  double area = 0;
  int widest = 0;
  for (const GlyphBitmap* b : bitmaps) {
    area += double(b->width + kAtlasPadding) * (b->rows + kAtlasPadding);
    widest = std::max(widest, b->width);
  }
  a.width = 64;
  while (a.width < 4096 && double(a.width) * a.width < area) a.width *= 2;
  a.width = std::max(a.width, widest + 2 * kAtlasPadding);
  int x = kAtlasPadding, y = kAtlasPadding, shelf = 0;
  for (const GlyphBitmap* b : bitmaps) {
    if (x + b->width + kAtlasPadding > a.width) {
      x = kAtlasPadding;
      y += shelf + kAtlasPadding;
      shelf = 0;
    }
    a.at[b] = {x, y};
    x += b->width + kAtlasPadding;
    shelf = std::max(shelf, b->rows);
  }
  a.height = y + shelf + kAtlasPadding;
  return a;
}

struct Line {
  std::vector<Placed> glyphs;
  double natural = 0;  // extent along the line, local units
  double scale = 1;    // length / maxExtent
};

std::string hex(char32_t c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(c));
  return buf;
}

}  // namespace

struct TextBuild {
  static TextResult run(const TextInput& in);
  static GlyphOutline outline(char32_t c, const std::string& family, const std::string& style,
                              TextFonts* fonts);
  // The primary face for a FontStyle's family list and style (with diagnostics); -1: no font.
  static int primary(TextFonts::Impl& lib, std::span<const std::string> families,
                     const std::string& style, std::vector<TextDiagnostic>* diagnostics);
};

int TextBuild::primary(TextFonts::Impl& lib, std::span<const std::string> families,
                       const std::string& style, std::vector<TextDiagnostic>* diagnostics) {
  auto note = [&](WorldWarningCode code, std::string m) {
    if (diagnostics) diagnostics->push_back({code, std::move(m)});
  };
  int weight = kWeightRegular, slant = kSlantRoman;
  if (style == "BOLD") {
    weight = kWeightBold;
  } else if (style == "ITALIC") {
    slant = kSlantItalic;
  } else if (style == "BOLDITALIC") {
    weight = kWeightBold, slant = kSlantItalic;
  } else if (style != "PLAIN") {
    note(WorldWarningCode::BadTextField, "FontStyle style \"" + style +
                                             "\" is not PLAIN, BOLD, "
                                             "ITALIC or BOLDITALIC; PLAIN used");
  }
  auto generic = [](const std::string& f) -> const char* {
    if (f == "SERIF") return "serif";
    if (f == "SANS") return "sans-serif";
    if (f == "TYPEWRITER") return "monospace";
    return nullptr;
  };
  std::string tried;
  for (const std::string& f : families) {
    const char* g = generic(f);
    const int face = g ? lib.match(g, weight, slant, false) : lib.match(f, weight, slant, true);
    if (face >= 0) return face;
    tried += (tried.empty() ? "\"" : ", \"") + f + "\"";
  }
  if (!families.empty())
    note(WorldWarningCode::BadTextField,
         "no font of FontStyle family " + tried + " found; SERIF used");
  const int face = lib.match("serif", weight, slant, false);
  if (face < 0)
    note(WorldWarningCode::FontNotFound,
#if HANIM_RENDER_FONTCONFIG
         "fontconfig finds no outline font (install fonts-dejavu-core); the Text is not drawn");
#else
         "no DejaVu font in " HANIM_RENDER_FONT_DIR
         " (fonts-dejavu-core's files); the Text is "
         "not drawn");
#endif
  return face;
}

TextResult TextBuild::run(const TextInput& in) {
  TextResult r;
  auto note = [&](WorldWarningCode code, std::string m) {
    r.diagnostics.push_back({code, std::move(m)});
  };
  const FontStyleInput& fs = in.font_style;
  float size = fs.size;
  if (!(size > 0) || !finite(size)) {
    note(WorldWarningCode::BadTextField,
         "FontStyle size " + std::to_string(size) + " is not > 0; 1 used");
    size = 1;
  }
  float spacing = fs.spacing;
  if (!(spacing >= 0) || !finite(spacing)) {
    note(WorldWarningCode::BadTextField,
         "FontStyle spacing " + std::to_string(spacing) + " is not >= 0; 1 used");
    spacing = 1;
  }
  float max_extent = in.max_extent;
  if (!(max_extent >= 0) || !finite(max_extent)) {
    note(WorldWarningCode::BadTextField,
         "Text maxExtent " + std::to_string(max_extent) + " is not >= 0; no limit used");
    max_extent = 0;
  }
  // Justification: 0 begin, 0.5 middle, 1 end; minor FIRST is its own case (-1).
  auto justify = [&](std::size_t i, bool major) -> double {
    if (i >= fs.justify.size()) return major ? 0 : -1;
    const std::string& j = fs.justify[i];
    if (j == "BEGIN") return 0;
    if (j == "FIRST") return major ? 0 : -1;
    if (j == "MIDDLE") return 0.5;
    if (j == "END") return 1;
    note(WorldWarningCode::BadTextField, "FontStyle justify \"" + j +
                                             "\" is not FIRST, BEGIN, MIDDLE or END; " +
                                             (major ? "BEGIN" : "FIRST") + " used");
    return major ? 0 : -1;
  };
  const double major_j = justify(0, true), minor_j = justify(1, false);

  TextFonts& fonts = in.fonts ? *in.fonts : TextFonts::system();
  TextFonts::Impl& lib = *fonts.impl_;
  std::lock_guard lock(lib.mu);
  lib.trim();
  static const std::string kSerif[] = {"SERIF"};
  const std::span<const std::string> families =
      fs.family.empty() ? std::span<const std::string>(kSerif) : fs.family;
  const int primary_index = primary(lib, families, fs.style, &r.diagnostics);
  if (primary_index < 0) return r;
  Face& primary_face = *lib.faces[primary_index];
  r.font_files.push_back(primary_face.file);
  const double s = size;
  const double ascent = primary_face.ascender * s, descent = primary_face.descender * s;
  const double cell = ascent + descent;  // vertical text: one glyph per cell
  const bool horizontal = fs.horizontal;
  const bool texture_font = in.rendering == TextRendering::Texture && !in.texture_coordinates;

  // Lay out the lines, within the budget.
  const std::size_t budget = in.max_vertices;
  std::size_t glyphs = 0, vertices = 0, indices = 0, bad_utf8 = 0, bad_lengths = 0;
  bool over = false;
  std::set<char32_t> missing;
  std::vector<Line> lines;
  std::vector<int> fallback_faces;
  for (std::size_t li = 0; li < in.strings.size() && !over; ++li) {
    Line line;
    const std::vector<char32_t> chars = decode_utf8(in.strings[li], budget - glyphs + 1, bad_utf8);
    for (char32_t c : chars) {
      if (c < 0x20 || c == 0x7F) continue;
      if (glyphs + 1 > budget) {
        over = true;
        break;
      }
      Face* face = &primary_face;
      FT_UInt index = FT_Get_Char_Index(face->ft, c);
      if (index == 0) {
        const int fb = lib.fallback(primary_index, c);
        if (fb >= 0) {
          face = lib.faces[fb].get();
          index = FT_Get_Char_Index(face->ft, c);
          if (std::find(fallback_faces.begin(), fallback_faces.end(), fb) == fallback_faces.end())
            fallback_faces.push_back(fb);
        } else {
          missing.insert(c);
        }
      }
      Placed p;
      p.pen = line.natural;
      std::size_t add_vertices = 0, add_indices = 0;
      if (texture_font) {
        p.bitmap = &lib.bitmap(*face, index);
        p.advance = p.bitmap->advance;
        if (p.bitmap->width > 0 && p.bitmap->rows > 0) add_vertices = 4, add_indices = 6;
      } else {
        p.glyph = &lib.glyph(*face, index);
        p.advance = p.glyph->advance;
        add_vertices = p.glyph->points.size(), add_indices = p.glyph->indices.size();
      }
      if (vertices + add_vertices > budget) {
        over = true;
        break;
      }
      vertices += add_vertices;
      indices += add_indices;
      ++glyphs;
      line.glyphs.push_back(p);
      line.natural += horizontal ? p.advance * s : cell;
    }
    if (li < in.length.size()) {
      const float len = in.length[li];
      if (!(len >= 0) || !finite(len))
        ++bad_lengths;
      else if (len > 0 && line.natural > 0)
        line.scale = len / line.natural;
    }
    lines.push_back(std::move(line));
  }
  for (int fb : fallback_faces)
    if (lib.faces[fb]->file != primary_face.file) r.font_files.push_back(lib.faces[fb]->file);
  r.glyphs = glyphs;
  if (bad_utf8)
    note(WorldWarningCode::InvalidUtf8, std::to_string(bad_utf8) +
                                            " invalid UTF-8 sequence(s) in the Text's strings, "
                                            "drawn as U+FFFD");
  if (bad_lengths)
    note(WorldWarningCode::BadTextField,
         std::to_string(bad_lengths) + " Text length value(s) not >= 0; natural length used");
  if (!missing.empty()) {
    std::string list;
    int shown = 0;
    for (char32_t c : missing) {
      if (shown++ == 8) {
        list += ", ...";
        break;
      }
      list += (list.empty() ? "" : ", ") + hex(c);
    }
    note(WorldWarningCode::GlyphMissing, std::to_string(missing.size()) +
                                             " character(s) in no installed font (" + list +
                                             "); drawn as the missing-glyph box");
  }
  if (over)
    note(WorldWarningCode::TextOverBudget, "more than the budget of " + std::to_string(budget) +
                                               " glyphs or vertices; the first " +
                                               std::to_string(glyphs) + " glyphs drawn");

  // maxExtent compresses every line when the longest is longer.
  double longest = 0;
  for (const Line& l : lines) longest = std::max(longest, l.natural * l.scale);
  if (max_extent > 0 && longest > max_extent)
    for (Line& l : lines) l.scale *= max_extent / longest;

  // Where lines go across their direction (minor), and the shift that justifies the block.
  const std::size_t n = lines.size();
  const double step = s * spacing;
  double minor_shift = 0;
  if (horizontal) {
    const double top = fs.top_to_bottom ? ascent : (double(n) - 1) * step + ascent;
    const double bottom = fs.top_to_bottom ? -(double(n) - 1) * step - descent : -descent;
    if (minor_j == 0)
      minor_shift = fs.top_to_bottom ? -ascent : descent;
    else if (minor_j == 0.5)
      minor_shift = -(top + bottom) / 2;
    else if (minor_j == 1)
      minor_shift = fs.top_to_bottom ? -bottom : -top;
  } else {
    const double half = s / 2;
    const double left = fs.left_to_right ? -half : -(double(n) - 1) * step - half;
    const double right = fs.left_to_right ? (double(n) - 1) * step + half : half;
    if (minor_j == 0 || minor_j == -1)
      minor_shift = fs.left_to_right ? -left : -right;
    else if (minor_j == 0.5)
      minor_shift = -(left + right) / 2;
    else
      minor_shift = fs.left_to_right ? -right : -left;
  }

  MeshData& m = r.mesh;
  m.primitive = Primitive::Triangles;
  m.solid = false;
  m.positions.reserve(vertices);
  m.indices.reserve(indices);  // sized once: growing a big mesh costs copies and page faults
  if (in.texture_coordinates) m.texcoords.reserve(vertices);
  // The texture font's atlas: each bitmap used once, in the order first used.
  Atlas atlas;
  std::shared_ptr<Image> atlas_image;
  if (texture_font) {
    std::vector<const GlyphBitmap*> used;
    std::set<const GlyphBitmap*> seen;
    for (const Line& l : lines)
      for (const Placed& p : l.glyphs)
        if (p.bitmap->width > 0 && p.bitmap->rows > 0 && seen.insert(p.bitmap).second)
          used.push_back(p.bitmap);
    if (!used.empty()) {
      atlas = pack(used);
      atlas_image = std::make_shared<Image>(atlas.width, atlas.height);
      Image& img = *atlas_image;
      // White everywhere, so that filtering blends only the alpha.
      for (std::size_t i = 0; i < img.rgba.size(); i += 4)
        img.rgba[i] = img.rgba[i + 1] = img.rgba[i + 2] = 255;
      for (const GlyphBitmap* b : used) {
        const auto [ax, ay] = atlas.at[b];
        for (int y = 0; y < b->rows; ++y)
          for (int x = 0; x < b->width; ++x)
            img.pixel(ax + x, ay + y)[3] = b->coverage[static_cast<std::size_t>(y) * b->width + x];
      }
      m.texcoords.reserve(vertices);
    }
  }
  const double px = s / kTextTexturePixels;  // a texel of the texture font, local units
  double origin_x = 0, origin_y = 0;         // the first line's start: texture coordinates (0, 0)
  for (std::size_t li = 0; li < n; ++li) {
    const Line& l = lines[li];
    const double extent = l.natural * l.scale;
    const double k = l.scale;
    // Line origin (the pen's start) and the major justification.
    double ox, oy;
    if (horizontal) {
      const double dir = fs.left_to_right ? 1 : -1;
      ox = dir * -extent * major_j;
      oy = (fs.top_to_bottom ? -1.0 : 1.0) * double(li) * step + minor_shift;
    } else {
      const double dir = fs.top_to_bottom ? 1 : -1;
      ox = (fs.left_to_right ? 1.0 : -1.0) * double(li) * step + minor_shift;
      oy = dir * extent * major_j;
    }
    if (li == 0) origin_x = ox, origin_y = oy;
    for (const Placed& p : l.glyphs) {
      const double adv = horizontal ? p.advance * s : cell;
      // The glyph's own origin relative to the line origin, before the line's scale.
      double gx, gy;
      if (horizontal) {
        gx = fs.left_to_right ? p.pen : -(p.pen + adv);
        gy = 0;
      } else {
        gx = -p.advance * s / 2;
        gy = fs.top_to_bottom ? -p.pen - ascent : p.pen + cell - ascent;
      }
      const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
      auto put = [&](double x, double y) {
        if (horizontal)
          x *= k;
        else
          y *= k;
        const Vec3 v{float(ox + x), float(oy + y), 0};
        m.positions.push_back(v);
        m.bounds.add(v);
      };
      if (p.glyph) {
        for (const vrml::Vec2f& q : p.glyph->points) put(gx + q.x * s, gy + q.y * s);
        for (std::uint32_t i : p.glyph->indices) m.indices.push_back(base + i);
        continue;
      }
      const GlyphBitmap& b = *p.bitmap;
      if (b.width <= 0 || b.rows <= 0) continue;
      // The bitmap and half a texel around it, so the quad's edge is at clear texels' centres.
      const double x0 = gx + (b.left - 0.5) * px, x1 = gx + (b.left + b.width + 0.5) * px;
      const double y1 = gy + (b.top + 0.5) * px, y0 = gy + (b.top - b.rows - 0.5) * px;
      put(x0, y0), put(x1, y0), put(x1, y1), put(x0, y1);
      const auto [ax, ay] = atlas.at[p.bitmap];
      const float w = float(atlas.width), h = float(atlas.height);
      // Image rows run top to bottom, t upwards (GL's first row is the image's last).
      const float u0 = float(ax - 0.5) / w, u1 = float(ax + b.width + 0.5) / w;
      const float t1 = 1 - float(ay - 0.5) / h, t0 = 1 - float(ay + b.rows + 0.5) / h;
      m.texcoords.insert(m.texcoords.end(), {{u0, t0}, {u1, t0}, {u1, t1}, {u0, t1}});
      for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
    }
  }
  m.normals.assign(m.positions.size(), Vec3{0, 0, 1});
  if (texture_font) {
    m.glyph_atlas = std::move(atlas_image);
    return r;
  }
  if (in.texture_coordinates)
    for (const Vec3& v : m.positions)
      m.texcoords.push_back({float((v.x - origin_x) / s), float((v.y - origin_y) / s)});
  return r;
}

GlyphOutline TextBuild::outline(char32_t c, const std::string& family, const std::string& style,
                                TextFonts* fonts) {
  GlyphOutline out;
  TextFonts::Impl& lib = *(fonts ? *fonts : TextFonts::system()).impl_;
  std::lock_guard lock(lib.mu);
  lib.trim();
  const std::string families[] = {family};
  int face = primary(lib, families, style, nullptr);
  if (face < 0) return out;
  FT_UInt index = FT_Get_Char_Index(lib.faces[face]->ft, c);
  if (index == 0)
    if (const int fb = lib.fallback(face, c); fb >= 0)
      face = fb, index = FT_Get_Char_Index(lib.faces[face]->ft, c);
  const Glyph& g = lib.glyph(*lib.faces[face], index);
  out.points = g.points;
  out.indices = g.indices;
  out.outline_area = g.area;
  out.advance = g.advance;
  out.font_file = lib.faces[face]->file;
  out.found = index != 0;
  return out;
}

TextResult build_text(const TextInput& in) {
  return TextBuild::run(in);
}

GlyphOutline glyph_outline(char32_t c, const std::string& family, const std::string& style,
                           TextFonts* fonts) {
  return TextBuild::outline(c, family, style, fonts);
}

}  // namespace hanim::render
