// hanim_keyed_bits: where the bits of version 4 keyed streams go, and what other residual coders
// and predictors would make of the same keys (issue 17 items 3 and 4: "measure each idea on the
// whole corpus, keep what pays, write down what did not"). Not a benchmark of speed: a model of
// size. It parses every data packet of each stream as docs/FORMAT.md 6.2.7 lays it out (the
// keys, steps and key frames the encoder chose are kept; only the coding of the key integers is
// re-costed), so the figures are exact for "today" and exact code lengths, or entropy bounds
// where stated, for the alternatives. The "P-blocks" alternatives model blocks that may code
// their first keys, steps, key counts, key frames and widths against the previous block's
// decoded end (a format this project does not have; see p_parts).
//
// Usage: hanim_keyed_bits [--speed] [--bvh CLIP.bvh] STREAM.hms...
//   --bvh: the clip the streams were encoded from, for the parent joints (FORMAT.md 4.1: a
//          rotation channel's id is 1 + its BVH joint index); without it the parent predictor
//          is not measured.
// Prints one JSON object per stream on stdout.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hanim/codec/format.hpp"
#include "segment_bits.hpp"

namespace {

using namespace hanim::codec;
using Bytes = std::vector<std::uint8_t>;

using Bits = hanim::spec::SegmentBits;  // FORMAT.md 6.2.1

// Today's bits by field (FORMAT.md 6.2.2, 6.2.3, 6.2.7).
enum Field {
  kHeader,
  kStep,
  kKeyCount,
  kKeyFrames,
  kFirstKey,
  kDropped,
  kWidths,
  kResiduals,
  kExceptions,
  kFieldCount
};
constexpr const char* kFieldNames[kFieldCount] = {"header",     "step",      "key_count",
                                                  "key_frames", "first_key", "dropped",
                                                  "widths",     "residuals", "exceptions"};

// One channel of one block as coded.
struct Chan {
  std::size_t index = 0;          // in the definition
  std::size_t residual_bits = 0;  // today's widths, escape width, fields and exceptions
  bool rot = true;
  int q = 0;
  bool o2 = false;
  std::vector<std::size_t> t;                  // key frames
  std::vector<std::array<std::int64_t, 3>> n;  // key integers (rotation key 0: 0 0 0)
  // For the P-block model: the first key as coded (a rotation's dropped component i0 and its
  // three integers), the relative keys' dropped components, the residual widths, and the bits
  // of the fields a P-block could code against the previous block.
  int i0 = 3;
  std::array<std::int64_t, 3> a{};
  std::vector<int> ik;
  int R[3] = {0, 0, 0};
  std::size_t step_bits = 0, count_bits = 0, frames_bits = 0, first_bits = 0;
};

struct Block {
  std::size_t bits = 0;   // the segment's bits as read (without the padding)
  std::size_t bytes = 0;  // the segment's bytes
  std::array<std::size_t, kFieldCount> field{};
  int rs[2] = {0, 0};  // 6.2.7's width spread per set
  std::vector<Chan> chans;
};

std::int64_t unzig(std::uint64_t v) {
  return std::int64_t(v >> 1) ^ -std::int64_t(v & 1);
}
std::uint64_t zig(std::int64_t v) {
  return (std::uint64_t(v) << 1) ^ std::uint64_t(v >> 63);
}
int width(std::uint64_t v) {
  return v == 0 ? 0 : 64 - __builtin_clzll(v);
}

// Parses a version 4 segment (6.2.7 on 6.2.1-6.2.3); nullopt on a bad block.
std::optional<Block> parse(const StreamDefinition& def, std::span<const std::uint8_t> seg) {
  Block b;
  b.bytes = seg.size();
  const std::size_t F = def.frames_per_block;
  Bits in(seg);
  bool has[2] = {false, false};
  for (const Channel& c : def.channels) has[c.compression == Compression::KeyedQuat ? 0 : 1] = true;
  std::uint64_t base[2] = {0, 0}, wid[2] = {0, 0}, rbase[2] = {0, 0}, rspread[2] = {0, 0};
  for (int s = 0; s < 2; ++s)
    if (has[s]) base[s] = in.u(8), wid[s] = in.u(4);
  const int wk = int(in.u(4));
  for (int s = 0; s < 2; ++s)
    if (has[s]) rbase[s] = in.u(5), rspread[s] = in.u(3);
  b.rs[0] = int(rspread[0]), b.rs[1] = int(rspread[1]);
  b.field[kHeader] = in.pos();
  for (std::size_t ci = 0; ci < def.channels.size(); ++ci) {
    Chan c;
    c.index = ci;
    c.rot = def.channels[ci].compression == Compression::KeyedQuat;
    const int set = c.rot ? 0 : 1;
    std::size_t p = in.pos();
    auto account = [&](Field f) {
      b.field[f] += in.pos() - p;
      p = in.pos();
    };
    c.q = int(base[set] + in.u(int(wid[set])));
    c.step_bits = in.pos() - p;
    account(kStep);
    const std::size_t K = std::size_t(in.u(wk)) + 1;
    if (K > F) return std::nullopt;
    c.count_bits = in.pos() - p;
    account(kKeyCount);
    c.t.assign(K, 0);
    if (K >= 2) {
      c.t[K - 1] = F - 1;
      if (K >= 3) {
        if (in.u(1) == 1) {
          std::size_t k = 1;
          for (std::size_t f = 1; f + 1 < F; ++f)
            if (in.u(1) == 1) {
              if (k + 1 >= K) return std::nullopt;
              c.t[k++] = f;
            }
          if (k + 1 != K) return std::nullopt;
        } else {
          const int g = int(in.u(4));
          for (std::size_t k = 1; k + 1 < K; ++k) c.t[k] = c.t[k - 1] + std::size_t(in.u(g)) + 1;
        }
        c.o2 = in.u(1) == 1;
      }
    }
    c.frames_bits = in.pos() - p;
    account(kKeyFrames);
    std::int64_t a[3];
    if (c.rot) {
      c.i0 = int(in.u(2));
      const int W = 41 - c.q / 4 - int(in.u(3));
      if (W < 0) return std::nullopt;
      for (auto& v : a) v = in.z(W);
    } else {
      int w[3];
      for (int& v : w) v = int(in.u(5));
      for (int j = 0; j < 3; ++j) a[j] = in.z(w[j]);
    }
    c.a = {a[0], a[1], a[2]};
    c.first_bits = in.pos() - p;
    account(kFirstKey);
    c.ik.assign(K, 3);
    c.n.assign(K, {0, 0, 0});
    if (!c.rot) c.n[0] = {a[0], a[1], a[2]};
    if (K >= 2) {
      if (c.rot && in.u(1) == 1)
        for (std::size_t k = 1; k < K; ++k) c.ik[k] = int(in.u(2));
      account(kDropped);
      const std::size_t residual_start = in.pos();
      int R[3];
      for (int& r : R) r = int(rbase[set] + in.u(int(rspread[set])));
      for (int j = 0; j < 3; ++j) c.R[j] = R[j];
      const bool e = in.u(1) == 1;
      const int E = e ? int(in.u(5)) : 0;
      account(kWidths);
      std::vector<std::uint64_t> code(3 * (K - 1));
      for (std::size_t k = 1; k < K; ++k)
        for (int j = 0; j < 3; ++j) code[3 * (k - 1) + std::size_t(j)] = in.u(R[j]);
      account(kResiduals);
      for (std::size_t k = 1; k < K; ++k)
        for (int j = 0; j < 3; ++j) {
          std::uint64_t& v = code[3 * (k - 1) + std::size_t(j)];
          if (e && R[j] >= 1 && v == (std::uint64_t(1) << R[j]) - 1) v = in.u(E);
        }
      account(kExceptions);
      c.residual_bits = in.pos() - residual_start;
      for (std::size_t k = 1; k < K; ++k)
        for (std::size_t j = 0; j < 3; ++j) {
          const std::int64_t r = unzig(code[3 * (k - 1) + j]);
          const std::int64_t pr =
              c.o2 && k >= 2 ? 2 * c.n[k - 1][j] - c.n[k - 2][j] : c.n[k - 1][j];
          c.n[k][j] = pr + r;
        }
    }
    b.chans.push_back(std::move(c));
  }
  if (in.past_end()) return std::nullopt;
  b.bits = in.pos();
  return b;
}

// ---- Predictors: the residuals of keys 1..K-1 of one component --------------------------------

enum Pred { kP0, kP1, kP2, kP2s, kP3, kPredCount };
constexpr const char* kPredNames[kPredCount] = {"order0", "order1", "order2", "order2_spacing",
                                                "order3"};

std::int64_t round_div(std::int64_t a, std::int64_t b) {  // round(a / b), b > 0, halves up
  const std::int64_t n = 2 * a + b, d = 2 * b;
  return n >= 0 ? n / d : -((-n + d - 1) / d);
}

// Residuals of component j (keys 1..K-1) under predictor `p` (the first keys fall back to lower
// orders, as order 2 does in 6.2.3).
std::vector<std::int64_t> residuals(const Chan& c, std::size_t j, Pred p) {
  std::vector<std::int64_t> r;
  const auto& n = c.n;
  for (std::size_t k = 1; k < n.size(); ++k) {
    std::int64_t pr = n[k - 1][j];
    if (p == kP0) pr = c.rot ? 0 : n[0][j];
    if (p == kP2 && k >= 2) pr = 2 * n[k - 1][j] - n[k - 2][j];
    if (p == kP2s && k >= 2)
      pr = n[k - 1][j] + round_div((n[k - 1][j] - n[k - 2][j]) * std::int64_t(c.t[k] - c.t[k - 1]),
                                   std::int64_t(c.t[k - 1] - c.t[k - 2]));
    if (p == kP3) {
      if (k >= 3)
        pr = 3 * n[k - 1][j] - 3 * n[k - 2][j] + n[k - 3][j];
      else if (k >= 2)
        pr = 2 * n[k - 1][j] - n[k - 2][j];
    }
    r.push_back(n[k][j] - pr);
  }
  return r;
}

// ---- Coders: bits of one channel's three residual runs ----------------------------------------

using Runs = std::array<std::vector<std::uint64_t>, 3>;  // zigzagged, per component

// Today's (6.2.7): per component a width R (rs bits each), a 1-bit escape flag, E (5 bits) when
// set; escapes (all-ones codes) take E more bits each. Exact minimum over R and E.
double fixed_width_bits(const Runs& z, int rs) {
  double best = 1e300;
  int maxw = 0;
  for (const auto& v : z)
    for (auto x : v) maxw = std::max(maxw, width(x));
  for (int E = 0; E <= std::min(maxw + 1, 31); ++E) {
    const bool use = E > 0;
    double total = 3.0 * rs + 1 + (use ? 5 : 0);
    for (const auto& v : z) {
      double bj = 1e300;
      for (int R = 0; R <= 31; ++R) {
        const std::uint64_t all = R ? (std::uint64_t(1) << R) - 1 : 0;
        double cost = double(v.size()) * R;
        bool ok = true;
        for (auto x : v) {
          if (use && R >= 1 && x >= all) {  // an escape: the value follows in E bits
            if (width(x) > E) ok = false;
            cost += E;
          } else if (x > all) {
            ok = false;
          }
        }
        if (ok) bj = std::min(bj, cost);
      }
      total += bj;
    }
    best = std::min(best, total);
  }
  return best;
}

// Fixed-width fields with a width per group of G keys (frame-of-reference packing, as PFor-style
// integer codecs do): each component's widest value sets R (rs bits, as today), then per group a
// d of dbits bits gives the group's width R - d (no escapes). Every field stays at a computable
// offset once a channel's group widths are read, so the decoder keeps today's shape. Per channel
// the cheaper of this and today's fields (1 bit).
double grouped_width_bits(const Runs& z, int rs, std::size_t G, int dbits) {
  double total = 3.0 * rs;
  for (const auto& v : z) {
    int R = 0;
    for (auto x : v) R = std::max(R, width(x));
    for (std::size_t g = 0; g < v.size(); g += G) {
      int w = 0;
      const std::size_t end = std::min(v.size(), g + G);
      for (std::size_t i = g; i < end; ++i) w = std::max(w, width(v[i]));
      w = std::max(w, R - ((1 << dbits) - 1));
      total += dbits + double(end - g) * w;
    }
  }
  return total;
}

// The same with today's escapes inside the groups: E (5 bits, the widest value's width) once per
// channel, a group's all-ones code an escape to E bits after the fields; each group's d chosen
// by exact size.
double grouped_escape_bits(const Runs& z, int rs, std::size_t G, int dbits) {
  int E = 0;
  for (const auto& v : z)
    for (auto x : v) E = std::max(E, width(x));
  double total = 3.0 * rs + 1 + 5;
  for (const auto& v : z) {
    int R = 0;
    for (auto x : v) R = std::max(R, width(x));
    for (std::size_t g = 0; g < v.size(); g += G) {
      const std::size_t end = std::min(v.size(), g + G);
      double best = 1e300;
      for (int d = 0; d < (1 << dbits); ++d) {
        const int w = std::max(0, R - d);
        const std::uint64_t all = w ? (std::uint64_t(1) << w) - 1 : 0;
        double cost = double(end - g) * w;
        bool ok = true;
        for (std::size_t i = g; i < end; ++i)
          if (w >= 1 && v[i] >= all)
            cost += E;
          else if (v[i] > all)
            ok = false;
        if (ok) best = std::min(best, cost);
      }
      total += dbits + best;
    }
  }
  return total;
}

// Rice with one k per component (kbits to send each k): quotient in unary, k low bits.
// A quotient of kRiceLimit or more is an escape: kRiceLimit zeros, a one, then the value in 32
// bits (so a reader needs one 64-bit window per code).
constexpr int kRiceLimit = 24;
double rice_bits(const std::vector<std::uint64_t>& v, int k) {
  double b = 0;
  for (auto x : v)
    b += (x >> k) >= std::uint64_t(kRiceLimit) ? kRiceLimit + 1 + 32 : double(x >> k) + 1 + k;
  return b;
}
double rice_best_bits(const Runs& z, int kbits) {
  double total = 0;
  for (const auto& v : z) {
    double bj = 1e300;
    for (int k = 0; k < (1 << kbits); ++k) bj = std::min(bj, rice_bits(v, k));
    total += bj + kbits;
  }
  return total;
}
// Exp-Golomb of order k per component.
double expgolomb_best_bits(const Runs& z, int kbits) {
  double total = 0;
  for (const auto& v : z) {
    double bj = 1e300;
    for (int k = 0; k < (1 << kbits); ++k) {
      double b = 0;
      for (auto x : v) b += 2.0 * width((x >> k) + 1) - 1 + k;
      bj = std::min(bj, b);
    }
    total += bj + kbits;
  }
  return total;
}
// Adaptive Rice (LOCO-I/JPEG-LS style): per component k from a running sum A of values and count
// N (A starts at 2^k0 with k0 sent in 4 bits per component; halved when N reaches 16).
double adaptive_rice_bits(const Runs& z) {
  double total = 0;
  for (const auto& v : z) {
    double bj = 1e300;
    for (int k0 = 0; k0 < 16; ++k0) {
      double b = 4;
      std::uint64_t A = std::uint64_t(1) << k0, N = 1;
      for (auto x : v) {
        int k = 0;
        while ((N << k) < A && k < 30) ++k;
        b += double(x >> k) + 1 + k;
        A += x, ++N;
        if (N == 16) A >>= 1, N >>= 1;
      }
      bj = std::min(bj, b);
    }
    total += bj;
  }
  return total;
}

// Entropy bounds of a parametric model per component (what rANS/tANS with a frozen family of
// tables indexed by a per-component parameter, 6 bits, would approach): the best two-sided
// geometric (discrete Laplace) or discrete Gaussian of 64 scales 2^(i/4 - 2).
double laplace_bits(const std::vector<std::uint64_t>& v, double scale) {
  const double th = std::exp(-1.0 / scale);
  double b = 0;
  for (auto x : v) {
    const double a = std::fabs(double(unzig(x)));
    b += -std::log2((1 - th) / (1 + th)) - a * std::log2(th);
  }
  return b;
}
double gauss_bits(const std::vector<std::uint64_t>& v, double sigma) {
  double norm = 0;
  const int lim = int(10 * sigma) + 2;
  for (int r = -lim; r <= lim; ++r) norm += std::exp(-0.5 * r * r / (sigma * sigma));
  double b = 0;
  for (auto x : v) {
    const double a = double(unzig(x));
    const double pr = std::max(std::exp(-0.5 * a * a / (sigma * sigma)) / norm, 1e-12);
    b += -std::log2(pr);
  }
  return b;
}
template <class Fn>
double parametric_bits(const Runs& z, Fn model) {
  double total = 0;
  for (const auto& v : z) {
    if (v.empty()) continue;
    double bj = 1e300;
    for (int i = 0; i < 64; ++i) bj = std::min(bj, model(v, std::exp2(i / 4.0 - 2)));
    total += bj + 6;
  }
  return total;
}

// Bucket token of a zigzagged value (its bit width, 0..32) and its extra bits (width - 1).
int token(std::uint64_t x) {
  return width(x);
}
int extra(std::uint64_t x) {
  return x <= 1 ? 0 : width(x) - 1;
}

// Huffman code lengths of counts (package-merge not needed: lengths are small here).
std::vector<int> huffman_lengths(const std::vector<double>& counts) {
  std::vector<int> len(counts.size(), 0);
  std::vector<std::pair<double, std::vector<int>>> nodes;
  for (std::size_t i = 0; i < counts.size(); ++i)
    if (counts[i] > 0) nodes.push_back({counts[i], {int(i)}});
  if (nodes.size() == 1) len[std::size_t(nodes[0].second[0])] = 1;
  while (nodes.size() > 1) {
    std::sort(nodes.begin(), nodes.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    auto a = nodes.back();
    nodes.pop_back();
    auto& b = nodes.back();
    for (int s : a.second) ++len[std::size_t(s)];
    for (int s : b.second) ++len[std::size_t(s)];
    b.first += a.first;
    b.second.insert(b.second.end(), a.second.begin(), a.second.end());
  }
  return len;
}

// Static table coder per block over tokens (the zigzag value's bit width, plus its extra bits),
// one table per context. Table cost: 5 bits (largest token) + 4 bits per token up to it (a
// canonical Huffman length, or a tANS/rANS normalised count at about the same cost).
struct TableCost {
  double huffman = 0, entropy = 0;
};
TableCost table_bits(const std::map<int, std::vector<double>>& counts_by_ctx) {
  TableCost c;
  for (const auto& [ctx, counts] : counts_by_ctx) {
    double n = 0;
    int top = 0;
    for (std::size_t i = 0; i < counts.size(); ++i)
      if (counts[i] > 0) n += counts[i], top = int(i);
    if (n == 0) continue;
    const double table = 5 + 4.0 * (top + 1);
    const auto len = huffman_lengths(counts);
    for (std::size_t i = 0; i < counts.size(); ++i)
      if (counts[i] > 0) {
        c.huffman += counts[i] * len[i];
        c.entropy += -counts[i] * std::log2(counts[i] / n);
      }
    c.huffman += table;
    c.entropy += table;
  }
  return c;
}

// ---- P-blocks: fields coded against the previous block's decoded end (issue 17 item 4) -------
// Not a format: a cost model of what a block that may refer to the block before it would save.
// Blocks do not share a frame (FORMAT.md section 7: first_frame(next) = first_frame +
// frame_count), so block b's frame 0 is one frame after block b-1's last key (its frame F-1,
// a key whenever K >= 2, exactly the key's value). Predictions use the previous block's decoded
// values (keys as 6.2.3 step 5 builds them), so an encoder predicting from the same decoded
// values drifts no further than today's bound.

using Quat = std::array<double, 4>;  // x y z w; a 0x41 value in the first three

double step_of(int q) {
  return std::exp2(q / 4.0 - 40);
}
Quat smallest_three(int i, const std::array<std::int64_t, 3>& b, double s) {
  Quat r{};
  double sum = 0;
  for (int c = 0, j = 0; c < 4; ++c)
    if (c != i) {
      r[std::size_t(c)] = double(b[std::size_t(j++)]) * s;
      sum += r[std::size_t(c)] * r[std::size_t(c)];
    }
  r[std::size_t(i)] = std::sqrt(std::max(0.0, 1 - sum));
  if (sum > 1)
    for (double& v : r) v /= std::sqrt(sum);
  return r;
}
Quat qmul(const Quat& a, const Quat& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}
double qdot(const Quat& a, const Quat& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

// A channel's decoded keys (6.2.3 step 5), hemisphere signs applied.
std::vector<Quat> decoded_keys(const Chan& c) {
  const double s = step_of(c.q);
  std::vector<Quat> k(c.t.size());
  if (!c.rot) {
    for (std::size_t i = 0; i < k.size(); ++i)
      k[i] = {double(c.n[i][0]) * s, double(c.n[i][1]) * s, double(c.n[i][2]) * s, 0};
    return k;
  }
  const Quat q0 = smallest_three(c.i0, c.a, s);
  k[0] = q0;
  Quat prev_raw = q0;
  double sigma = 1;
  for (std::size_t i = 1; i < k.size(); ++i) {
    const Quat raw = qmul(q0, smallest_three(c.ik[i], c.n[i], s));
    if (qdot(raw, prev_raw) < 0) sigma = -sigma;
    prev_raw = raw;
    for (std::size_t j = 0; j < 4; ++j) k[i][j] = sigma * raw[j];
  }
  return k;
}

// An Elias-gamma-like code of a small signed delta: 1 bit for 0, else 1 + Exp-Golomb(0) of
// zigzag(d) - 1 (+-1 in 2 or 4 bits).
double delta_bits(std::int64_t d) {
  if (d == 0) return 1;
  const std::uint64_t v = zig(d) - 1;
  return 1 + 2.0 * (width(v + 1) - 1) + 1;
}
// Three signed integers: one width per channel (u(5)) and three fields, or Rice with one k
// (u(4)) for the three.
double three_width_bits(const std::array<std::int64_t, 3>& e) {
  int w = 0;
  for (auto x : e) w = std::max(w, width(zig(x)));
  return 5 + 3.0 * w;
}
double three_rice_bits(const std::array<std::int64_t, 3>& e) {
  std::vector<std::uint64_t> v;
  for (auto x : e) v.push_back(zig(x));
  double best = 1e300;
  for (int k = 0; k < 16; ++k) best = std::min(best, rice_bits(v, k));
  return 4 + best;
}

// Per block, the bits of each part a P-block could code differently: today's and the P-block's.
enum PPart {
  kFirstToday,
  kFirstLastW,   // first key from the previous block's last key, one width per channel
  kFirstLastR,   // the same, Rice
  kFirstSlopeW,  // first key from the last key + one frame of its end slope, width per channel
  kFirstSlopeR,  // the same, Rice
  kStepToday,    // steps with the sets' qr/wr header fields
  kStepP,        // delta to the previous block's step
  kCountToday,   // key counts with wk
  kCountP,       // delta to the previous block's count
  kFramesToday,  // key frames (and o2)
  kFramesP,      // 1 bit "the previous block's key frames", else today's
  kWidthsToday,  // residual widths with rb/rs
  kWidthsP,      // deltas to the previous block's widths
  kResToday,     // the residual fields (model of today)
  kResSlope,     // the first residual predicted from the previous block's end slope
  kPPartCount
};
using PParts = std::array<double, kPPartCount>;

PParts p_parts(const Block& prev, const Block& b) {
  PParts r{};
  bool has[2] = {false, false};
  for (const Chan& c : b.chans) has[c.rot ? 0 : 1] = true;
  const int sets = int(has[0]) + int(has[1]);
  r[kStepToday] = 12.0 * sets;
  r[kCountToday] = 4;
  r[kWidthsToday] = 8.0 * sets;
  bool width_fallback[2] = {false, false};
  for (std::size_t i = 0; i < b.chans.size(); ++i) {
    const Chan& c = b.chans[i];
    const Chan& p = prev.chans[i];
    const double s = step_of(c.q);
    const std::size_t K = c.t.size(), Kp = p.t.size();
    const int rs = b.rs[c.rot ? 0 : 1];
    r[kFirstToday] += double(c.first_bits);
    r[kStepToday] += double(c.step_bits);
    r[kStepP] += delta_bits(c.q - p.q);
    r[kCountToday] += double(c.count_bits);
    r[kCountP] += delta_bits(std::int64_t(K) - std::int64_t(Kp));
    r[kFramesToday] += double(c.frames_bits);
    r[kFramesP] += K >= 3 ? (c.t == p.t ? 2.0 : 1.0 + double(c.frames_bits)) : 0.0;
    if (K >= 2) {
      r[kWidthsToday] += 3.0 * rs;
      if (Kp >= 2) {
        for (int j = 0; j < 3; ++j) r[kWidthsP] += delta_bits(c.R[j] - p.R[j]);
      } else {
        r[kWidthsP] += 3.0 * rs;
        width_fallback[c.rot ? 0 : 1] = true;
      }
    }
    // The previous block's decoded end and its end slope (6.2.3 step 6: one-sided at the end).
    const std::vector<Quat> pk = decoded_keys(p);
    const Quat last = pk.back();
    Quat slope{};
    if (Kp >= 2)
      for (std::size_t j = 0; j < 4; ++j)
        slope[j] = (pk[Kp - 1][j] - pk[Kp - 2][j]) / double(p.t[Kp - 1] - p.t[Kp - 2]);
    for (int variant = 0; variant < 2; ++variant) {
      Quat P = last;
      if (variant == 1) {
        for (std::size_t j = 0; j < 4; ++j) P[j] += slope[j];
        if (c.rot) {
          const double l = std::sqrt(qdot(P, P));
          for (double& v : P) v /= l;
        }
      }
      std::array<std::int64_t, 3> e{};
      double extra = 0;
      if (c.rot) {
        int ip = 0;
        for (int j = 1; j < 4; ++j)
          if (std::fabs(P[std::size_t(j)]) > std::fabs(P[std::size_t(ip)])) ip = j;
        extra = c.i0 == ip ? 1 : 3;  // 1 bit: "the prediction's largest component", else u(2)
        if (P[std::size_t(c.i0)] < 0)
          for (double& v : P) v = -v;
        for (int cc = 0, j = 0; cc < 4; ++cc)
          if (cc != c.i0) {
            e[std::size_t(j)] = c.a[std::size_t(j)] - std::llround(P[std::size_t(cc)] / s);
            ++j;
          }
      } else {
        for (std::size_t j = 0; j < 3; ++j) e[j] = c.a[j] - std::llround(P[j] / s);
      }
      r[variant == 0 ? kFirstLastW : kFirstSlopeW] += extra + three_width_bits(e);
      r[variant == 0 ? kFirstLastR : kFirstSlopeR] += extra + three_rice_bits(e);
    }
    // The first residual from the end slope: key 1 predicted t_1 frames along it (today: n_0).
    if (K >= 2) {
      Runs z;
      for (std::size_t j = 0; j < 3; ++j)
        for (auto x : residuals(c, j, c.o2 ? kP2 : kP1)) z[j].push_back(zig(x));
      r[kResToday] += fixed_width_bits(z, rs);
      std::array<std::int64_t, 3> pred{};  // the predicted n_1 - n_0
      bool use = Kp >= 2;
      if (use && !c.rot) {
        for (std::size_t j = 0; j < 3; ++j) pred[j] = std::llround(slope[j] * double(c.t[1]) / s);
      } else if (use && c.ik[1] == 3) {
        // The previous block's last turn between keys, in the body frame as a relative key is,
        // its angle scaled to t_1 frames.
        Quat d = qmul({-pk[Kp - 2][0], -pk[Kp - 2][1], -pk[Kp - 2][2], pk[Kp - 2][3]}, pk[Kp - 1]);
        if (d[3] < 0)
          for (double& v : d) v = -v;
        const double vn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double ang = 2 * std::atan2(vn, d[3]);
        const double scaled =
            std::min(M_PI, ang * double(c.t[1]) / double(p.t[Kp - 1] - p.t[Kp - 2]));
        for (std::size_t j = 0; j < 3; ++j)
          pred[j] = vn > 0 ? std::llround(d[j] / vn * std::sin(scaled / 2) / s) : 0;
      } else {
        use = false;
      }
      if (use)
        for (std::size_t j = 0; j < 3; ++j) z[j][0] = zig(unzig(z[j][0]) - pred[j]);
      r[kResSlope] += fixed_width_bits(z, rs);
    }
  }
  for (int set = 0; set < 2; ++set)
    if (width_fallback[set]) r[kWidthsP] += 8;
  return r;
}

// What a P-block may code against the previous block: per part the cheaper of today's coding
// and the P-block's, with the bits that say which.
struct PVariant {
  const char* name;
  bool first[4];  // which first-key predictions may be chosen (kFirstLastW ...)
  bool fields;    // steps, key counts, key frames, widths
  bool res;       // the first residual from the end slope
};
constexpr PVariant kPVariants[] = {
    {"first key from the previous block's last key, one width per channel",
     {true, false, false, false},
     false,
     false},
    {"first key from the previous block's last key, Rice",
     {false, true, false, false},
     false,
     false},
    {"first key from the last key + its end slope, one width per channel",
     {false, false, true, false},
     false,
     false},
    {"first key from the last key + its end slope, Rice",
     {false, false, false, true},
     false,
     false},
    {"steps, key counts, key frames, widths from the previous block's",
     {false, false, false, false},
     true,
     false},
    {"first residual from the previous block's end slope",
     {false, false, false, false},
     false,
     true},
    {"all: first key (best of 4), fields, first residual", {true, true, true, true}, true, true},
};
double p_saving(const PParts& r, const PVariant& v) {
  double save = 0;
  int choices = 1;
  double first = r[kFirstToday];
  for (int k = 0; k < 4; ++k)
    if (v.first[k]) {
      first = std::min(first, r[std::size_t(kFirstLastW + k)]);
      ++choices;
    }
  if (choices > 1) save += r[kFirstToday] - first - std::ceil(std::log2(double(choices)));
  if (v.fields)
    for (int part : {kStepToday, kCountToday, kFramesToday, kWidthsToday})
      save += r[std::size_t(part)] - std::min(r[std::size_t(part)], r[std::size_t(part + 1)]) - 1;
  if (v.res) save += r[kResToday] - std::min(r[kResToday], r[kResSlope]) - 1;
  return save;
}

// ---- Decode speed of the residual fields alone ------------------------------------------------
// The same residuals (today's predictor) written three ways per block, and decoded into key
// integers (the prediction included, as the real decoder does): today's fixed-width fields
// (each component's width its largest value's, no escapes), Rice codes with one k per component
// in one bit string (key by key, components interleaved, as today's fields), and Rice codes in
// three bit strings, one per component (three independent chains of variable-length reads).
// Widths and k are kept beside the bits (not read from them), so only the field reads differ.

struct SpeedChan {
  std::uint32_t keys = 0;  // K - 1
  bool o2 = false;
  std::uint8_t w[3] = {0, 0, 0};  // fixed widths
  std::uint8_t k[3] = {0, 0, 0};  // Rice parameters
};
struct SpeedBlock {
  std::vector<SpeedChan> chans;
  std::vector<std::uint8_t> fixed, rice, rice3[3], grouped;
};

class BitWriter {
 public:
  void put(std::uint64_t v, int n) {  // n <= 57
    for (int i = 0; i < n; ++i, ++pos_) {
      if (pos_ / 8 >= bytes.size()) bytes.push_back(0);
      bytes[pos_ / 8] |= std::uint8_t(((v >> i) & 1u) << (pos_ % 8));
    }
  }
  void rice(std::uint64_t v, int k) {
    const std::uint64_t q = v >> k;
    if (q >= std::uint64_t(kRiceLimit)) {  // the escape
      put(std::uint64_t(1) << kRiceLimit, kRiceLimit + 1);
      put(v, 32);
      return;
    }
    put(std::uint64_t(1) << q, int(q) + 1);  // q zeros, then a one
    put(v & ((std::uint64_t(1) << k) - 1), k);
  }
  std::vector<std::uint8_t> done() {
    bytes.resize(bytes.size() + 16, 0);
    return bytes;
  }
  std::vector<std::uint8_t> bytes;

 private:
  std::size_t pos_ = 0;
};

inline std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline std::int32_t unzig32(std::uint32_t v) {
  return std::int32_t(v >> 1) ^ -std::int32_t(v & 1);
}

// Decodes one block; writes the key integers to `out` (3 per key). Returns a checksum.
inline std::uint32_t fixed_read(const std::uint8_t* base, std::size_t& p, int w) {
  const std::uint64_t v = (load64(base + (p >> 3)) >> (p & 7)) & ((std::uint64_t(1) << w) - 1);
  p += std::size_t(w);
  return std::uint32_t(v);
}
inline std::uint32_t rice_read(const std::uint8_t* base, std::size_t& p, int k) {
  const std::uint64_t w = load64(base + (p >> 3)) >> (p & 7);
  const int q = __builtin_ctzll(w | (std::uint64_t(1) << kRiceLimit));  // the unary quotient
  if (q >= kRiceLimit) [[unlikely]] {
    p += kRiceLimit + 1;
    return fixed_read(base, p, 32);
  }
  p += std::size_t(q + 1 + k);
  return std::uint32_t((std::uint64_t(q) << k) | ((w >> (q + 1)) & ((std::uint64_t(1) << k) - 1)));
}
template <int kind>  // 0 fixed, 1 Rice, 2 Rice in three strings, 3 fixed per group of 4 keys
std::uint32_t decode_residuals(const SpeedBlock& b, std::int32_t* out) {
  std::size_t p0 = 0, p1 = 0, p2 = 0;
  std::uint32_t sum = 0;
  const std::uint8_t* s0 = kind == 0   ? b.fixed.data()
                           : kind == 1 ? b.rice.data()
                           : kind == 3 ? b.grouped.data()
                                       : b.rice3[0].data();
  const std::uint8_t* s1 = kind == 2 ? b.rice3[1].data() : s0;
  const std::uint8_t* s2 = kind == 2 ? b.rice3[2].data() : s0;
  for (const SpeedChan& c : b.chans) {
    std::int32_t n1[3] = {0, 0, 0}, n2[3] = {0, 0, 0};
    int m0 = kind == 0 || kind == 3 ? c.w[0] : c.k[0],
        m1 = kind == 0 || kind == 3 ? c.w[1] : c.k[1],
        m2 = kind == 0 || kind == 3 ? c.w[2] : c.k[2];
    for (std::uint32_t key = 0; key < c.keys; ++key) {
      std::uint32_t v[3];
      if constexpr (kind == 3) {
        if (key % 4 == 0) {  // the group's three 2-bit width offsets
          const std::uint32_t d = fixed_read(s0, p0, 6);
          m0 = std::max(0, c.w[0] - int(d & 3)), m1 = std::max(0, c.w[1] - int((d >> 2) & 3)),
          m2 = std::max(0, c.w[2] - int(d >> 4));
        }
        v[0] = fixed_read(s0, p0, m0), v[1] = fixed_read(s0, p0, m1), v[2] = fixed_read(s0, p0, m2);
      } else if constexpr (kind == 0) {
        v[0] = fixed_read(s0, p0, m0), v[1] = fixed_read(s0, p0, m1), v[2] = fixed_read(s0, p0, m2);
      } else if constexpr (kind == 1) {
        v[0] = rice_read(s0, p0, m0), v[1] = rice_read(s0, p0, m1), v[2] = rice_read(s0, p0, m2);
      } else {
        v[0] = rice_read(s0, p0, m0), v[1] = rice_read(s1, p1, m1), v[2] = rice_read(s2, p2, m2);
      }
      const bool o2 = c.o2 && key >= 1;
      for (int j = 0; j < 3; ++j) {
        const std::int32_t n = (o2 ? 2 * n1[j] - n2[j] : n1[j]) + unzig32(v[j]);
        n2[j] = n1[j], n1[j] = n;
        out[j] = n;
        sum += std::uint32_t(n);
      }
      out += 3;
    }
  }
  return sum;
}

struct Speed {
  double fixed = 0, rice = 0, rice3 = 0, grouped = 0;  // ns per pose, the fastest of 9 runs
};

Speed decode_speed(const std::vector<SpeedBlock>& blocks, std::size_t frames) {
  std::size_t ints = 0;
  for (const auto& b : blocks)
    for (const auto& c : b.chans) ints += 3 * c.keys;
  std::vector<std::int32_t> out(ints + 3);
  auto time = [&](auto fn) {
    std::vector<double> runs;
    volatile std::uint32_t sink = 0;
    // CPU time of this thread: the machine is shared, and preemption is not the decoder's.
    auto now = [] {
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    for (int r = 0; r < 9; ++r) {
      std::size_t reps = 0;
      const double t0 = now();
      double el = 0;
      do {
        std::int32_t* o = out.data();
        for (const auto& b : blocks) {
          sink = sink + fn(b, o);
          for (const auto& c : b.chans) o += 3 * c.keys;
        }
        ++reps;
        el = now() - t0;
      } while (el < 0.05);
      runs.push_back(el * 1e9 / double(reps) / double(frames));
    }
    std::sort(runs.begin(), runs.end());
    return runs.front();
  };
  // The four layouts must give the same key integers.
  std::uint32_t check[4] = {0, 0, 0, 0};
  {
    std::vector<std::int32_t> o(ints + 3);
    for (const auto& b : blocks) {
      check[0] += decode_residuals<0>(b, o.data());
      check[1] += decode_residuals<1>(b, o.data());
      check[2] += decode_residuals<2>(b, o.data());
      check[3] += decode_residuals<3>(b, o.data());
    }
    if (check[1] != check[0] || check[2] != check[0] || check[3] != check[0])
      std::fprintf(stderr, "hanim_keyed_bits: the layouts decode differently\n");
  }
  Speed sp;
  sp.fixed = time([](const SpeedBlock& b, std::int32_t* o) { return decode_residuals<0>(b, o); });
  sp.rice = time([](const SpeedBlock& b, std::int32_t* o) { return decode_residuals<1>(b, o); });
  sp.rice3 = time([](const SpeedBlock& b, std::int32_t* o) { return decode_residuals<2>(b, o); });
  sp.grouped = time([](const SpeedBlock& b, std::int32_t* o) { return decode_residuals<3>(b, o); });
  return sp;
}

// The three layouts of a parsed block (today's predictor, per channel as coded).
SpeedBlock speed_block(const Block& blk) {
  SpeedBlock sb;
  BitWriter fw, rw, r3[3], gw;
  for (const Chan& c : blk.chans) {
    if (c.t.size() < 2) continue;
    SpeedChan sc;
    sc.keys = std::uint32_t(c.t.size() - 1);
    sc.o2 = c.o2;
    Runs z;
    for (std::size_t j = 0; j < 3; ++j)
      for (auto x : residuals(c, j, c.o2 ? kP2 : kP1)) z[j].push_back(zig(x));
    for (std::size_t j = 0; j < 3; ++j) {
      int w = 0, bestk = 0;
      double best = 1e300;
      for (auto x : z[j]) w = std::max(w, width(x));
      for (int k = 0; k < 16; ++k)
        if (rice_bits(z[j], k) < best) best = rice_bits(z[j], k), bestk = k;
      sc.w[j] = std::uint8_t(w), sc.k[j] = std::uint8_t(bestk);
    }
    int gwid[3] = {0, 0, 0};
    for (std::size_t key = 0; key < sc.keys; ++key) {
      if (key % 4 == 0) {  // the group's widths: its widest value's, at most 3 below the channel's
        std::uint64_t d = 0;
        for (std::size_t j = 0; j < 3; ++j) {
          int w = 0;
          for (std::size_t i = key; i < std::min<std::size_t>(key + 4, sc.keys); ++i)
            w = std::max(w, width(z[j][i]));
          w = std::max(w, sc.w[j] - 3);
          gwid[j] = w;
          d |= std::uint64_t(sc.w[j] - w) << (2 * j);
        }
        gw.put(d, 6);
      }
      for (std::size_t j = 0; j < 3; ++j) {
        fw.put(z[j][key], sc.w[j]);
        rw.rice(z[j][key], sc.k[j]);
        r3[j].rice(z[j][key], sc.k[j]);
        gw.put(z[j][key], gwid[j]);
      }
    }
    sb.chans.push_back(sc);
  }
  sb.fixed = fw.done(), sb.rice = rw.done(), sb.grouped = gw.done();
  for (int j = 0; j < 3; ++j) sb.rice3[j] = r3[j].done();
  return sb;
}

// ---- The stream -------------------------------------------------------------------------------

Bytes read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(f), {});
}

// Parents from the BVH hierarchy: joint index -> parent joint index (-1 for the root).
std::vector<int> bvh_parents(const std::string& path) {
  std::ifstream f(path);
  std::vector<int> parent, stack;
  std::string w;
  int pending = -1;
  bool end_site = false;
  while (f >> w) {
    if (w == "MOTION") break;
    if (w == "ROOT" || w == "JOINT") {
      parent.push_back(stack.empty() ? -1 : stack.back());
      pending = int(parent.size()) - 1;
    } else if (w == "End") {
      end_site = true;
    } else if (w == "{") {
      stack.push_back(end_site ? -2 : pending);
      end_site = false;
    } else if (w == "}") {
      if (!stack.empty()) stack.pop_back();
    }
    // An End Site's braces push -2; no joint is read inside one.
  }
  return parent;
}

bool g_speed = false;  // --speed

bool run(const std::string& path, const std::vector<int>& parents) {
  const Bytes s = read_file(path);
  std::optional<StreamDefinition> def;
  std::vector<Block> blocks;
  std::size_t frames = 0, def_bytes = 0, pos = 0, bad = 0;
  while (pos + kPacketHeaderBytes <= s.size()) {
    const auto h = parse_packet_header(std::span(s).subspan(pos));
    if (!h) break;
    const std::span<const std::uint8_t> payload(s.data() + pos + kPacketHeaderBytes,
                                                h->payload_length);
    if (h->version != kFormatVersion4) {
      std::fprintf(stderr, "%s: version %d, not 4\n", path.c_str(), h->version);
      return false;
    }
    if (h->type == std::uint8_t(PacketType::ChannelDefinition)) {
      auto d = parse_definition_payload(payload, {}, h->version);
      if (d) def = *d;
      def_bytes += kPacketHeaderBytes + h->payload_length;
    } else if (h->type == std::uint8_t(PacketType::Data) && def) {
      frames += std::size_t(payload[10] | payload[11] << 8);
      auto b = parse(*def, payload.subspan(kBlockHeaderBytes));
      if (b)
        blocks.push_back(std::move(*b));
      else
        ++bad;
    }
    pos += kPacketHeaderBytes + h->payload_length;
  }
  if (!def || blocks.empty()) {
    std::fprintf(stderr, "%s: no definition or no data\n", path.c_str());
    return false;
  }
  const double seconds = double(frames) / def->rate.fps();
  // Channel index of each channel's parent rotation (by id, FORMAT.md 4.1), or -1.
  std::vector<int> parent_chan(def->channels.size(), -1);
  if (!parents.empty()) {
    std::map<int, int> by_id;
    for (std::size_t i = 0; i < def->channels.size(); ++i)
      if (def->channels[i].compression == Compression::KeyedQuat)
        by_id[def->channels[i].id] = int(i);
    for (std::size_t i = 0; i < def->channels.size(); ++i) {
      const int joint = int(def->channels[i].id) - 1;
      if (def->channels[i].compression != Compression::KeyedQuat || joint < 0 ||
          joint >= int(parents.size()) || parents[std::size_t(joint)] < 0)
        continue;
      auto it = by_id.find(1 + parents[std::size_t(joint)]);
      if (it != by_id.end()) parent_chan[i] = it->second;
    }
  }

  std::array<double, kFieldCount> fields{};
  double seg_bytes = 0, keys = 0, channel_frames = 0, residual_count = 0;
  std::map<std::string, double> alt;  // alternative -> sum over blocks of the segment's bytes
  std::map<std::string, double> p_part_bits;  // the P-block model's parts, bits over the stream
  // Per block: the bits outside the residual coding, and each alternative's residual bits (a
  // block without channels of two or more keys has none: its segment is `other` alone).
  std::vector<std::pair<double, std::map<std::string, double>>> per_block;
  // Frozen-table model (a token table per context fixed in the format): counts over the stream.
  std::map<int, std::vector<double>> frozen_counts;
  double frozen_extra = 0, frozen_param = 0, frozen_other = 0;
  for (const Block& b : blocks) {
    for (int f = 0; f < kFieldCount; ++f) fields[std::size_t(f)] += double(b.field[std::size_t(f)]);
    seg_bytes += double(b.bytes);
    const double other =
        double(b.bits) - double(b.field[kWidths] + b.field[kResiduals] + b.field[kExceptions]);
    std::map<std::string, double> bits;  // alternative -> this block's residual bits
    std::map<int, std::vector<double>> tab_set, tab_comp, tab_chan;
    double tab_extra = 0;
    // Per channel residuals under each predictor (keys 1..K-1), zigzagged.
    std::vector<std::array<Runs, kPredCount>> runs(b.chans.size());
    std::vector<std::array<std::vector<std::int64_t>, 3>> today_r(b.chans.size());
    for (std::size_t i = 0; i < b.chans.size(); ++i) {
      const Chan& c = b.chans[i];
      keys += double(c.t.size());
      channel_frames += double(def->frames_per_block);
      if (c.t.size() < 2) continue;
      for (int p = 0; p < kPredCount; ++p)
        for (std::size_t j = 0; j < 3; ++j) {
          const auto r = residuals(c, j, Pred(p));
          for (auto x : r) runs[i][std::size_t(p)][j].push_back(zig(x));
        }
      for (std::size_t j = 0; j < 3; ++j) today_r[i][j] = residuals(c, j, c.o2 ? kP2 : kP1);
    }
    for (std::size_t i = 0; i < b.chans.size(); ++i) {
      const Chan& c = b.chans[i];
      if (c.t.size() < 2) continue;
      const int rs = b.rs[c.rot ? 0 : 1];
      const Runs& today = runs[i][c.o2 ? kP2 : kP1];
      residual_count += 3.0 * double(c.t.size() - 1);
      // Coders, today's predictor choice.
      bits["fixed_width(model of today)"] += fixed_width_bits(today, rs);
      for (std::size_t G : {3, 4, 8})
        bits["fixed_width per group of " + std::to_string(G) +
             " keys (2-bit widths) with escapes, or today's per channel"] +=
            std::min(fixed_width_bits(today, rs), std::min(grouped_width_bits(today, rs, G, 2),
                                                           grouped_escape_bits(today, rs, G, 2))) +
            1;
      for (std::size_t G : {2, 3, 4, 8})
        for (int dbits : {1, 2, 3})
          bits["fixed_width per group of " + std::to_string(G) + " keys (" + std::to_string(dbits) +
               "-bit widths), or today's per channel"] +=
              std::min(fixed_width_bits(today, rs), grouped_width_bits(today, rs, G, dbits)) + 1;
      if (std::getenv("HANIM_KEYED_BITS_DEBUG") &&
          std::fabs(fixed_width_bits(today, rs) - double(c.residual_bits)) > 0.5)
        std::fprintf(stderr, "channel %zu K %zu: coded %zu, model %.0f\n", i, c.t.size(),
                     c.residual_bits, fixed_width_bits(today, rs));
      bits["rice_k_per_component"] += rice_best_bits(today, 4);
      bits["expgolomb_k_per_component"] += expgolomb_best_bits(today, 4);
      bits["adaptive_rice"] += adaptive_rice_bits(today);
      bits["parametric laplace (rANS bound)"] += parametric_bits(today, laplace_bits);
      bits["parametric gauss (rANS bound)"] += parametric_bits(today, gauss_bits);
      for (std::size_t j = 0; j < 3; ++j)
        for (auto x : today[j]) {
          const int t = token(x);
          auto add = [&](std::map<int, std::vector<double>>& m, int ctx) {
            auto& v = m[ctx];
            if (v.size() < 34) v.resize(34);
            v[std::size_t(t)] += 1;
          };
          add(tab_set, c.rot ? 0 : 1);
          add(tab_comp, (c.rot ? 0 : 3) + int(j));
          add(tab_chan, int(3 * i + j));
          tab_extra += extra(x);
          // Frozen tables by the component's width class (its fixed-width R, rs bits to send).
          int R = 0;
          for (auto y : today[j]) R = std::max(R, width(y));
          auto& v = frozen_counts[R];
          if (v.size() < 34) v.resize(34);
          v[std::size_t(t)] += 1;
          frozen_extra += extra(x);
        }
      frozen_param += 3.0 * 5;
      // Predictors, each coded with the fixed-width coder and with Rice: per channel the best of
      // a set (selector bits per channel with K >= 3).
      const bool many = c.t.size() >= 3;
      auto best_of = [&](std::initializer_list<Pred> ps, int coder) {
        double best = 1e300;
        for (Pred p : ps)
          best =
              std::min(best, coder == 1   ? rice_best_bits(runs[i][p], 4)
                             : coder == 2 ? parametric_bits(runs[i][p], laplace_bits)
                             : coder == 3 ? std::min({fixed_width_bits(runs[i][p], rs),
                                                      grouped_width_bits(runs[i][p], rs, 4, 2),
                                                      grouped_escape_bits(runs[i][p], rs, 4, 2)}) +
                                                1
                                          : fixed_width_bits(runs[i][p], rs));
        const double sel = many ? std::ceil(std::log2(double(ps.size()))) : 0;
        return best + sel - (many ? 1 : 0);  // today's o2 bit is in "other"; count only the extra
      };
      for (int coder = 0; coder < 3; ++coder) {
        const std::string name = coder == 1   ? " rice"
                                 : coder == 2 ? " parametric laplace"
                                              : " fixed_width";
        bits["pred {1,2,2s,3}" + name] += best_of({kP1, kP2, kP2s, kP3}, coder);
        if (coder == 2) {
          bits
              ["pred {1,2,2s,3} fixed_width per group of 4 keys (2-bit widths), or today's per "
               "channel"] += best_of({kP1, kP2, kP2s, kP3}, 3);
          bits
              ["pred {1,2,3} fixed_width per group of 4 keys (2-bit widths), or today's per "
               "channel"] += best_of({kP1, kP2, kP3}, 3);
          // Per channel the cheaper of fixed-width fields and Rice codes (1 bit says which).
          bits["pred {1,2,2s,3} fixed_width or rice per channel"] +=
              std::min(best_of({kP1, kP2, kP2s, kP3}, 0), best_of({kP1, kP2, kP2s, kP3}, 1)) + 1;
          bits["pred {1,2} fixed_width or rice per channel"] +=
              std::min(best_of({kP1, kP2}, 0), best_of({kP1, kP2}, 1)) + 1;
          continue;
        }
        bits["pred order1 only" + name] += best_of({kP1}, coder);
        bits["pred {1,2} (today's choice)" + name] += best_of({kP1, kP2}, coder);
        bits["pred {0,1,2}" + name] += best_of({kP0, kP1, kP2}, coder);
        bits["pred {1,2,2s}" + name] += best_of({kP1, kP2, kP2s}, coder);
        bits["pred {1,2s}" + name] += best_of({kP1, kP2s}, coder);
        bits["pred {0,1,2,3}" + name] += best_of({kP0, kP1, kP2, kP3}, coder);
      }
      // Cross-component: component j predicted from the residuals of the components before it
      // in the same key, r_j - round(sum a_jm r_m / den). Two variants: from j-1 only with a in
      // {0, +-1/2, +-1} (3 bits per coefficient), and from every earlier component with a in
      // quarters -1..1 (4 bits per coefficient, 3 coefficients).
      for (int variant = 0; variant < 2; ++variant) {
        const std::vector<int> grid = variant == 0
                                          ? std::vector<int>{0, 1, -1, 2, -2}
                                          : std::vector<int>{0, 1, -1, 2, -2, 3, -3, 4, -4};
        const std::int64_t den = variant == 0 ? 2 : 4;
        const double coef_bits = variant == 0 ? 6 : 12;
        const std::size_t K1 = today_r[i][0].size();
        Runs z;
        for (auto x : today_r[i][0]) z[0].push_back(zig(x));
        auto rice_cost = [&](const std::vector<std::uint64_t>& v) {
          double cost = 1e300;
          for (int kk = 0; kk < 16; ++kk) cost = std::min(cost, rice_bits(v, kk));
          return cost;
        };
        for (std::size_t j = 1; j < 3; ++j) {
          double best = 1e300;
          std::vector<std::uint64_t> bestv;
          const bool two = variant == 1 && j == 2;
          for (int a0 : grid)
            for (int a1 : two ? grid : std::vector<int>{0}) {
              std::vector<std::uint64_t> v(K1);
              for (std::size_t k = 0; k < K1; ++k) {
                const std::int64_t pr =
                    two ? a0 * today_r[i][0][k] + a1 * today_r[i][1][k] : a0 * today_r[i][j - 1][k];
                v[k] = zig(today_r[i][j][k] - round_div(pr, den));
              }
              const double cost = rice_cost(v);
              if (cost < best) best = cost, bestv = std::move(v);
            }
          z[j] = bestv;
        }
        const std::string name = variant == 0 ? "cross_component" : "cross_component (all earlier)";
        bits[name + " rice"] += rice_best_bits(z, 4) + coef_bits;
        bits[name + " fixed_width"] += fixed_width_bits(z, rs) + coef_bits;
        bits[name + " parametric laplace"] += parametric_bits(z, laplace_bits) + coef_bits;
      }
      // Parent: the residual minus the parent's residual at the same frame (0 where the parent
      // has no key there), scaled by the ratio of steps; per channel on/off (1 bit).
      if (parent_chan[i] >= 0) {
        const Chan& pc = b.chans[std::size_t(parent_chan[i])];
        const double ratio = std::ldexp(1.0, 0) * std::pow(2.0, (pc.q - c.q) / 4.0);
        Runs z;
        for (std::size_t k = 1; k < c.t.size(); ++k) {
          const auto it = std::find(pc.t.begin(), pc.t.end(), c.t[k]);
          for (std::size_t j = 0; j < 3; ++j) {
            std::int64_t pr = 0;
            if (it != pc.t.end() && it != pc.t.begin() && pc.t.size() >= 2) {
              const std::size_t pk = std::size_t(it - pc.t.begin());
              pr = std::llround(double(today_r[std::size_t(parent_chan[i])][j][pk - 1]) * ratio);
            }
            z[j].push_back(zig(today_r[i][j][k - 1] - pr));
          }
        }
        bits["parent rice"] += std::min(rice_best_bits(z, 4), rice_best_bits(today, 4)) + 1;
        bits["parent fixed_width"] +=
            std::min(fixed_width_bits(z, rs), fixed_width_bits(today, rs)) + 1;
      } else {
        bits["parent rice"] += rice_best_bits(today, 4);
        bits["parent fixed_width"] += fixed_width_bits(today, rs);
      }
    }
    const TableCost ts = table_bits(tab_set), tc = table_bits(tab_comp), th = table_bits(tab_chan);
    bits["table per block and set: huffman"] = ts.huffman + tab_extra;
    bits["table per block and set: entropy (tANS/rANS bound)"] = ts.entropy + tab_extra;
    bits["table per block, set and component: huffman"] = tc.huffman + tab_extra;
    bits["table per block, set and component: entropy (tANS/rANS bound)"] = tc.entropy + tab_extra;
    bits["table per block and channel component: entropy"] = th.entropy + tab_extra;
    per_block.push_back({other, std::move(bits)});
    frozen_other += other;
  }
  for (const auto& [other, bits] : per_block)
    for (const auto& [name, v] : bits) alt[name] = 0;
  for (const auto& [other, bits] : per_block)
    for (auto& [name, total] : alt) {
      const auto it = bits.find(name);
      total += std::ceil((other + (it == bits.end() ? 0.0 : it->second)) / 8);
    }
  // Frozen tables: the entropy of tokens under the stream's own distribution per width class
  // (an optimistic bound: a format's frozen table would be trained on other clips).
  {
    double ent = 0;
    for (const auto& [ctx, counts] : frozen_counts) {
      double n = 0;
      for (double x : counts) n += x;
      for (double x : counts)
        if (x > 0) ent += -x * std::log2(x / n);
    }
    alt["frozen tables by width class: entropy (bound, no per-block table)"] =
        (frozen_other + ent + frozen_extra + frozen_param) / 8 + double(blocks.size()) * 0.5;
  }
  // P-blocks: every block but one in `period` (the independent ones, coded as today) coded
  // against the block before it; one more bit per block says which kind it is.
  {
    const double block_s = double(def->frames_per_block) / def->rate.fps();
    std::vector<PParts> parts(blocks.size());
    for (std::size_t b = 1; b < blocks.size(); ++b)
      if (blocks[b].chans.size() == blocks[b - 1].chans.size())
        parts[b] = p_parts(blocks[b - 1], blocks[b]);
    for (const PVariant& v : kPVariants)
      for (int every : {1, 2, 5, 10, 0}) {
        const std::size_t period =
            every ? std::max<std::size_t>(1, std::size_t(std::lround(every / block_s))) : 0;
        double total = 0;
        for (std::size_t b = 0; b < blocks.size(); ++b) {
          const bool pb = b > 0 && (period == 0 || b % period != 0) &&
                          blocks[b].chans.size() == blocks[b - 1].chans.size();
          const double save = pb ? std::max(0.0, p_saving(parts[b], v)) : 0.0;
          total += std::ceil((double(blocks[b].bits) + 1 - save) / 8);
        }
        alt[std::string("P-blocks: ") + v.name +
            (every ? ", independent every " + std::to_string(every) + " s"
                   : ", none independent but the first")] = total;
      }
    // The parts summed over the stream (every block after the first a P-block).
    PParts sum{};
    for (std::size_t b = 1; b < blocks.size(); ++b)
      for (std::size_t k = 0; k < kPPartCount; ++k) sum[k] += parts[b][k];
    static const char* names[kPPartCount] = {
        "first_today",      "first_last_width", "first_last_rice", "first_slope_width",
        "first_slope_rice", "step_today",       "step_p",          "count_today",
        "count_p",          "frames_today",     "frames_p",        "widths_today",
        "widths_p",         "residuals_today",  "residuals_slope"};
    for (std::size_t k = 0; k < kPPartCount; ++k) p_part_bits[names[k]] = sum[k];
  }
  const double file = double(s.size());
  Speed sp;
  if (g_speed) {
    std::vector<SpeedBlock> sb;
    for (const Block& b : blocks) sb.push_back(speed_block(b));
    sp = decode_speed(sb, frames);
  }
  std::printf(
      "{\"stream\": \"%s\", \"seconds\": %.3f, \"blocks\": %zu, \"bad_blocks\": %zu, "
      "\"file_bytes\": %.0f, \"definition_bytes\": %zu, \"segment_bytes\": %.0f, "
      "\"whole_Bps\": %.1f, \"key_fraction\": %.3f, \"residuals\": %.0f, "
      "\"bits_per_key\": %.2f, \"residuals_per_pose\": %.1f,\n \"fields_bits\": {",
      path.c_str(), seconds, blocks.size(), bad, file, def_bytes, seg_bytes, file / seconds,
      keys / channel_frames, residual_count, (8 * seg_bytes) / std::max(1.0, keys),
      residual_count / double(frames));
  for (int f = 0; f < kFieldCount; ++f)
    std::printf("%s\"%s\": %.0f", f ? ", " : "", kFieldNames[f], fields[std::size_t(f)]);
  std::printf("},\n \"p_block_parts_bits\": {");
  {
    bool f1 = true;
    for (const auto& [name, v] : p_part_bits)
      std::printf("%s\"%s\": %.0f", f1 ? "" : ", ", name.c_str(), v), f1 = false;
  }
  std::printf(
      "},\n \"residual_decode_ns_per_pose\": {\"fixed_width\": %.1f, \"rice\": %.1f, "
      "\"rice_three_strings\": %.1f, \"fixed_width_groups_of_4\": %.1f},\n \"alternatives\": {",
      sp.fixed, sp.rice, sp.rice3, sp.grouped);
  bool first = true;
  for (const auto& [name, bytes] : alt) {
    const double whole = file - seg_bytes + bytes;
    std::printf("%s\n  \"%s\": {\"whole_Bps\": %.1f, \"x_today\": %.4f}", first ? "" : ",",
                name.c_str(), whole / seconds, whole / file);
    first = false;
  }
  std::printf("}}\n");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> parents;
  std::vector<std::string> streams;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "Usage: hanim_keyed_bits [--speed] [--bvh CLIP.bvh] STREAM.hms...\n"
          "Parses the version 4 keyed segments of each stream (FORMAT.md 6.2.7) and prints, as\n"
          "JSON, the bits per field and the whole-stream bytes per second the same keys would\n"
          "take under other residual coders and predictors, and with blocks coded against\n"
          "the previous block's decoded end (\"P-blocks\", a cost model; issue 17 items 3, 4).\n"
          "  --bvh CLIP.bvh  the source clip, for the parent-joint predictor\n"
          "  --speed         also time decoding the residual fields alone, fixed-width against\n"
          "                  Rice codes (ns per pose of thread CPU time, the fastest of 9 runs of "
          ">= 50 ms)\n");
      return 0;
    }
    if (a == "--speed") {
      g_speed = true;
    } else if (a == "--bvh" && i + 1 < argc) {
      parents = bvh_parents(argv[++i]);
    } else {
      streams.push_back(a);
    }
  }
  if (streams.empty()) {
    std::fprintf(stderr, "hanim_keyed_bits: no stream (see --help)\n");
    return 2;
  }
  bool ok = true;
  for (const auto& s : streams) ok = run(s, parents) && ok;
  return ok ? 0 : 1;
}
