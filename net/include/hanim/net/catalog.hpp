// What a server serves: stored streams (a motion file encoded into several representations, a
// .hms file, or a packed folder) and live ones (frames arriving in real time, encoded block by
// block). Also the static layout `hanim pack` writes. Files are read here; no sockets.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "hanim/codec/encoder.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/net/manifest.hpp"
#include "hanim/stream/keyed.hpp"

namespace hanim::net {

// How to code one representation of a motion file.
struct RepresentationSpec {
  std::string id;               // safe_name(); also the file stem in a packed folder
  std::string mode;             // codec::mode_from_name
  double tolerance_mm = 0;      // keyed: error-bounded
  double rate_bytes_per_s = 0;  // keyed: rate-controlled
};
// raw, paper30, paper15, keyed-10mm (tolerance 10 mm), keyed-600 (600 B/s): 1 s blocks at 30 fps.
[[nodiscard]] std::vector<RepresentationSpec> default_representations();
// raw, paper30, paper15, paper6 (the live encoder is the plain block encoder; keyed modes search
// per block and are left to stored streams).
[[nodiscard]] std::vector<RepresentationSpec> live_representations();

struct StoredRepresentation {
  Representation info;              // url is the id
  std::vector<std::uint8_t> bytes;  // the whole stream (definition first)
  PacketIndex index;
};

struct StoredStream {
  std::string name;
  std::vector<StoredRepresentation> reps;
  std::string skeleton_bvh;  // the source skeleton as BVH text (one rest frame); may be empty
  // A scene of several clips: each character's skeleton (skeleton_bvh is character 0's).
  std::vector<std::string> skeletons_bvh;
  double duration_s = 0;
};

// How far load_stored_stream has got encoding a motion file: representation `rep` of `reps`
// (its id), and the blocks of that one (the keyed encoder's progress; one step for the others).
struct StoreProgress {
  std::size_t rep = 0, reps = 0;
  std::string id;
  stream::EncodeProgress blocks;
};

// Loads `path`: a BVH/VRML motion file (encoded into every spec, resampled to 30 fps, cut to
// max_seconds when > 0; keyed specs on every core), a .hms stream (one representation "hms"),
// or a folder `hanim pack` wrote. False with `error` set when it cannot be read or encoded.
// `progress` (may be empty; called on the calling thread, must not throw) follows the
// encoding. Owns nothing after return.
[[nodiscard]] bool load_stored_stream(
    const std::string& path, const std::vector<RepresentationSpec>& specs, double max_seconds,
    StoredStream& out, std::string& error,
    const std::function<void(const StoreProgress&)>& progress = {});

// A scene: several motion files (BVH or VRML), each encoded as load_stored_stream does, joined
// per representation into one stream of format version 5, file i as character i
// (codec::join_streams); each representation's max_error_mm is its worst character's. One path
// is load_stored_stream. loop_seconds > 0: each motion is played over and over to that length
// (then cut to it), so that every character moves for the whole stream. False with `error` set
// when a file cannot be read or encoded, or is a stream or folder.
[[nodiscard]] bool load_stored_scene(
    const std::vector<std::string>& paths, const std::vector<RepresentationSpec>& specs,
    double max_seconds, double loop_seconds, StoredStream& out, std::string& error,
    const std::function<void(const StoreProgress&)>& progress = {});

// The manifest for a stored stream; rep urls are `url_prefix + id + url_suffix`.
[[nodiscard]] Manifest stored_manifest(const StoredStream& s, std::uint32_t lead_blocks,
                                       const std::string& url_suffix);

// Writes manifest.json, ID.hms per representation and skeleton.bvh into `dir` (created if
// missing). False with `error` on any write failure.
[[nodiscard]] bool write_packed(const StoredStream& s, const std::string& dir, std::string& error);

// A live stream: frames pushed in (push_frame, from a replay thread or a reader of stdin) are
// encoded into every representation block by block; readers wait for packets. Thread-safe. Keeps
// the last `history_blocks` blocks per representation (older ones are dropped: bounded memory).
class LiveStream {
 public:
  // Channels from `skeleton`'s joints (the order clip_channels gives a clip of it).
  LiveStream(std::string name, const Clip& shape, const BvhSkeleton& skeleton,
             std::vector<RepresentationSpec> specs, std::size_t history_blocks = 64);
  ~LiveStream();

  const std::string& name() const { return name_; }
  // Floats per frame: root position x y z, then axis x y z angle per joint (clip_frame_values).
  std::size_t values_per_frame() const { return values_per_frame_; }
  // Encodes one frame; false (nothing kept) for a wrong size or a non-finite value.
  [[nodiscard]] bool push_frame(std::span<const float> values);
  // No more frames: pending partial blocks are written; waiting readers wake and see the end.
  void finish();
  // Replays `clip` at its frame rate on an owned thread, looping, until stop() or destruction.
  void start_replay(const Clip& clip);
  void stop();

  [[nodiscard]] Manifest manifest(std::uint32_t lead_blocks) const;
  const std::string& skeleton_bvh() const { return skeleton_bvh_; }
  // The index of representation `id`, or -1.
  [[nodiscard]] int find(const std::string& id) const;

  // A reader's view: copies the definition packet and the data packets with first_frame >=
  // from_frame (or, when from_frame is ~0, from the newest block) into `out`, up to max_packets,
  // waiting until at least one is available, `timeout_ms` passes or the stream ends. Returns the
  // frame after the last packet copied (pass it back as from_frame), and sets `ended`.
  [[nodiscard]] std::uint64_t read(int rep, std::uint64_t from_frame,
                                   std::vector<std::uint8_t>& definition,
                                   std::vector<std::vector<std::uint8_t>>& out, int timeout_ms,
                                   bool& ended);
  // One block by its number (SEQ: block k holds frames from k x frames_per_block), for the
  // block routes. Ok: `out` holds the block's data packet. Otherwise `out` is empty: NotYet (not
  // produced yet: ahead of the edge, the stream going on), Gone (older than the history held),
  // Ended (past the last block of a stream finish() ended; a stop()ped replay is NotYet: the
  // server going away is no end of the stream). `edge` / `oldest` are the newest and
  // oldest held block numbers (-1 when none was produced yet). Never blocks.
  enum class BlockStatus { Ok, NotYet, Gone, Ended };
  [[nodiscard]] BlockStatus block(int rep, std::uint64_t seq, std::vector<std::uint8_t>& out,
                                  std::int64_t& edge, std::int64_t& oldest) const;
  // The channel definition packet of representation `rep` (what a block decodes with).
  [[nodiscard]] std::vector<std::uint8_t> definition(int rep) const;
  // Identifies this run of the stream (a restarted server numbers blocks from 0 again): the
  // wall-clock microseconds at construction. Block URLs carry it, so a cache never mixes runs.
  std::uint64_t epoch() const { return epoch_; }
  double frame_rate() const { return frame_rate_; }
  // Steady-clock nanoseconds at which the frame starting block `first_frame` entered (0 if not
  // known): for latency measurements.
  [[nodiscard]] std::int64_t entered_ns(int rep, std::uint64_t first_frame) const;

 private:
  struct Block {
    std::uint64_t seq, first_frame, frames;
    std::int64_t entered_ns;
    std::vector<std::uint8_t> bytes;
  };
  struct Rep {
    RepresentationSpec spec;
    Representation info;
    std::unique_ptr<codec::Encoder> encoder;
    std::vector<std::uint8_t> definition;
    std::deque<Block> blocks;
    std::int64_t block_start_ns = 0;
    std::uint64_t bytes_out = 0;
  };
  std::string name_;
  std::string skeleton_bvh_;
  std::size_t values_per_frame_ = 0, history_;
  double frame_rate_ = 30;
  std::uint64_t frames_in_ = 0, epoch_ = 0;
  bool ended_ = false;
  std::vector<Rep> reps_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::thread replay_;
  std::atomic<bool> stop_{false};
};

// The rest pose of `skeleton` as BVH text (one frame of zeros), for clients that write BVH.
std::string skeleton_bvh_text(const BvhSkeleton& skeleton, double frame_time);

}  // namespace hanim::net
