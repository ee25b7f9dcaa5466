// One decoded frame of a stream, as a player takes it (net::StreamClient::next_frame) and
// PoseRecorder collects it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hanim/codec/format.hpp"

namespace hanim::stream {

// def is shared with whoever decoded it (owned jointly; stays valid as long as the Pose holds
// it). A Pose without a definition is empty.
struct Pose {
  std::uint64_t frame = 0;  // timestamp, frames at def->rate
  std::shared_ptr<const codec::StreamDefinition> def;
  std::vector<float> values;   // def's values_per_frame floats (codec::DecodedBlock layout)
  std::string representation;  // the representation it came from (empty when not known)
};

}  // namespace hanim::stream
