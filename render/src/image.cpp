// Image files: libpng writes PNG (several times faster than stb_image_write at a smaller size),
// Debian's libstb decodes PNG/JPEG/GIF/BMP/TGA. Builds without them (render/CMakeLists.txt:
// HANIM_RENDER_LIBPNG=0 writes PNG by stb_image_write; HANIM_RENDER_STB_IMPLEMENTATION=1 compiles
// stb_image here rather than linking libstb) use the header-only stb code, as the web build does.
#include "hanim/render/image.hpp"

// stb's implementations are third-party code: its warnings are not this project's to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#if HANIM_RENDER_STB_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#endif
#include <stb_image.h>
#if !HANIM_RENDER_LIBPNG
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#endif
#pragma GCC diagnostic pop
#if HANIM_RENDER_LIBPNG
#include <png.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace hanim::render {

namespace {

#if HANIM_RENDER_LIBPNG
void append_bytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  try {
    out->insert(out->end(), data, data + size);
  } catch (...) {
    png_error(png, "out of memory");  // longjmps back into encode(); no C++ frame is skipped
  }
}

void flush_nothing(png_structp) {}

// libpng reports errors by longjmp, so this frame holds nothing with a destructor.
bool encode(const std::uint8_t* rgba, int w, int h, std::vector<std::uint8_t>* out) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, append_bytes, flush_nothing);
  // Level 6 without row filters: rendered frames are mostly flat colour, which deflate alone
  // packs well, and filter search would cost more time than it saves bytes.
  png_set_compression_level(png, 6);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y)
    png_write_row(png, const_cast<png_bytep>(rgba + static_cast<std::size_t>(y) * w * 4));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}
constexpr const char* kEncoder = "libpng";
#else
void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

bool encode(const std::uint8_t* rgba, int w, int h, std::vector<std::uint8_t>* out) {
  return stbi_write_png_to_func(append_bytes, out, w, h, 4, rgba, w * 4) != 0;
}
constexpr const char* kEncoder = "stb_image_write";
#endif

}  // namespace

Status encode_png(const Image& image, std::vector<std::uint8_t>& out) {
  out.clear();
  if (image.empty() ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    return error(ErrorCode::ImageEncode, "empty or inconsistent image");
  out.reserve(image.rgba.size() / 8);
  if (!encode(image.rgba.data(), image.width, image.height, &out))
    return error(ErrorCode::ImageEncode, std::string(kEncoder) + " failed");
  return {};
}

Status write_png(const Image& image, const std::string& path) {
  std::vector<std::uint8_t> bytes;
  if (Status s = encode_png(image, bytes); !s) return s;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return error(ErrorCode::FileWrite, "cannot open '" + path + "' for writing");
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  ok = std::fclose(f) == 0 && ok;
  if (!ok) return error(ErrorCode::FileWrite, "cannot write '" + path + "'");
  return {};
}

Status decode_image(std::span<const std::uint8_t> bytes, Image& out, int* components) {
  out = Image();
  if (components) *components = 0;
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX))
    return error(ErrorCode::ImageDecode, "no bytes or too many");
  int w = 0, h = 0, n = 0;
  stbi_uc* data =
      stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, 4);
  if (!data) {
    const char* why = stbi_failure_reason();
    return error(ErrorCode::ImageDecode, why ? why : "unknown image format");
  }
  out.width = w;
  out.height = h;
  out.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
  stbi_image_free(data);
  if (components) *components = n;
  return {};
}

Status read_image_info(std::span<const std::uint8_t> bytes, ImageInfo& out) {
  out = ImageInfo();
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX))
    return error(ErrorCode::ImageDecode, "no bytes or too many");
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n) || w <= 0 ||
      h <= 0) {
    const char* why = stbi_failure_reason();
    return error(ErrorCode::ImageDecode, why ? why : "unknown image format");
  }
  out = {w, h, n};
  return {};
}

Status read_image_file(const std::string& path, Image& out, int* components) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error(ErrorCode::FileRead, "cannot open '" + path + "'");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  Status s = decode_image(bytes, out, components);
  if (!s) s.message = path + ": " + s.message;
  return s;
}

ImageDifference compare_images(const Image& a, const Image& b, int threshold) {
  ImageDifference d;
  if (a.width != b.width || a.height != b.height || a.empty()) return d;
  d.same_size = true;
  std::uint64_t sum = 0;
  const std::size_t pixels = static_cast<std::size_t>(a.width) * a.height;
  for (std::size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      int diff = std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
      sum += diff;
      worst = std::max(worst, diff);
    }
    d.max_abs = std::max(d.max_abs, worst);
    if (worst > threshold) ++d.pixels_over;
  }
  d.mean_abs = double(sum) / double(pixels * 3);
  d.fraction_over = double(d.pixels_over) / double(pixels);
  return d;
}

Image difference_image(const Image& a, const Image& b, int threshold, int gain) {
  if (a.width != b.width || a.height != b.height) return {};
  Image out(a.width, a.height);
  const std::size_t pixels = static_cast<std::size_t>(a.width) * a.height;
  for (std::size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      int diff = std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
      worst = std::max(worst, diff);
      out.rgba[i * 4 + c] = static_cast<std::uint8_t>(std::min(255, diff * gain));
    }
    // Pixels over the threshold stand out even when their scaled difference is dim.
    if (worst > threshold) out.rgba[i * 4] = 255;
    out.rgba[i * 4 + 3] = 255;
  }
  return out;
}

Image downscale(const Image& image, int factor) {
  if (factor <= 1) return image;
  Image out(std::max(1, image.width / factor), std::max(1, image.height / factor));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      unsigned sum[4] = {0, 0, 0, 0};
      unsigned count = 0;
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx) {
          int sx = x * factor + dx, sy = y * factor + dy;
          if (sx >= image.width || sy >= image.height) continue;
          const std::uint8_t* p = image.pixel(sx, sy);
          for (int c = 0; c < 4; ++c) sum[c] += p[c];
          ++count;
        }
      std::uint8_t* q = out.pixel(x, y);
      for (int c = 0; c < 4; ++c) q[c] = static_cast<std::uint8_t>(sum[c] / std::max(1u, count));
    }
  return out;
}

Status make_contact_sheet(std::span<const Image> frames, std::span<const std::string> labels,
                          int columns, int max_width, Image& out) {
  out = Image();
  if (frames.empty()) return error(ErrorCode::BadSize, "no frames for the contact sheet");
  const int w = frames[0].width, h = frames[0].height;
  for (const Image& f : frames)
    if (f.width != w || f.height != h || f.empty())
      return error(ErrorCode::SizeMismatch, "contact sheet frames differ in size");
  const int n = static_cast<int>(frames.size());
  if (columns <= 0) columns = static_cast<int>(std::ceil(std::sqrt(double(n))));
  columns = std::min(columns, n);
  const int rows = (n + columns - 1) / columns;
  const int gap = 2;
  int factor = 1;
  if (max_width > 0)
    while (factor < w && (w / (factor) + gap) * columns + gap > max_width) ++factor;
  const int cw = std::max(1, w / factor), ch = std::max(1, h / factor);
  out = Image((cw + gap) * columns + gap, (ch + gap) * rows + gap);
  for (std::size_t i = 0; i < out.rgba.size(); i += 4) {
    out.rgba[i] = out.rgba[i + 1] = out.rgba[i + 2] = 40;
    out.rgba[i + 3] = 255;
  }
  const std::uint8_t white[4] = {255, 255, 255, 255};
  const std::uint8_t black[4] = {0, 0, 0, 255};
  for (int i = 0; i < n; ++i) {
    Image cell = downscale(frames[i], factor);
    const int ox = gap + (i % columns) * (cw + gap), oy = gap + (i / columns) * (ch + gap);
    for (int y = 0; y < std::min(ch, cell.height); ++y)
      std::copy_n(cell.pixel(0, y), std::min(cw, cell.width) * 4, out.pixel(ox, oy + y));
    if (i < static_cast<int>(labels.size()) && !labels[i].empty()) {
      // A dark shadow keeps the label readable on light and dark frames alike.
      draw_label(out, ox + 3, oy + 3, labels[i], black, 2);
      draw_label(out, ox + 2, oy + 2, labels[i], white, 2);
    }
  }
  return {};
}

}  // namespace hanim::render
