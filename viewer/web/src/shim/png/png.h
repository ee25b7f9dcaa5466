// The part of libpng's interface render/src/image.cpp uses, for the web build's stand-in renderer
// only (cmake/render.cmake): png_create_write_struct returns null, so encode_png and write_png
// fail with their own error and nothing else is reached. The page reads pixels from the canvas.
#pragma once

#include <csetjmp>
#include <cstddef>

typedef struct png_struct_def* png_structp;
typedef struct png_info_def* png_infop;
typedef unsigned char* png_bytep;
typedef std::size_t png_size_t;
typedef unsigned int png_uint_32;
typedef void (*png_rw_ptr)(png_structp, png_bytep, png_size_t);
typedef void (*png_flush_ptr)(png_structp);

#define PNG_LIBPNG_VER_STRING "web-stand-in"
#define PNG_FILTER_TYPE_BASE 0
#define PNG_FILTER_NONE 0x08
#define PNG_COLOR_TYPE_RGBA 6
#define PNG_INTERLACE_NONE 0
#define PNG_COMPRESSION_TYPE_BASE 0

extern std::jmp_buf hanim_web_png_jmp;
#define png_jmpbuf(png) (hanim_web_png_jmp)

inline png_structp png_create_write_struct(const char*, void*, void*, void*) {
  return nullptr;
}
inline png_infop png_create_info_struct(png_structp) {
  return nullptr;
}
inline void png_destroy_write_struct(png_structp*, png_infop*) {}
inline void* png_get_io_ptr(png_structp) {
  return nullptr;
}
inline void png_error(png_structp, const char*) {}
inline void png_set_write_fn(png_structp, void*, png_rw_ptr, png_flush_ptr) {}
inline void png_set_compression_level(png_structp, int) {}
inline void png_set_filter(png_structp, int, int) {}
inline void png_set_IHDR(png_structp, png_infop, png_uint_32, png_uint_32, int, int, int, int,
                         int) {}
inline void png_write_info(png_structp, png_infop) {}
inline void png_write_row(png_structp, png_bytep) {}
inline void png_write_end(png_structp, png_infop) {}
