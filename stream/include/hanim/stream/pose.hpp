// One decoded frame of a stream, as a player takes it (net::StreamClient::next_frame) and
// PoseRecorder collects it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hanim/codec/format.hpp"

namespace hanim::stream {

// One character's frame in a stream of several (format version 5).
struct CharacterPose {
  std::uint8_t character = 0;  // its id in the stream
  std::shared_ptr<const codec::StreamDefinition> def;
  std::vector<float> values;  // def's values_per_frame floats
};

// def is shared with whoever decoded it (owned jointly; stays valid as long as the Pose holds
// it). A Pose without a definition is empty.
struct Pose {
  std::uint64_t frame = 0;  // timestamp, frames at def->rate
  std::shared_ptr<const codec::StreamDefinition> def;
  std::vector<float> values;   // def's values_per_frame floats (codec::DecodedBlock layout)
  std::string representation;  // the representation it came from (empty when not known)
  // A stream of several characters: each character whose block covers this frame, in the
  // packet's order (a character whose clip ended before it keeps its last frame, repeated until
  // the block's end; one whose block was lost is absent). def and values above are then
  // character 0's (its last frame held while its block is missing; the first character's until
  // it has one). Empty for a stream of one character.
  std::vector<CharacterPose> characters = {};  // (initialised: older aggregate lists stay whole)
};

}  // namespace hanim::stream
