#include "input.hpp"

#include <zlib.h>

#include <cstring>
#include <vector>

namespace hanim::vrml::detail {

std::size_t PrefixedStream::read(char* buffer, std::size_t size) {
  if (pos_ < prefix_.size()) {
    std::size_t n = std::min(size, prefix_.size() - pos_);
    std::memcpy(buffer, prefix_.data() + pos_, n);
    pos_ += n;
    return n;
  }
  return rest_->read(buffer, size);
}

struct GzipStream::State {
  z_stream z{};
  std::vector<unsigned char> in = std::vector<unsigned char>(1u << 16);
  bool source_done = false;
};

GzipStream::GzipStream(std::unique_ptr<InputStream> source)
    : source_(std::move(source)), state_(std::make_unique<State>()) {
  // 16 + MAX_WBITS: gzip wrapper only.
  if (inflateInit2(&state_->z, 16 + MAX_WBITS) != Z_OK) fail("zlib did not start");
}

void GzipStream::fail(std::string why) {
  failed_ = true;
  error_ = std::move(why);
}

GzipStream::~GzipStream() {
  inflateEnd(&state_->z);
}

std::size_t GzipStream::read(char* buffer, std::size_t size) {
  if (failed_ || done_ || size == 0) return 0;
  z_stream& z = state_->z;
  z.next_out = reinterpret_cast<Bytef*>(buffer);
  z.avail_out = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
  const uInt wanted = z.avail_out;
  while (z.avail_out > 0) {
    if (z.avail_in == 0 && !state_->source_done) {
      std::size_t got =
          source_->read(reinterpret_cast<char*>(state_->in.data()), state_->in.size());
      if (got == 0) {
        state_->source_done = true;
      } else {
        z.next_in = state_->in.data();
        z.avail_in = static_cast<uInt>(got);
      }
    }
    int rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) {
      // Another member may follow (concatenated gzip files are one stream).
      if (z.avail_in == 0) {
        std::size_t got =
            source_->read(reinterpret_cast<char*>(state_->in.data()), state_->in.size());
        if (got == 0) {
          done_ = true;
          break;
        }
        z.next_in = state_->in.data();
        z.avail_in = static_cast<uInt>(got);
      }
      inflateReset(&z);
      continue;
    }
    if (rc == Z_BUF_ERROR && z.avail_in == 0 && state_->source_done) {
      // No progress and no more input: the stream ended inside a member (truncated).
      fail("the stream ends early");
      break;
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      fail(z.msg ? z.msg : "inflate failed");
      break;
    }
  }
  return wanted - z.avail_out;
}

std::unique_ptr<InputStream> open_maybe_gzip(std::unique_ptr<InputStream> stream,
                                             const GzipStream** gzip) {
  std::string head(2, '\0');
  std::size_t got = 0;
  while (got < 2) {
    std::size_t n = stream->read(head.data() + got, 2 - got);
    if (n == 0) break;
    got += n;
  }
  head.resize(got);
  bool gz = got == 2 && static_cast<unsigned char>(head[0]) == 0x1f &&
            static_cast<unsigned char>(head[1]) == 0x8b;
  if (gzip) *gzip = nullptr;
  auto replay = std::make_unique<PrefixedStream>(std::move(head), std::move(stream));
  if (!gz) return replay;
  auto inflated = std::make_unique<GzipStream>(std::move(replay));
  if (gzip) *gzip = inflated.get();
  return inflated;
}

}  // namespace hanim::vrml::detail
