// The part of zlib's interface vrml/src/input.cpp uses, for the web build only: the page inflates
// gzip worlds itself (DecompressionStream), so these fail rather than inflate (zlib_stub.cpp).
#pragma once

typedef unsigned char Bytef;
typedef unsigned int uInt;
typedef unsigned long uLong;

typedef struct z_stream_s {
  const Bytef* next_in;
  uInt avail_in;
  uLong total_in;
  Bytef* next_out;
  uInt avail_out;
  uLong total_out;
  const char* msg;
} z_stream;

#define MAX_WBITS 15
#define Z_OK 0
#define Z_STREAM_END 1
#define Z_NO_FLUSH 0
#define Z_STREAM_ERROR (-2)
#define Z_DATA_ERROR (-3)
#define Z_BUF_ERROR (-5)

int inflateInit2(z_stream* strm, int window_bits);
int inflate(z_stream* strm, int flush);
int inflateReset(z_stream* strm);
int inflateEnd(z_stream* strm);
