// Input streams the parser puts between the resolver and the lexer: gzip inflation and a
// stream that replays the bytes read to sniff the format.
#pragma once

#include <memory>
#include <string>

#include "hanim/vrml/resolver.hpp"

namespace hanim::vrml::detail {

// Replays `prefix`, then continues with `rest`.
class PrefixedStream final : public InputStream {
 public:
  PrefixedStream(std::string prefix, std::unique_ptr<InputStream> rest)
      : prefix_(std::move(prefix)), rest_(std::move(rest)) {}
  std::size_t read(char* buffer, std::size_t size) override;
  bool failed() const override { return rest_->failed(); }

 private:
  std::string prefix_;
  std::size_t pos_ = 0;
  std::unique_ptr<InputStream> rest_;
};

// Inflates a gzip stream (one or more members) as it is read.
class GzipStream final : public InputStream {
 public:
  explicit GzipStream(std::unique_ptr<InputStream> source);
  ~GzipStream() override;
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;
  std::size_t read(char* buffer, std::size_t size) override;
  bool failed() const override { return failed_; }
  // Why it failed, e.g. zlib's "incorrect data check"; empty while it has not.
  const std::string& error() const { return error_; }

 private:
  void fail(std::string why);
  std::unique_ptr<InputStream> source_;
  struct State;
  std::unique_ptr<State> state_;
  bool failed_ = false;
  bool done_ = false;
  std::string error_;
};

// Reads the first bytes of `stream` and, if they are gzip's magic, wraps it in a GzipStream, which
// *gzip then points to (owned by the returned stream; nullptr for plain input).
std::unique_ptr<InputStream> open_maybe_gzip(std::unique_ptr<InputStream> stream,
                                             const GzipStream** gzip);

}  // namespace hanim::vrml::detail
