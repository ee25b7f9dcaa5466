// Clips as codec streams and back: the bridge between hanim::hanim (skeletons, clips) and the
// pure hanim::codec (channels, float frames). No I/O: byte vectors in and out. The channel order is
// the paper's: the root's position, the root's orientation, then one rotation per other joint in
// skeleton order.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/encoder.hpp"
#include "hanim/codec/format.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"

namespace hanim::stream {

// A joint name as a channel name (1..255 bytes of 0x21..0x7E): other bytes become '_'.
std::string channel_name(const std::string& joint_name);

// The joint whose translation the root-position channel carries: the root, unless the root
// stands still and exactly one other joint's translation moves (Bandai Namco's rigs put a static
// joint_Root above a Hips joint with moving position channels): then that joint, so the body's
// travel is streamed, not the static root's.
std::size_t position_joint(const Clip& clip);

// The channels of a clip (ids 0..J: id 0 root position, named after position_joint; 1 root
// orientation; 1 + j joint j's rotation).
std::vector<codec::Channel> clip_channels(const Clip& clip);

// The stream's frame rate for `fps`: an integer rate when fps is one, 30000/1001-style NTSC
// rates recognised, else fps to 1/1000.
codec::FrameRate frame_rate_for(double fps);

// Frame f of the clip as the stream's floats: root position x y z, then axis x y z and angle
// per rotation channel. `out` has 3 + 4 * joint_count floats.
void clip_frame_values(const Clip& clip, std::size_t f, std::span<float> out);

struct EncodedStream {
  std::vector<std::uint8_t> bytes;
  codec::StreamDefinition definition;
  codec::PacketSizes definition_sizes;  // the definition packet
  codec::PacketSizes data_sizes;        // every data packet, summed
  std::size_t blocks = 0;
  // Keyed mode with a skeleton: the largest model-space position error over all blocks as the
  // encoder measured it (mm on the scaled figure, decoded frames through forward kinematics),
  // and the blocks that missed the tolerance or the byte budget (the closest attempt is sent).
  double max_error_mm = 0;
  std::size_t missed_blocks = 0;
};

// Encodes the whole clip in `mode` (frames per block and the node pattern come from the mode;
// the clip's own frame rate is the stream's). Errors are the codec's. A Keyed mode here codes
// every rotation within 0.01 degree and translations within 1e-4 units (no skeleton needed).
codec::Result<EncodedStream> encode_clip(const Clip& clip, const codec::Mode& mode);

struct DecodedStream {
  Clip clip;  // joints named after the channels; frames as decoded, contiguous from frame 0;
              // root_translation holds the root-position channel, whichever joint it names
  std::string position_joint;  // the joint the root-position channel belongs to
  // Joints (channel names) whose translations the stream carried (class 4): their entries of
  // clip.translations are decoded values; the other joints' entries there are zero.
  std::vector<std::string> translated_joints;
  std::vector<codec::StreamError> errors;
  std::size_t blocks = 0, definitions = 0;
  std::size_t packet_bytes = 0, payload_bytes = 0;  // data packets decoded
};

// Decodes a whole stream held in memory into a clip (blocks placed by timestamp; a missing block
// repeats the last frame before it, and is listed in errors by the decoder). A stream of several
// characters (format version 5): character `character`'s (blocks and errors of the others are
// still reported in errors).
DecodedStream decode_stream(std::span<const std::uint8_t> bytes, const codec::Limits& limits = {},
                            std::uint8_t character = 0);

// Every character of a stream, decoded in one pass (decode_stream of each character, without
// decoding the stream once per character).
struct DecodedScene {
  // Index c: character c as decode_stream(bytes, limits, c) gives it, but for `errors`, which
  // are the stream's (every character's), once, here. As many as the highest character whose
  // definition or block arrived, plus one; one with no blocks is empty.
  std::vector<DecodedStream> characters;
  // The count the first definition gives (1 for format versions 1 to 4; 0 when no definition
  // decodes).
  std::size_t character_count = 0;
  std::vector<codec::StreamError> errors;
};
DecodedScene decode_scene(std::span<const std::uint8_t> bytes, const codec::Limits& limits = {});

// Puts a decoded clip's joints in the order of `skeleton` by name (channel_name of each BVH
// joint), for writing BVH on the source's skeleton. Joints the stream lacks keep identity;
// joints with position channels get their OFFSET (the stream carries no joint translations).
// position_joint_name: DecodedStream::position_joint; translated_joints: DecodedStream's, whose
// decoded translations replace the OFFSET. False when the root is missing.
bool clip_on_skeleton(const Clip& decoded, const BvhSkeleton& skeleton, Clip& out,
                      const std::string& position_joint_name = {},
                      const std::vector<std::string>& translated_joints = {});

}  // namespace hanim::stream
