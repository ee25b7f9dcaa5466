// Poses as hanim-view receives them from `hanim serve --live`, without HTTP or a clock: the
// server's LiveStream encodes a clip replayed in a loop (as start_replay does), its packets go
// through a codec::Decoder as the client's receive thread does, and each decoded frame becomes
// one stream::Pose as StreamClient::next_frame hands it out. For tests/viewer and tests/bench.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/net/catalog.hpp"
#include "hanim/net/client.hpp"
#include "hanim/stream/clip_stream.hpp"

namespace hanim::test {

class LivePoses {
 public:
  // `clip` on `skeleton` (joints in the same order), as `hanim serve --live` serves it (resampled
  // to 30 fps by the caller, as the command does), received in representation `rep`
  // (net::live_representations()). ok() is false when there is no such representation.
  LivePoses(const Clip& clip, const BvhSkeleton& skeleton, const std::string& rep)
      : clip_(clip),
        live_("live", clip, skeleton, net::live_representations()),
        rep_(live_.find(rep)),
        rep_name_(rep),
        values_(live_.values_per_frame()) {}
  bool ok() const { return rep_ >= 0 && clip_.frame_count > 0; }

  // Appends the poses of the next block received (the live source runs on until one is done).
  // False when nothing can be decoded.
  bool next_block(std::vector<stream::Pose>& out) {
    if (!ok()) return false;
    for (int guard = 0; guard < 100000; ++guard) {
      stream::clip_frame_values(clip_, std::size_t(frames_in_ % clip_.frame_count), values_);
      if (!live_.push_frame(values_)) return false;
      ++frames_in_;
      std::vector<std::uint8_t> definition;
      std::vector<std::vector<std::uint8_t>> packets;
      bool ended = false;
      const std::uint64_t next = live_.read(rep_, from_, definition, packets, 0, ended);
      if (packets.empty()) continue;
      from_ = next;
      if (!sent_definition_) decoder_.push(definition), sent_definition_ = true;
      for (const auto& p : packets) decoder_.push(p);
      std::size_t added = 0;
      for (codec::DecodeEvent e; (e = decoder_.next()) != codec::DecodeEvent::NeedInput;) {
        if (e == codec::DecodeEvent::Definition) {
          def_ = std::make_shared<const codec::StreamDefinition>(*decoder_.definition());
        } else if (e == codec::DecodeEvent::Block && def_) {
          const codec::DecodedBlock& b = decoder_.block();
          for (std::size_t f = 0; f < b.frame_count; ++f) {
            stream::Pose p;
            p.frame = b.first_frame + f;
            p.def = def_;
            p.values.assign(b.frame(f).begin(), b.frame(f).end());
            p.representation = rep_name_;
            out.push_back(std::move(p));
            ++added;
          }
        }
      }
      return added > 0;
    }
    return false;
  }

 private:
  Clip clip_;
  net::LiveStream live_;
  int rep_;
  std::string rep_name_;
  std::vector<float> values_;
  std::uint64_t frames_in_ = 0, from_ = 0;
  bool sent_definition_ = false;
  codec::Decoder decoder_;
  std::shared_ptr<const codec::StreamDefinition> def_;
};

}  // namespace hanim::test
