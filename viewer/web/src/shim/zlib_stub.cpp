// zlib's stand-in in the web build (see zlib/zlib.h): gzip is the page's job there.
#include <zlib.h>

int inflateInit2(z_stream* strm, int) {
  strm->msg = "gzip is inflated by the page in the web player";
  return Z_STREAM_ERROR;
}
int inflate(z_stream* strm, int) {
  strm->msg = "gzip is inflated by the page in the web player";
  return Z_DATA_ERROR;
}
int inflateReset(z_stream*) {
  return Z_STREAM_ERROR;
}
int inflateEnd(z_stream*) {
  return Z_OK;
}
