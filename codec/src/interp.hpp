// Private: the linear map from node values to frame values that the decoder applies per
// component. The tridiagonal factorisation and per-frame weights depend only on the node pattern,
// so they are computed once per channel definition, not per block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hanim/codec/format.hpp"
#include "keyed.hpp"

namespace hanim::codec::detail {

// Clamped (zero end slope) cubic spline system on node times t: the Thomas-algorithm factors of
// the tridiagonal matrix, so solve() costs two passes over the nodes.
class ClampedSystem {
 public:
  // t strictly increasing, size >= 2 (checked by the callers).
  void factor(std::span<const double> t);
  // Second derivatives m (size = nodes) of the spline through values y (size = nodes).
  void solve(const double* y, double* m) const;
  std::size_t size() const { return h_.size() + 1; }

 private:
  std::vector<double> h_;      // interval lengths, nodes - 1
  std::vector<double> sub_;    // sub-diagonal per row (row 0 unused)
  std::vector<double> cp_;     // modified super-diagonal
  std::vector<double> inv_;    // 1 / modified diagonal
  std::vector<double> inv_h_;  // 1 / h
};

// Frames 0..frames-1 as weights of the two enclosing nodes' values and second derivatives:
// value(f) = a*y[i] + b*y[i+1] + c*m[i] + d*m[i+1] (c = d = 0 for linear interpolation).
class FramePlan {
 public:
  // nodes: strictly increasing frame indices, first 0, last frames - 1 (checked by the caller).
  void build(std::span<const std::uint16_t> nodes, std::size_t frames, bool cubic);
  // y: one value per node. Writes out[f * stride] for f < count (count <= frames). Node frames
  // get exactly their node's value. scratch: at least nodes() doubles.
  void evaluate(const double* y, double* scratch, float* out, std::size_t stride,
                std::size_t count) const;
  std::size_t nodes() const { return nodes_; }
  // The node at frame f, or -1 when f is interpolated.
  int node_at(std::size_t f) const { return frames_[f].node; }
  // The last node at or before frame f.
  std::size_t node_before(std::size_t f) const { return frames_[f].seg; }

 private:
  struct Frame {
    std::uint32_t seg = 0;  // i: the frame lies in [t[i], t[i+1]]
    int node = -1;
    double a = 1.0, b = 0.0, c = 0.0, d = 0.0;
  };
  std::vector<Frame> frames_;
  std::size_t nodes_ = 0;
  bool cubic_ = false;
  ClampedSystem system_;
};

}  // namespace hanim::codec::detail

namespace hanim::codec::detail {

// Where each channel's bytes and floats are, and the two interpolation plans, for the
// definition in force; plus scratch space so decoding a block allocates nothing.
struct ChannelPlanRef {
  Compression compression;
  bool rotation = false;
  std::size_t value_count = 0;   // floats per frame
  std::size_t value_offset = 0;  // within a decoded frame
  std::size_t data_offset = 0;   // within the block's channel data (fixed-size channels)
};

struct DefinitionPlan {
  using ChannelPlan = ChannelPlanRef;
  std::vector<ChannelPlan> channels;
  std::vector<KeyedChannel> keyed;  // the keyed channels, in definition order
  KeyedScratch keyed_scratch;
  KeyedScratchV1 keyed_scratch_v1;  // sized when a version 1 keyed block arrives
  std::size_t payload_bytes = 0;    // channel data bytes per block (fixed-size channels)
  std::size_t values_per_frame = 0;
  std::size_t frames_per_block = 0;
  FramePlan cubic, linear;
  std::vector<double> y, m;    // one per node
  std::vector<float> samples;  // node samples, 4 floats each
  std::vector<double> qnodes;  // node quaternions, 4 doubles each
  std::vector<float> quat;     // interpolated quaternions, 4 floats per frame

  void build(const StreamDefinition& def);
};

}  // namespace hanim::codec::detail
