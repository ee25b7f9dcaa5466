#include "keyed.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "hanim/codec/rotation.hpp"

namespace hanim::codec::detail {

void KeyedScratch::reserve(std::size_t frames) {
  keys.resize(frames + 8);  // the decoder stores key frames eight at a time
  values.resize(4 * (frames + 3));
  ints.resize(3 * (frames + 4));
  dropped.resize(frames);
}

namespace {

// 2^(q/4 - 40): a quarter octave times a power of two, exact (what std::ldexp gives: every step
// is a normal double), built at compile time, so a lookup has no initialisation guard to test.
constexpr std::array<double, 256> make_steps() {
  constexpr double kQuarterOctaves[4] = {1.0, 1.189207115002721, 1.4142135623730951,
                                         1.681792830507429};
  std::array<double, 256> s{};
  for (int i = 0; i < 256; ++i) {
    double p = 1.0;
    for (int e = (i >> 2) - 40; e < 0; ++e) p *= 0.5;
    for (int e = (i >> 2) - 40; e > 0; --e) p *= 2.0;
    s[std::size_t(i)] = kQuarterOctaves[i & 3] * p;
  }
  return s;
}
constexpr auto kSteps = make_steps();
static_assert(kSteps[160] == 1.0 && kSteps[3] == 1.681792830507429 / 1099511627776.0);

}  // namespace

double keyed_step(int q) {
  return kSteps[std::size_t(q & 255)];
}

namespace {

// Field widths (FORMAT.md 6.2.2; version 4's, 6.2.7: kFirstCutBits, kResidualBaseBits,
// kResidualSpreadBits).
constexpr int kStepBaseBits = 8, kStepWidthBits = 4, kCountWidthBits = 4, kGapWidthBits = 4,
              kWidthBits = 5, kFirstCutBits = 3, kResidualBaseBits = 5, kResidualSpreadBits = 3;
constexpr int kMaxFirstCut = (1 << kFirstCutBits) - 1;
// Rotation steps the decoder accepts: key 0's components then need 1..28 bits. The encoder
// stays within 52..159 (steps of 2^-27 .. 0.84 radian), where key 0 always fits its width.
constexpr int kMinRotationStep = 52, kMaxRotationStep = 163;
constexpr int kMinEncoderRotationStep = 52, kMaxEncoderRotationStep = 159;
constexpr std::int64_t kMaxInt = std::int64_t(1) << 30;  // |key integer| limit
// Vectors: the encoder keeps |value| / step below this, so residuals fit 31-bit fields.
constexpr double kMaxQuantised = double(1 << 28);
constexpr int kMaxWidth = 31;  // residual and vector key 0 fields

int first_width(int q) {
  return 41 - q / 4;  // |component| <= 0.7072 / step < 2^(40 - floor(q/4))
}

std::uint64_t zigzag(std::int64_t v) {
  return (std::uint64_t(v) << 1) ^ std::uint64_t(v >> 63);
}
std::int64_t unzigzag(std::uint64_t u) {
  return std::int64_t(u >> 1) ^ -std::int64_t(u & 1);
}
int width_of(std::uint64_t v) {
  return int(std::bit_width(v));
}
std::uint64_t low_bits(int n) {
  return (std::uint64_t(1) << n) - 1;  // n <= 56
}

// Prediction of key k's integers (n: 3 per key): the previous key (order 1), or the line
// through the two before it in key order, 2 n[k-1] - n[k-2] (order 2, k >= 2). Key spacing is
// ignored on purpose: a gap-aware extrapolation needs a multiply and a rounding shift in the
// loop-carried chain of the decoder, which made it the slowest part of a block.
inline void predict(const std::int64_t* n, std::size_t k, bool order2, std::int64_t* pred) {
  const std::int64_t* a = n + 3 * (k - 1);
  if (order2 && k >= 2) {
    for (int c = 0; c < 3; ++c) pred[c] = 2 * a[c] - a[c - 3];
  } else {
    for (int c = 0; c < 3; ++c) pred[c] = a[c];
  }
}

// ---- Bits: LSB first within each byte, fields least significant bit first.

class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void put(std::uint64_t v, int bits) {
    acc_ |= (v & low_bits(bits)) << fill_;
    fill_ += bits;
    while (fill_ >= 8) {
      out_.push_back(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  void finish() {
    if (fill_ > 0) out_.push_back(static_cast<std::uint8_t>(acc_));
    acc_ = 0, fill_ = 0;
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint64_t acc_ = 0;
  int fill_ = 0;
};

// Zero bytes after the segment's copy (KeyedScratch::bytes): an 8-byte load at any byte up to
// the segment's end stays inside the buffer.
constexpr std::size_t kReadPad = 16;

// Reads the padded copy of a segment. A field that runs past the segment's end reads the
// padding's zeros (the caller then checks the position against bits()); a position further out,
// only reached in a damaged segment that the caller refuses, is clamped into the buffer, so no
// read tests a bound with a branch.
class BitReader {
 public:
  BitReader(const std::uint8_t* padded, std::size_t size)
      : p_(padded), size_(size), last_(size + kReadPad - 8) {}
  // At least 57 bits from bit `pos`.
  std::uint64_t peek(std::size_t pos) const { return load(std::min(pos >> 3, last_)) >> (pos & 7); }
  // peek() for a `pos` at most 8 bytes past the segment's end (no clamp needed).
  std::uint64_t peek_inside(std::size_t pos) const { return load(pos >> 3) >> (pos & 7); }
  std::uint64_t get(int bits) {
    const std::uint64_t v = peek(pos_) & low_bits(bits);
    pos_ += std::size_t(bits);
    return v;
  }
  std::size_t pos() const { return pos_; }
  void skip(std::size_t bits) { pos_ += bits; }
  std::size_t bits() const { return 8 * size_; }

 private:
  std::uint64_t load(std::size_t b) const {
    std::uint64_t v = 0;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(&v, p_ + b, 8);  // one load at any optimisation level
    } else {
      for (int i = 0; i < 8; ++i) v |= std::uint64_t(p_[b + std::size_t(i)]) << (8 * i);
    }
    return v;
  }
  const std::uint8_t* p_;
  std::size_t size_;
  std::size_t last_;  // the last byte an 8-byte load may start at
  std::size_t pos_ = 0;
};

// A channel header's consecutive fields, at most 57 bits from where the run starts, read from one
// load: each take() a shift and a mask instead of a load, a clamp and a shift per field. The
// reader advances past each field as get() would, so the two mix freely.
class FieldRun {
 public:
  explicit FieldRun(BitReader& br) : br_(br), start_(br.pos()), v_(br.peek(br.pos())) {}
  std::uint64_t take(int bits) {
    const std::uint64_t v = (v_ >> (br_.pos() - start_)) & low_bits(bits);
    br_.skip(std::size_t(bits));
    return v;
  }

 private:
  BitReader& br_;
  std::size_t start_;
  std::uint64_t v_;
};

// ---- Quaternions (x, y, z, w): Q4 and mul in keyed.hpp, shared with version 1's decoder.

// Where the three coded components of a smallest-three quaternion go when component i is
// dropped (x, y, z, w order).
constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

// Smallest three: component i rebuilt as the positive square root, the others integers times
// the step; divided by its length (which is 1 unless the three alone exceed it).
inline Q4 smallest_three(int i, const std::int64_t* a, double s) {
  double c[4];
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    c[kOthers[i][k]] = double(a[k]) * s;
    sum += c[kOthers[i][k]] * c[kOthers[i][k]];
  }
  c[i] = std::sqrt(std::max(0.0, 1.0 - sum));
  const double inv = sum > 1.0 ? 1.0 / std::sqrt(sum) : 1.0;
  return {c[0] * inv, c[1] * inv, c[2] * inv, c[3] * inv};
}

// Consecutive keys in one hemisphere, so the curve between them takes the short way.
template <class T>
void continuous_keys(T* y, std::size_t K) {
  for (std::size_t k = 1; k < K; ++k) {
    T* q = y + 4 * k;
    const T* p = q - 4;
    if (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3] < 0)
      for (int c = 0; c < 4; ++c) q[c] = -q[c];
  }
}

// Catmull-Rom slopes (per frame) of 4 components at the K keys (values 4 apart).
template <class T>
void hermite_slopes(const std::uint16_t* t, const T* y, std::size_t K, T* m) {
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == K ? K - 1 : k + 1;
    const T inv = b > a ? T(1) / T(int(t[b]) - int(t[a])) : T(0);
    for (int c = 0; c < 4; ++c) m[4 * k + c] = (y[4 * b + c] - y[4 * a + c]) * inv;
  }
}

// ---- Encoder side.

// How a channel's residuals are packed: a width per component and, when that is cheaper, the
// largest values moved out as exceptions (the component's all-ones code stands for "the next
// exception"), so one outlier does not widen every field of the block.
struct Residuals {
  int width[3] = {0, 0, 0};
  bool exceptions = false;
  int exception_width = 0;
  std::size_t bits = 0;  // the residual fields and their width fields
  bool fit = true;
};

std::uint64_t ones(int w) {
  return low_bits(w);
}
// An escaped value: under exceptions, a code of all ones (w >= 1) is the escape.
bool escaped(std::uint64_t z, int w, bool exceptions) {
  return exceptions && w > 0 && z >= ones(w);
}

Residuals plan_residuals(const KeyedCoded& cd, std::vector<std::uint64_t>& z) {
  Residuals r;
  const std::size_t K = cd.keys.size();
  if (K < 2) return r;
  const std::size_t n = K - 1;
  z.resize(3 * n);
  // Per component: how many codes have each bit width, and how many of those are all ones (an
  // all-ones code of width w is escaped when the field is w bits wide), so every candidate
  // width's exact cost needs no further pass over the values.
  std::size_t hist[3][kMaxWidth + 2] = {}, all_ones[3][kMaxWidth + 2] = {};
  std::int64_t pred[3];
  int max_width[3] = {0, 0, 0};
  for (std::size_t k = 1; k < K; ++k) {
    predict(cd.ints.data(), k, cd.order2, pred);
    for (int c = 0; c < 3; ++c) {
      const std::uint64_t v = zigzag(cd.ints[3 * k + c] - pred[c]);
      z[3 * (k - 1) + std::size_t(c)] = v;
      const int w = width_of(v);
      max_width[c] = std::max(max_width[c], w);
      if (w > kMaxWidth) continue;
      ++hist[c][w];
      if (w > 0 && v == ones(w)) ++all_ones[c][w];
    }
  }
  for (int c = 0; c < 3; ++c) r.fit &= max_width[c] <= kMaxWidth;
  if (!r.fit) return r;
  // Plain: every field as wide as its largest value.
  std::size_t plain = 1 + 3 * kWidthBits;
  for (int c = 0; c < 3; ++c) plain += n * std::size_t(max_width[c]);
  for (int c = 0; c < 3; ++c) r.width[c] = max_width[c];
  r.bits = plain;
  // With exceptions, exactly: an escaped value of component c is at least as wide as
  // max_width[c] bits (the widest values are escaped first), so the exception width E is one of
  // the max_width[c], and a component may use escapes only when its max_width[c] <= E. For each
  // such E, each component takes the width with the fewest field and exception bits.
  for (int e = 1; e <= kMaxWidth; ++e) {
    if (e != max_width[0] && e != max_width[1] && e != max_width[2]) continue;
    std::size_t with = 1 + kWidthBits + 3 * kWidthBits;
    int width[3];
    bool used = false;
    for (int c = 0; c < 3; ++c) {
      // No escapes: max_width, or one more when some value is all ones at that width.
      int w_plain = max_width[c];
      if (w_plain > 0 && all_ones[c][w_plain] > 0) ++w_plain;
      constexpr std::size_t kNever = std::numeric_limits<std::size_t>::max() / 4;
      std::size_t best = w_plain > kMaxWidth ? kNever : n * std::size_t(w_plain);  // too wide
      width[c] = w_plain;
      if (max_width[c] <= e) {
        std::size_t wider = 0;  // values wider than w
        for (int b = max_width[c]; b >= 1; --b) {
          // Width w = b: escaped are the values wider than b and the all-ones ones of width b.
          const std::size_t escapes = wider + all_ones[c][b];
          const std::size_t bits = n * std::size_t(b) + escapes * std::size_t(e);
          if (bits < best) best = bits, width[c] = b;
          wider += hist[c][b];
        }
      }
      if (width[c] < w_plain) used = true;
      with += best;
    }
    if (used && with < r.bits) {  // never a field wider than kMaxWidth: r.bits <= plain
      r.exceptions = true;
      r.exception_width = e;
      for (int c = 0; c < 3; ++c) r.width[c] = width[c];
      r.bits = with;
    }
  }
  return r;
}

int gap_width(const KeyedCoded& cd) {
  int g = 0;
  for (std::size_t k = 1; k + 1 < cd.keys.size(); ++k)
    g = std::max(g, width_of(std::uint64_t(cd.keys[k] - cd.keys[k - 1] - 1)));
  return g;
}

// Version 4: bits the three first-key fields of a rotation drop below first_width (all three
// as wide as the widest needs), and the cost of the key frames (a gap list or a bitmap).
int first_cut(const KeyedCoded& cd) {
  int m = 0;
  for (int c = 0; c < 3; ++c) m = std::max(m, width_of(zigzag(cd.first[c])));
  return std::clamp(first_width(cd.step) - m, 0, kMaxFirstCut);
}
std::size_t gap_list_bits(const KeyedCoded& cd) {
  return kGapWidthBits + (cd.keys.size() - 2) * std::size_t(gap_width(cd));
}
bool key_bitmap(const KeyedCoded& cd, std::size_t frames) {
  return frames - 2 < gap_list_bits(cd);
}

bool all_w(const KeyedCoded& cd) {
  for (std::size_t k = 1; k < cd.keys.size(); ++k)
    if (cd.dropped[k] != 3) return false;
  return true;
}

// The record's bits; under version 4 (`v4`) its residual widths are counted as 3 bits each (their
// offsets from the block's base take about that).
std::size_t channel_bits(const KeyedCoded& cd, bool rotation, int count_bits, int step_bits,
                         const Residuals& r, bool v4, std::size_t frames) {
  const std::size_t K = cd.keys.size();
  std::size_t bits = std::size_t(step_bits + count_bits);
  if (K >= 3) bits += v4 ? 2 + std::min(gap_list_bits(cd), frames - 2) : gap_list_bits(cd) + 1;
  if (rotation) {
    bits += 2 + 3 * std::size_t(first_width(cd.step));
    if (v4) bits += kFirstCutBits - 3 * std::size_t(first_cut(cd));
  } else {
    bits += 3 * kWidthBits;
    for (int c = 0; c < 3; ++c) bits += std::size_t(width_of(zigzag(cd.first[c])));
  }
  if (K >= 2) {
    if (rotation) bits += 1 + (all_w(cd) ? 0 : 2 * (K - 1));
    bits += r.bits - (v4 ? 3 * (kWidthBits - 3) : 0);
  }
  return bits;
}

class ChannelEncoder {
 public:
  ChannelEncoder(bool rotation, std::size_t frames, std::size_t real, bool v4)
      : rotation_(rotation), v4_(v4), frames_(frames), real_(real) {
    orig_.resize(4 * frames);
    dec_.resize(4 * frames);
    ints_.resize(3 * frames);
    dropped_.assign(frames, 3);
    err_.resize(frames);
    trial_err_.resize(frames);
    y_.resize(4 * frames);
    m_.resize(4 * frames);
    count_bits_ = width_of(frames - 1);
  }

  void load(const float* frames, std::size_t vpf, std::size_t offset) {
    max_abs_ = 0;
    for (std::size_t f = 0; f < frames_; ++f) {
      const float* v = frames + f * vpf + offset;
      double* o = orig_.data() + 4 * f;
      if (rotation_) {
        const Quaternion q = to_quaternion({v[0], v[1], v[2], v[3]});
        const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        double c[4] = {q.x / n, q.y / n, q.z / n, q.w / n};
        if (f > 0) {  // one hemisphere along the block
          const double* p = o - 4;
          if (c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + c[3] * p[3] < 0)
            for (double& x : c) x = -x;
        }
        std::copy(c, c + 4, o);
      } else {
        for (int c = 0; c < 3; ++c) {
          o[c] = v[c];
          max_abs_ = std::max(max_abs_, std::fabs(o[c]));
        }
        o[3] = 0;
      }
    }
  }

  // The cheapest coding within `tol` by the bit count of its record.
  KeyedCoded best(double tol) {
    static constexpr double kRotationSteps[] = {0.12, 0.2, 0.3, 0.45};
    static constexpr double kVectorSteps[] = {0.25, 0.45, 0.7, 1.0};
    const double* mult = rotation_ ? kRotationSteps : kVectorSteps;
    KeyedCoded best;
    std::size_t best_bits = std::numeric_limits<std::size_t>::max();
    for (int i = 0; i < 4; ++i) {
      KeyedCoded cd;
      if (!try_step(tol, tol * mult[i], cd)) continue;
      for (int order = 0; order < (cd.keys.size() >= 3 ? 2 : 1); ++order) {
        cd.order2 = order == 1;
        const Residuals r = plan_residuals(cd, z_);
        if (!r.fit) continue;
        const std::size_t bits = channel_bits(cd, rotation_, count_bits_, 4, r, v4_, frames_);
        if (bits < best_bits) best_bits = bits, best = cd;
      }
    }
    if (best_bits == std::numeric_limits<std::size_t>::max()) {
      // No step met the bound (a tolerance near float precision): every frame a key at the
      // finest step tried, order 1 (whose residuals always fit).
      try_step(0.0, tol * mult[0], best);
      best.order2 = false;
    }
    return best;
  }

 private:
  int step_index(double target) const {
    int q = target > 0 ? int(std::floor(4.0 * (std::log2(target) + 40.0))) : 0;
    if (rotation_) return std::clamp(q, kMinEncoderRotationStep, kMaxEncoderRotationStep);
    q = std::clamp(q, 0, 255);
    while (q < 255 && max_abs_ / keyed_step(q) > kMaxQuantised) ++q;
    return q;
  }

  double error2(std::size_t f, const double* v) const {
    const double* o = orig_.data() + 4 * f;
    if (rotation_) {
      const double n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
      const double d = std::fabs(o[0] * v[0] + o[1] * v[1] + o[2] * v[2] + o[3] * v[3]) /
                       std::sqrt(std::max(n2, 1e-300));
      const double a = 2.0 * std::acos(std::min(1.0, d));
      return a * a;
    }
    const double dx = v[0] - o[0], dy = v[1] - o[1], dz = v[2] - o[2];
    return dx * dx + dy * dy + dz * dz;
  }

  // Values (in one hemisphere) and slopes of the curve through `keys`.
  void build_curve(const std::vector<std::uint16_t>& keys) {
    const std::size_t K = keys.size();
    for (std::size_t k = 0; k < K; ++k)
      std::copy(dec_.begin() + 4 * keys[k], dec_.begin() + 4 * keys[k] + 4, y_.begin() + 4 * k);
    if (rotation_) continuous_keys(y_.data(), K);
    hermite_slopes(keys.data(), y_.data(), K, m_.data());
  }

  // Squared errors of the real frames of segments k0..k1 (segment k: frames t_k .. t_{k+1}-1;
  // segment K-1: the last key alone) into err.
  void segment_errors(const std::vector<std::uint16_t>& keys, std::size_t k0, std::size_t k1,
                      double* err) const {
    const std::size_t K = keys.size();
    for (std::size_t k = k0; k <= k1 && k < K; ++k) {
      const std::size_t f0 = keys[k];
      if (f0 >= real_) break;
      if (k + 1 == K) {
        err[f0] = error2(f0, y_.data() + 4 * k);
        break;
      }
      const std::size_t f1 = keys[k + 1];
      const double h = double(f1 - f0), inv = 1.0 / h;
      double c1[4], c2[4], c3[4];
      const double* y0 = y_.data() + 4 * k;
      for (int c = 0; c < 4; ++c) {
        const double m0 = h * m_[4 * k + c], m1 = h * m_[4 * k + 4 + c];
        c1[c] = m0;
        c2[c] = 3.0 * (y0[4 + c] - y0[c]) - 2.0 * m0 - m1;
        c3[c] = 2.0 * (y0[c] - y0[4 + c]) + m0 + m1;
      }
      for (std::size_t f = f0; f < f1 && f < real_; ++f) {
        const double u = double(f - f0) * inv;
        double v[4];
        for (int c = 0; c < 4; ++c) v[c] = ((c3[c] * u + c2[c]) * u + c1[c]) * u + y0[c];
        err[f] = error2(f, v);
      }
    }
  }

  // Quantises every frame as a key candidate at the step index of `target`, then inserts keys
  // where the curve is worst until every real frame is within tol, then drops keys that later
  // ones made redundant. False when some frame cannot be within tol (its own quantisation is
  // off by more). tol = 0: every frame a key. Only the segments a key change touches are
  // re-measured (Catmull-Rom tangents reach one key further), so long blocks stay cheap.
  bool try_step(double tol, double target, KeyedCoded& cd) {
    cd.step = step_index(target);
    const double s = keyed_step(cd.step);
    if (rotation_) {
      const double* o0 = orig_.data();
      int i = 0;
      for (int c = 1; c < 4; ++c)
        if (std::fabs(o0[c]) > std::fabs(o0[i])) i = c;
      const double sign = o0[i] < 0 ? -1.0 : 1.0;
      cd.index = i;
      std::int64_t a[3];
      for (int k = 0; k < 3; ++k) a[k] = std::llround(sign * o0[kOthers[i][k]] / s);
      const Q4 first = smallest_three(i, a, s);
      const Q4 inv{-first.x, -first.y, -first.z, first.w};
      for (std::size_t f = 0; f < frames_; ++f) {
        const double* o = orig_.data() + 4 * f;
        std::int64_t* n = ints_.data() + 3 * f;
        double* d = dec_.data() + 4 * f;
        if (f == 0) {
          std::copy(a, a + 3, cd.first);
          n[0] = n[1] = n[2] = 0;
          d[0] = first.x, d[1] = first.y, d[2] = first.z, d[3] = first.w;
          continue;
        }
        const Q4 r = mul(inv, {o[0], o[1], o[2], o[3]});
        const double rc[4] = {r.x, r.y, r.z, r.w};
        int ri = 3;
        for (int c = 0; c < 3; ++c)
          if (std::fabs(rc[c]) > std::fabs(rc[ri])) ri = c;
        const double rs = rc[ri] < 0 ? -1.0 : 1.0;
        for (int k = 0; k < 3; ++k) n[k] = std::llround(rs * rc[kOthers[ri][k]] / s);
        dropped_[f] = static_cast<std::uint8_t>(ri);
        const Q4 q = mul(first, smallest_three(ri, n, s));
        d[0] = q.x, d[1] = q.y, d[2] = q.z, d[3] = q.w;
      }
    } else {
      for (std::size_t f = 0; f < frames_; ++f) {
        for (int c = 0; c < 3; ++c) {
          ints_[3 * f + c] = std::llround(orig_[4 * f + c] / s);
          dec_[4 * f + c] = double(ints_[3 * f + c]) * s;
        }
        dec_[4 * f + 3] = 0;
      }
    }
    const double tol2 = tol * tol;
    cd.keys.assign(1, 0);
    double worst = 0;
    for (std::size_t f = 0; f < real_; ++f) worst = std::max(worst, error2(f, dec_.data()));
    if (worst > tol2 && frames_ > 1) {
      if (tol == 0.0) {
        cd.keys.clear();
        for (std::size_t f = 0; f < frames_; ++f) cd.keys.push_back(static_cast<std::uint16_t>(f));
      } else {
        cd.keys.push_back(static_cast<std::uint16_t>(frames_ - 1));
        build_curve(cd.keys);
        std::fill(err_.begin(), err_.end(), 0.0);
        segment_errors(cd.keys, 0, 1, err_.data());
        for (;;) {
          std::size_t worst_f = 0;
          worst = 0;
          for (std::size_t f = 0; f < real_; ++f)
            if (err_[f] > worst) worst = err_[f], worst_f = f;
          if (worst <= tol2) break;
          const auto at = std::lower_bound(cd.keys.begin(), cd.keys.end(), worst_f);
          if (at != cd.keys.end() && *at == worst_f) return false;  // quantisation alone is off
          const std::size_t k = std::size_t(at - cd.keys.begin());
          cd.keys.insert(at, static_cast<std::uint16_t>(worst_f));
          build_curve(cd.keys);
          segment_errors(cd.keys, k >= 2 ? k - 2 : 0, k + 1, err_.data());
        }
        // Greedy insertion leaves keys that later ones made redundant: drop each interior key
        // whose removal keeps every frame within the bound.
        for (std::size_t k = 1; k + 1 < cd.keys.size();) {
          const std::uint16_t removed = cd.keys[k];
          const std::size_t lo = cd.keys[k >= 2 ? k - 2 : 0];
          const std::size_t hi = k + 2 < cd.keys.size() ? cd.keys[k + 2] : frames_;
          cd.keys.erase(cd.keys.begin() + std::ptrdiff_t(k));
          build_curve(cd.keys);
          segment_errors(cd.keys, k >= 2 ? k - 2 : 0, k, trial_err_.data());
          double w = 0;
          for (std::size_t f = lo; f < hi && f < real_; ++f) w = std::max(w, trial_err_[f]);
          if (w <= tol2) {
            std::copy(trial_err_.begin() + std::ptrdiff_t(lo),
                      trial_err_.begin() + std::ptrdiff_t(std::min(hi, real_)),
                      err_.begin() + std::ptrdiff_t(lo));
            continue;
          }
          cd.keys.insert(cd.keys.begin() + std::ptrdiff_t(k), removed);
          ++k;
        }
      }
    }
    if (!rotation_) std::copy(ints_.begin(), ints_.begin() + 3, cd.first);
    cd.ints.resize(3 * cd.keys.size());
    cd.dropped.assign(cd.keys.size(), 3);
    for (std::size_t k = 1; rotation_ && k < cd.keys.size(); ++k)
      cd.dropped[k] = dropped_[cd.keys[k]];
    for (std::size_t k = 0; k < cd.keys.size(); ++k)
      std::copy(ints_.begin() + 3 * cd.keys[k], ints_.begin() + 3 * cd.keys[k] + 3,
                cd.ints.begin() + 3 * k);
    return true;
  }

  bool rotation_, v4_;
  std::size_t frames_, real_;
  int count_bits_ = 0;
  double max_abs_ = 0;
  std::vector<double> orig_, dec_, err_, trial_err_, y_, m_;
  std::vector<std::int64_t> ints_;
  std::vector<std::uint8_t> dropped_;  // per frame: its relative key's dropped component
  std::vector<std::uint64_t> z_;       // zigzagged residuals of a candidate
};

// The segment's bits (FORMAT.md 6.2.2, 6.2.3; under `v4`, 6.2.7) for the channels' chosen
// codings.
void write_segment(std::span<const KeyedChannel> channels, std::span<const KeyedCoded> coded,
                   std::vector<std::uint8_t>& out, bool v4, std::size_t frames) {
  int lo[2] = {255, 255}, hi[2] = {0, 0};
  bool present[2] = {false, false};
  std::size_t max_count = 0;
  // Residual plans first: version 4 codes their widths from a base per set.
  std::vector<Residuals> plans(channels.size());
  std::vector<std::vector<std::uint64_t>> zs(channels.size());
  int rlo[2] = {kMaxWidth, kMaxWidth}, rhi[2] = {0, 0};
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const int set = channels[i].rotation ? 0 : 1;
    present[set] = true;
    lo[set] = std::min(lo[set], coded[i].step);
    hi[set] = std::max(hi[set], coded[i].step);
    max_count = std::max(max_count, coded[i].keys.size() - 1);
    if (coded[i].keys.size() < 2) continue;
    plans[i] = plan_residuals(coded[i], zs[i]);
    for (int c = 0; c < 3; ++c) {
      rlo[set] = std::min(rlo[set], plans[i].width[c]);
      rhi[set] = std::max(rhi[set], plans[i].width[c]);
    }
  }
  BitWriter w(out);
  int step_width[2] = {0, 0}, spread[2] = {0, 0};
  for (int set = 0; set < 2; ++set) {
    if (!present[set]) continue;
    step_width[set] = width_of(std::uint64_t(hi[set] - lo[set]));
    w.put(std::uint64_t(lo[set]), kStepBaseBits);
    w.put(std::uint64_t(step_width[set]), kStepWidthBits);
  }
  const int count_width = width_of(max_count);
  w.put(std::uint64_t(count_width), kCountWidthBits);
  if (v4) {
    for (int set = 0; set < 2; ++set) {
      if (!present[set]) continue;
      if (rhi[set] < rlo[set]) rlo[set] = rhi[set] = 0;  // no channel with residuals
      spread[set] = width_of(std::uint64_t(rhi[set] - rlo[set]));
      w.put(std::uint64_t(rlo[set]), kResidualBaseBits);
      w.put(std::uint64_t(spread[set]), kResidualSpreadBits);
    }
  }
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const bool rotation = channels[i].rotation;
    const int set = rotation ? 0 : 1;
    const KeyedCoded& cd = coded[i];
    const std::size_t K = cd.keys.size();
    w.put(std::uint64_t(cd.step - lo[set]), step_width[set]);
    w.put(K - 1, count_width);
    if (K >= 3) {
      const bool bitmap = v4 && key_bitmap(cd, frames);
      if (v4) w.put(bitmap ? 1 : 0, 1);
      if (bitmap) {
        std::size_t k = 1;
        for (std::size_t f = 1; f + 1 < frames; ++f) {
          const bool key = cd.keys[k] == f;
          w.put(key ? 1 : 0, 1);
          k += key;
        }
      } else {
        const int g = gap_width(cd);
        w.put(std::uint64_t(g), kGapWidthBits);
        for (std::size_t k = 1; k + 1 < K; ++k)
          w.put(std::uint64_t(cd.keys[k] - cd.keys[k - 1] - 1), g);
      }
      w.put(cd.order2 ? 1 : 0, 1);
    }
    if (rotation) {
      w.put(std::uint64_t(cd.index), 2);
      int fw = first_width(cd.step);
      if (v4) {
        const int cut = first_cut(cd);
        w.put(std::uint64_t(cut), kFirstCutBits);
        fw -= cut;
      }
      for (int c = 0; c < 3; ++c) w.put(zigzag(cd.first[c]), fw);
    } else {
      int fw[3];
      for (int c = 0; c < 3; ++c)
        w.put(std::uint64_t(fw[c] = width_of(zigzag(cd.first[c]))), kWidthBits);
      for (int c = 0; c < 3; ++c) w.put(zigzag(cd.first[c]), fw[c]);
    }
    if (K < 2) continue;
    if (rotation) {
      const bool plain = all_w(cd);
      w.put(plain ? 0 : 1, 1);
      if (!plain)
        for (std::size_t k = 1; k < K; ++k) w.put(cd.dropped[k], 2);
    }
    const Residuals& r = plans[i];
    const std::vector<std::uint64_t>& z = zs[i];
    for (int c = 0; c < 3; ++c) {
      if (v4)
        w.put(std::uint64_t(r.width[c] - rlo[set]), spread[set]);
      else
        w.put(std::uint64_t(r.width[c]), kWidthBits);
    }
    w.put(r.exceptions ? 1 : 0, 1);
    if (r.exceptions) w.put(std::uint64_t(r.exception_width), kWidthBits);
    for (std::size_t k = 0; k + 1 < K; ++k)
      for (int c = 0; c < 3; ++c) {
        const std::uint64_t v = z[3 * k + std::size_t(c)];
        w.put(escaped(v, r.width[c], r.exceptions) ? ones(r.width[c]) : v, r.width[c]);
      }
    for (std::size_t k = 0; k + 1 < K; ++k)
      for (int c = 0; c < 3; ++c) {
        const std::uint64_t v = z[3 * k + std::size_t(c)];
        if (escaped(v, r.width[c], r.exceptions)) w.put(v, r.exception_width);
      }
  }
  w.finish();
}

// ---- Decoder side: single precision, fixed-width fields, no allocation.

// Four floats (GCC and Clang vector extensions: SSE on x86-64, NEON on ARM): one quaternion.
typedef float F4 __attribute__((vector_size(16)));
typedef std::int32_t I4 __attribute__((vector_size(16)));
typedef std::uint16_t U16x8 __attribute__((vector_size(16)));  // eight key frames

inline F4 sqrt4(F4 x) {
#if defined(__SSE2__)
  return reinterpret_cast<F4>(_mm_sqrt_ps(reinterpret_cast<__m128>(x)));
#else
  for (int j = 0; j < 4; ++j) x[j] = std::sqrt(x[j]);
  return x;
#endif
}
inline F4 max4(F4 a, F4 b) {
#if defined(__SSE2__)
  return reinterpret_cast<F4>(_mm_max_ps(reinterpret_cast<__m128>(a), reinterpret_cast<__m128>(b)));
#else
  for (int j = 0; j < 4; ++j) a[j] = a[j] > b[j] ? a[j] : b[j];
  return a;
#endif
}

inline F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(float* p, F4 v) {
  std::memcpy(p, &v, sizeof v);
}
inline bool any4(I4 mask) {
#if defined(__SSE2__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(mask)) != 0;
#else
  return (mask[0] | mask[1] | mask[2] | mask[3]) != 0;
#endif
}
inline float dot4(F4 a, F4 b) {
  const F4 p = a * b;
  return (p[0] + p[1]) + (p[2] + p[3]);
}

// 1 / (frames between two keys), so no division per key.
constexpr std::array<float, 4096> make_inverse_frames() {
  std::array<float, 4096> r{};
  for (int i = 1; i < 4096; ++i) r[std::size_t(i)] = 1.0f / float(i);
  return r;
}
constexpr auto kInverseFrames = make_inverse_frames();

// Catmull-Rom slope (per frame) at key k of K.
inline F4 slope(const std::uint16_t* t, const float* y, std::size_t k, std::size_t K) {
  const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == K ? K - 1 : k + 1;
  return (load4(y + 4 * b) - load4(y + 4 * a)) * kInverseFrames[t[b] - t[a]];
}

// The Hermite curve through the K keys (y: 4 floats per key, unit quaternions for rotations) at
// frames 0..count-1, each frame's 4 components passed to emit(f, v). Key frames are the keys
// themselves; frames between keys (most blocks at fine tolerances have few: keys are dense) are
// interpolated and, for rotations (`normalise`), divided by their length; a quaternion that
// interpolates to (nearly) zero takes its segment's first key. Slopes are computed only for
// segments that have frames between their keys. Kc: the keys at frames below count (all but in
// a padded last block); run >= 1: keys 0..run-1 are at frames 0..run-1 (the caller knows it from
// the key frames' layout).
template <bool normalise, class Emit>
__attribute__((always_inline)) inline void hermite_frames(const std::uint16_t* t, const float* y,
                                                          std::size_t K, std::size_t Kc,
                                                          std::size_t run, std::size_t count,
                                                          Emit&& emit) {
  if (K == 1) {  // a constant channel: its value at every frame, four frames per loop test
    const F4 y0 = load4(y);
    std::size_t f = 0;
    for (; f + 4 <= count; f += 4)
      for (std::size_t j = 0; j < 4; ++j) emit(f + j, y0);
    for (; f < count; ++f) emit(f, y0);
    return;
  }
  // The loop over the segments that start below count (Kc) needs no test of count per key; f0 is
  // carried, not reloaded (most segments at fine tolerances are one frame long: a load and a
  // store).
  std::size_t segments = std::min(Kc, K - 1);
  // A padded block whose last frame below count is a key: that key's segment has nothing below
  // count to interpolate (and the keys after it may not have been computed): the key alone, last.
  const bool last_alone = Kc < K && std::size_t(t[Kc - 1]) + 1 == count;
  segments -= last_alone;
  // The leading run of keys on consecutive frames (most channels at fine tolerances are one run):
  // each key's value stored, four per loop test, without reading the key frames.
  std::size_t k = 0;
  const std::size_t r = std::min(run - 1, segments);
  for (; k + 4 <= r; k += 4)
    for (std::size_t j = 0; j < 4; ++j) emit(k + j, load4(y + 4 * (k + j)));
  for (; k < r; ++k) emit(k, load4(y + 4 * k));
  std::size_t f0 = t[k];
  for (; k < segments; ++k) {
    // Runs of one-frame segments (keys on consecutive frames): each key's value, stored. The key
    // frames strictly increase, so keys k..k+4 are consecutive exactly when t[k+4] = t[k] + 4:
    // four keys stored with one test.
    while (k + 4 <= segments && t[k + 4] == f0 + 4) {
      for (std::size_t j = 0; j < 4; ++j) emit(f0 + j, load4(y + 4 * (k + j)));
      k += 4, f0 += 4;
    }
    for (; k < segments && t[k + 1] == f0 + 1; ++k, ++f0) emit(f0, load4(y + 4 * k));
    if (k == segments) break;
    const std::size_t f1 = t[k + 1];
    const F4 y0 = load4(y + 4 * k);
    emit(f0, y0);
    {
      const float h = float(f1 - f0), inv = kInverseFrames[f1 - f0];
      const F4 y1 = load4(y + 4 * k + 4);
      const F4 m0 = slope(t, y, k, K) * h, m1 = slope(t, y, k + 1, K) * h;
      const F4 c1 = m0, c2 = 3.0f * (y1 - y0) - 2.0f * m0 - m1, c3 = 2.0f * (y0 - y1) + m0 + m1;
      const std::size_t end = std::min(f1, count);
      for (std::size_t f = f0 + 1; f < end; ++f) {
        const float u = float(f - f0) * inv;
        F4 v = ((c3 * u + c2) * u + c1) * u + y0;
        if constexpr (normalise) {
          const float n2 = dot4(v, v);
          v = n2 > 1e-18f ? v * (1.0f / std::sqrt(n2)) : y0;
        }
        emit(f, v);
      }
    }
    f0 = f1;
  }
  if (Kc == K) emit(std::size_t(t[K - 1]), load4(y + 4 * (K - 1)));
  if (last_alone) emit(std::size_t(t[Kc - 1]), load4(y + 4 * (Kc - 1)));
}

// The residual fields of keys 1..K-1 (FORMAT.md 6.2.3 step 4), starting at bit `pos` (the
// caller checked that they lie within the segment), into n[0][k], n[1][k], n[2][k] (one array
// per component, so four keys' components load as one vector; key 0's integers already there).
// Exceptions are read from `epos` on, which ends after the last one. False when an integer leaves
// +-2^30. Order 2 as n_k = n_{k-1} + d_k, d_k = d_{k-1} + r_k, d_0 = 0 (the same as 2 n_{k-1} -
// n_{k-2} + r_k, and as order 1 at k = 1); int64 cannot overflow (K <= 4096, |r| < 2^31), so the
// range is checked once at the end.
template <bool kOrder2, bool kExceptions, bool kChecked>
__attribute__((always_inline)) inline bool decode_residuals(const BitReader& br, std::size_t pos,
                                                            std::size_t K, const int w[3], int ew,
                                                            std::size_t& epos,
                                                            std::int32_t* const n[3]) {
  const std::size_t stride = std::size_t(w[0] + w[1] + w[2]);
  const std::uint64_t m0 = low_bits(w[0]), m1 = low_bits(w[1]), m2 = low_bits(w[2]);
  const int s1 = w[0], s2 = w[0] + w[1];
  const std::uint64_t em = low_bits(ew);
  // The escape code of each component: all ones, or none (a value no field holds) when the
  // field is 0 bits wide.
  const std::uint64_t x0 = m0 ? m0 : ~std::uint64_t(0), x1 = m1 ? m1 : ~std::uint64_t(0),
                      x2 = m2 ? m2 : ~std::uint64_t(0);
  std::int64_t p0 = n[0][0], p1 = n[1][0], p2 = n[2][0], d0 = 0, d1 = 0, d2 = 0;
  std::uint64_t worst = 0;  // largest n + 2^30, as unsigned
  // Inlined by force: two call sites, and a call per key costs more than the work.
  auto key = [&](std::size_t k, std::uint64_t z0, std::uint64_t z1, std::uint64_t z2)
      __attribute__((always_inline)) {
    if constexpr (kExceptions) {  // all ones: the next exception (rare: the block's outliers)
      if (z0 == x0) z0 = br.peek(epos) & em, epos += std::size_t(ew);
      if (z1 == x1) z1 = br.peek(epos) & em, epos += std::size_t(ew);
      if (z2 == x2) z2 = br.peek(epos) & em, epos += std::size_t(ew);
    }
    if constexpr (kOrder2) {
      d0 += unzigzag(z0), d1 += unzigzag(z1), d2 += unzigzag(z2);
      p0 += d0, p1 += d1, p2 += d2;
    } else {
      p0 += unzigzag(z0), p1 += unzigzag(z1), p2 += unzigzag(z2);
    }
    // The three first, then the running maximum: one compare in the chain carried from key to
    // key, not three.
    if constexpr (kChecked)
      worst = std::max(worst,
                       std::max(std::max(std::uint64_t(p0 + kMaxInt), std::uint64_t(p1 + kMaxInt)),
                                std::uint64_t(p2 + kMaxInt)));
    n[0][k] = std::int32_t(p0), n[1][k] = std::int32_t(p1), n[2][k] = std::int32_t(p2);
  };
  if (stride <= 57) {  // one load per key
    for (std::size_t k = 1; k < K; ++k, pos += stride) {
      const std::uint64_t v = br.peek_inside(pos);
      key(k, v & m0, (v >> s1) & m1, (v >> s2) & m2);
    }
  } else {
    for (std::size_t k = 1; k < K; ++k, pos += stride)
      key(k, br.peek_inside(pos) & m0, br.peek_inside(pos + std::size_t(s1)) & m1,
          br.peek_inside(pos + std::size_t(s2)) & m2);
  }
  return !kChecked || worst <= std::uint64_t(2 * kMaxInt);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HANIM_KEYED_LANES 1
// Four 64-bit lanes (AVX2 registers): a key's three components at once.
typedef std::uint64_t U64x4 __attribute__((vector_size(32)));
typedef std::int64_t I64x4 __attribute__((vector_size(32)));
typedef std::int32_t I32x8 __attribute__((vector_size(32)));

// decode_residuals<kOrder2, kExceptions, false>() for the AVX2 build, with a key's three
// components in the lanes of one vector (a variable shift per lane, vpsrlvq), for fields that one
// load holds (stride <= 57), two keys per load where both fit: the extraction, the unzigzag and
// the prediction are one vector operation each instead of three scalar ones. Integer arithmetic
// in the same 64 bits, so the same integers. Escapes are found with one scalar test per load:
// adding 1 at the lowest bit of every field carries out of a field exactly when that field or one
// below it is all ones; such keys (rare) take their exceptions in component order as the scalar
// loop does. A function of its own (not inlined into the decoder): its registers then hold the
// loop's constants instead of spilling them.
template <bool kOrder2, bool kExceptions>
__attribute__((target("avx2,bmi,bmi2"), noinline)) void decode_residuals_lanes(
    const BitReader& reader, std::size_t pos, std::size_t K, const int w[3], int ew,
    std::size_t& exception_pos, std::int32_t* const n[3]) {
  // Local copies, held in registers (the stores to n could alias the originals).
  const BitReader br = reader;
  std::size_t epos = exception_pos;
  const int at[3] = {0, w[0], w[0] + w[1]};
  const std::size_t stride = std::size_t(w[0] + w[1] + w[2]);
  const U64x4 shift = {0, std::uint64_t(at[1]), std::uint64_t(at[2]), 0};
  const U64x4 mask = {low_bits(w[0]), low_bits(w[1]), low_bits(w[2]), 0};
  std::uint64_t lows = 0, carries = 0;  // lowest bit of each field, bit just above each field
  std::uint64_t escape[3];
  for (int c = 0; c < 3; ++c) {
    escape[c] = w[c] > 0 ? low_bits(w[c]) : ~std::uint64_t(0);
    if (w[c] > 0) lows |= std::uint64_t(1) << at[c], carries |= std::uint64_t(1) << (at[c] + w[c]);
  }
  const std::uint64_t em = low_bits(ew);
  I64x4 p = {n[0][0], n[1][0], n[2][0], 0}, d = {};
  // One pointer for the three arrays (one increment per key, not three).
  const std::ptrdiff_t r1 = n[1] - n[0], r2 = n[2] - n[0];
  std::int32_t* o = n[0] + 1;
  // A key's escaped components replaced by the next exceptions, in component order. Where three
  // exceptions fit one load (ew <= 19), without a branch: the j-th escaped component (its rank
  // among the escaped ones) takes the field j ew bits after epos.
  const U64x4 escapes = {escape[0], escape[1], escape[2], ~std::uint64_t(0)};
  const I64x4 ewv = I64x4{} + std::int64_t(ew);
  const bool one_load = ew <= 19;
  auto patch = [&](U64x4 & z) __attribute__((always_inline)) {
    if (__builtin_expect(one_load, 1)) {
      const I64x4 hit = reinterpret_cast<I64x4>(z == escapes);  // -1 where escaped
      const I64x4 rank_bits = (__builtin_shufflevector(hit, I64x4{}, 4, 0, 0, 4) & ewv) +
                              (__builtin_shufflevector(hit, I64x4{}, 4, 4, 1, 4) & ewv);
      const U64x4 e = ((U64x4{} + br.peek(epos)) >> reinterpret_cast<U64x4>(rank_bits)) & em;
      z = (z & ~reinterpret_cast<U64x4>(hit)) | (e & reinterpret_cast<U64x4>(hit));
      epos += std::size_t(-(hit[0] + hit[1] + hit[2])) * std::size_t(ew);
      return;
    }
    std::uint64_t e[3] = {z[0], z[1], z[2]};
    for (int c = 0; c < 3; ++c)
      if (e[c] == escape[c]) e[c] = br.peek(epos) & em, epos += std::size_t(ew);
    z = U64x4{e[0], e[1], e[2], 0};
  };
  auto key = [&](const U64x4& z) __attribute__((always_inline)) {
    const I64x4 u = reinterpret_cast<I64x4>(z >> 1) ^ -reinterpret_cast<I64x4>(z & 1);
    if constexpr (kOrder2) {
      d += u;
      p += d;
    } else {
      p += u;
    }
    // The low halves of the lanes: the integers' 32 bits.
    const I32x8 low = reinterpret_cast<I32x8>(p);
    o[0] = low[0], o[r1] = low[2], o[r2] = low[4];
    ++o;
  };
  std::size_t k = 1;
  if (2 * stride <= 57) {  // two keys per load (most channels: fields of a few bits)
    const U64x4 shift_b = shift + stride;
    const std::uint64_t lows2 = lows | lows << stride, carries2 = carries | carries << stride;
    for (; k + 1 < K; k += 2, pos += 2 * stride) {
      const std::uint64_t v = br.peek_inside(pos);
      const U64x4 b = U64x4{} + v;
      U64x4 za = (b >> shift) & mask, zb = (b >> shift_b) & mask;
      if constexpr (kExceptions) {
        if (__builtin_expect((((v + lows2) ^ v ^ lows2) & carries2) != 0, 0)) {
          const std::uint64_t vb = v >> stride;  // then which of the two keys
          if ((((v + lows) ^ v ^ lows) & carries) != 0) patch(za);
          if ((((vb + lows) ^ vb ^ lows) & carries) != 0) patch(zb);
        }
      }
      key(za);
      key(zb);
    }
  }
  for (; k < K; ++k, pos += stride) {
    const std::uint64_t v = br.peek_inside(pos);
    U64x4 z = ((U64x4{} + v) >> shift) & mask;
    if constexpr (kExceptions) {
      if (__builtin_expect((((v + lows) ^ v ^ lows) & carries) != 0, 0)) patch(z);
    }
    key(z);
  }
  exception_pos = epos;
}
#endif

// decode_residuals() for the channel's order and escapes. The range check per key is left out
// when the field widths alone keep every integer within +-2^30: |r| <= 2^(W-1) for W-bit codes,
// so |n_k - n_0| <= k 2^(W-1) (order 1) or k (k + 1) / 2 2^(W-1) (order 2); with K <= 4096 and
// W <= 31 the bound fits 64 bits. Most channels' fields are a few bits wide: the check was a
// sixth of a key's work.
// kLanes: decode_residuals_lanes() where it applies (the AVX2 build). n0: the largest |n[c][0]|
// (the caller's: 0 for a rotation, whose key integers are relative to key 0).
template <bool kLanes>
__attribute__((always_inline)) inline bool decode_residuals_any(
    const BitReader& br, std::size_t K, const int w[3], int ew, std::size_t& epos,
    std::int32_t* const n[3], bool order2, bool exceptions, std::uint64_t n0) {
  const int wmax = std::max({w[0], w[1], w[2], exceptions ? ew : 0});
  const std::uint64_t half = wmax > 0 ? std::uint64_t(1) << (wmax - 1) : 0;
  const std::uint64_t steps = order2 ? std::uint64_t(K - 1) * K / 2 : std::uint64_t(K - 1);
  if (n0 + steps * half <= std::uint64_t(kMaxInt)) {
#ifdef HANIM_KEYED_LANES
    if (kLanes && w[0] + w[1] + w[2] <= 57) {
      if (order2)
        exceptions ? decode_residuals_lanes<true, true>(br, br.pos(), K, w, ew, epos, n)
                   : decode_residuals_lanes<true, false>(br, br.pos(), K, w, ew, epos, n);
      else
        exceptions ? decode_residuals_lanes<false, true>(br, br.pos(), K, w, ew, epos, n)
                   : decode_residuals_lanes<false, false>(br, br.pos(), K, w, ew, epos, n);
      return true;
    }
#endif
    return order2 ? (exceptions
                         ? decode_residuals<true, true, false>(br, br.pos(), K, w, ew, epos, n)
                         : decode_residuals<true, false, false>(br, br.pos(), K, w, ew, epos, n))
                  : (exceptions
                         ? decode_residuals<false, true, false>(br, br.pos(), K, w, ew, epos, n)
                         : decode_residuals<false, false, false>(br, br.pos(), K, w, ew, epos, n));
  }
  return order2
             ? (exceptions ? decode_residuals<true, true, true>(br, br.pos(), K, w, ew, epos, n)
                           : decode_residuals<true, false, true>(br, br.pos(), K, w, ew, epos, n))
             : (exceptions ? decode_residuals<false, true, true>(br, br.pos(), K, w, ew, epos, n)
                           : decode_residuals<false, false, true>(br, br.pos(), K, w, ew, epos, n));
}

}  // namespace

bool encode_keyed_segment(std::span<const KeyedChannel> channels, std::span<const double> tolerance,
                          const float* frames, std::size_t values_per_frame,
                          std::size_t frames_per_block, std::size_t real_frames,
                          std::vector<std::uint8_t>& out, KeyedEncodeCache* cache,
                          std::uint8_t version) {
  const bool v4 = version >= 4;
  ChannelEncoder rot(true, frames_per_block, real_frames, v4);
  ChannelEncoder vec(false, frames_per_block, real_frames, v4);
  std::vector<KeyedCoded> local;
  local.resize(channels.size());
  if (cache) {
    // Choices made for another layout's bit counts are not this one's.
    if (cache->version != version) cache->memo.clear();
    cache->version = version;
    cache->memo.resize(channels.size());
  }
  std::vector<float> input;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const KeyedChannel& ch = channels[i];
    const int n = ch.rotation ? 4 : 3;
    input.resize(frames_per_block * std::size_t(n));
    for (std::size_t f = 0; f < frames_per_block; ++f)
      for (int c = 0; c < n; ++c)
        input[f * std::size_t(n) + std::size_t(c)] =
            frames[f * values_per_frame + ch.value_offset + std::size_t(c)];
    if (!ch.rotation)
      for (const float v : input)
        if (std::fabs(v) > kMaxKeyedVector) return false;
    if (cache) {
      KeyedChannelMemo& memo = cache->memo[i];
      // Bit for bit (0.0 and -0.0 are different input).
      if (memo.tolerance == tolerance[i] && memo.real_frames == real_frames &&
          memo.input.size() == input.size() &&
          std::memcmp(memo.input.data(), input.data(), input.size() * sizeof(float)) == 0)
        continue;
      memo.tolerance = tolerance[i];
      memo.real_frames = real_frames;
      memo.input = input;
    }
    ChannelEncoder& ce = ch.rotation ? rot : vec;
    ce.load(frames, values_per_frame, ch.value_offset);
    (cache ? cache->memo[i].coded : local[i]) = ce.best(tolerance[i]);
  }
  if (cache)
    for (std::size_t i = 0; i < channels.size(); ++i) local[i] = cache->memo[i].coded;
  write_segment(channels, local, out, v4, frames_per_block);
  return true;
}

namespace {

// The decoder, inlined (with what it calls, forced where the compiler would not) into each of
// the entry points below: one compiled for the baseline instruction set, one (x86-64) for AVX2
// and BMI2, which processors that have them run: field extraction becomes shrx/bzhi and the
// vector code three-operand (docs/PERFORMANCE.md has the difference). No FMA in that set, so
// both compute the same floats (keyed_test checks it).
template <bool kLanes>
__attribute__((always_inline)) inline bool decode_segment(std::span<const KeyedChannel> channels,
                                                          std::span<const std::uint8_t> segment,
                                                          std::size_t frames_per_block,
                                                          std::size_t frames_out, float* out,
                                                          std::size_t vpf, bool quaternions,
                                                          KeyedScratch& scratch, bool v4) {
  const std::size_t F = frames_per_block;
  if (scratch.keys.size() < F) scratch.reserve(F);
  std::uint16_t* t = scratch.keys.data();
  float* y = scratch.values.data();
  // Key integers: runs of F + 4, so four keys' components load together past the last key.
  std::int32_t* const n[3] = {scratch.ints.data(), scratch.ints.data() + (F + 4),
                              scratch.ints.data() + 2 * (F + 4)};
  std::uint8_t* dropped = scratch.dropped.data();

  // A copy with zero bytes after it (the segment is a few kilobytes at most; copying it costs
  // less than one bounds test per field read).
  if (scratch.bytes.size() < segment.size() + kReadPad)
    scratch.bytes.resize(segment.size() + kReadPad);
  if (!segment.empty()) std::memcpy(scratch.bytes.data(), segment.data(), segment.size());
  std::memset(scratch.bytes.data() + segment.size(), 0, kReadPad);
  BitReader br(scratch.bytes.data(), segment.size());
  bool present[2] = {false, false};
  for (const KeyedChannel& ch : channels) present[ch.rotation ? 0 : 1] = true;
  int step_base[2] = {0, 0}, step_width[2] = {0, 0};
  for (int set = 0; set < 2; ++set) {
    if (!present[set]) continue;
    step_base[set] = int(br.get(kStepBaseBits));
    step_width[set] = int(br.get(kStepWidthBits));
  }
  const int count_width = int(br.get(kCountWidthBits));
  int width_base[2] = {0, 0}, width_spread[2] = {0, 0};  // version 4's residual widths
  if (v4) {
    for (int set = 0; set < 2; ++set) {
      if (!present[set]) continue;
      width_base[set] = int(br.get(kResidualBaseBits));
      width_spread[set] = int(br.get(kResidualSpreadBits));
    }
  }

  for (const KeyedChannel& ch : channels) {
    const bool rotation = ch.rotation;
    const int set = rotation ? 0 : 1;
    // The step, the key count and the key frames' layout: at most 15 + 15 + 1 + 4 bits.
    FieldRun head(br);
    const std::int64_t q = step_base[set] + std::int64_t(head.take(step_width[set]));
    if (q > 255 || (rotation && (q < kMinRotationStep || q > kMaxRotationStep))) return false;
    const std::size_t K = std::size_t(head.take(count_width)) + 1;
    if (K > F) return false;
    t[0] = 0;
    std::size_t run = 1;  // keys 0..run-1 at frames 0..run-1 (for hermite_frames)
    if (K >= 2) {
      if (K >= 3) {
        if (v4 && head.take(1) != 0) {
          // A bitmap of frames 1..F-2 (version 4), read 56 bits at a time, a key per set bit.
          if (br.pos() + (F - 2) > br.bits()) return false;
          std::size_t k = 1, pos = br.pos();
          for (std::size_t f = 1; f + 1 < F; f += 56, pos += 56) {
            std::uint64_t m =
                br.peek_inside(pos) & low_bits(int(std::min<std::size_t>(56, F - 1 - f)));
            if (f == 1) run = 1 + std::size_t(std::countr_one(m));  // frames 1, 2, ... set
            // More keys than the count: refused (one test per 56 frames, not one per key).
            if (k + std::size_t(std::popcount(m)) >= K) return false;
            for (; m != 0; m &= m - 1)
              t[k++] = static_cast<std::uint16_t>(f + std::size_t(std::countr_zero(m)));
          }
          if (k + 1 != K) return false;
          br.skip(F - 2);
        } else {
          const int g = int(head.take(kGapWidthBits));
          // Gap fields past the end make a bad block, whatever follows.
          if (br.pos() + (K - 2) * std::size_t(g) > br.bits()) return false;
          if (g == 0) {
            // Every gap 1 (keys on consecutive frames: most channels at fine tolerances): key k
            // at frame k, eight per store (keys has room past K - 1; t[K - 1] is set below).
            U16x8 v = {0, 1, 2, 3, 4, 5, 6, 7};
            for (std::size_t k = 0; k + 1 < K; k += 8, v += 8) std::memcpy(t + k, &v, sizeof v);
            run = K - 1;
          } else {
            const std::uint64_t mg = low_bits(g);
            // Several gaps per load (g <= 15 bits: at least 3 in 56 bits).
            const std::size_t per = std::size_t(56 / g);
            std::size_t at = 0, pos = br.pos();
            for (std::size_t k = 1; k + 1 < K; pos += per * std::size_t(g)) {
              std::uint64_t v = br.peek_inside(pos);
              const std::size_t end = std::min(K - 1, k + per);
              for (; k + 2 <= end; k += 2, v >>= 2 * g) {  // two at a time: half the loop tests
                at += std::size_t(v & mg) + 1;
                t[k] = static_cast<std::uint16_t>(at);
                at += std::size_t((v >> g) & mg) + 1;
                t[k + 1] = static_cast<std::uint16_t>(at);
              }
              if (k < end) {
                at += std::size_t(v & mg) + 1;
                t[k++] = static_cast<std::uint16_t>(at);
              }
            }
            br.skip((K - 2) * std::size_t(g));
            if (at >= F - 1) return false;  // gaps of at least 1: increasing while below F - 1
          }
        }
      }
      t[K - 1] = static_cast<std::uint16_t>(F - 1);
      if (K == F) run = K;  // a key at every frame
    }
    const double s = kSteps[std::size_t(q)];
    std::int64_t first[3];
    int index = 3;
    bool order2 = false, indices = false;
    if (rotation) {
      // The order, key 0's dropped component, its width's cut and first field: at most 1 + 2 +
      // 3 + 28 bits (q >= kMinRotationStep: key 0's fields are at most 28 bits wide); then its
      // other two fields and the flag of coded dropped components: at most 28 + 28 + 1 bits.
      FieldRun a(br);
      order2 = K >= 3 && a.take(1) != 0;
      index = int(a.take(2));
      const int w0 = first_width(int(q)) - (v4 ? int(a.take(kFirstCutBits)) : 0);
      if (w0 < 0) return false;
      first[0] = unzigzag(a.take(w0));
      FieldRun b(br);
      first[1] = unzigzag(b.take(w0));
      first[2] = unzigzag(b.take(w0));
      indices = K >= 2 && b.take(1) != 0;
    } else {
      order2 = K >= 3 && br.get(1) != 0;
      int w0[3];
      for (int c = 0; c < 3; ++c) w0[c] = int(br.get(kWidthBits));
      for (int c = 0; c < 3; ++c) first[c] = unzigzag(br.get(w0[c]));
    }
    // Key 0 of a rotation, early: the keys below depend on it, the residuals do not.
    const Q4 q0 = rotation ? smallest_three(index, first, s) : Q4{0, 0, 0, 1};
    // Key integers in 32 bits (all are within +-2^30), one array per component.
    for (int c = 0; c < 3; ++c) n[c][0] = rotation ? 0 : std::int32_t(first[c]);
    const bool relative_indices = indices;
    if (K >= 2) {
      if (indices)
        for (std::size_t k = 1; k < K; ++k) dropped[k] = std::uint8_t(br.get(2));
      // The residual widths and the exceptions' flag and width: at most 3 x 7 + 1 + 5 bits.
      FieldRun r(br);
      int w[3];
      if (v4) {
        for (int c = 0; c < 3; ++c) w[c] = width_base[set] + int(r.take(width_spread[set]));
        if (std::max({w[0], w[1], w[2]}) > kMaxWidth) return false;
      } else {
        for (int c = 0; c < 3; ++c) w[c] = int(r.take(kWidthBits));
      }
      const bool exceptions = r.take(1) != 0;
      const int ew = exceptions ? int(r.take(kWidthBits)) : 0;
      const std::size_t stride = std::size_t(w[0] + w[1] + w[2]);
      // The residuals are (K - 1) x stride bits; refuse a segment too short for them before
      // decoding, so a truncated or damaged block costs no work.
      if (br.pos() + (K - 1) * stride > br.bits()) return false;
      std::size_t epos = br.pos() + (K - 1) * stride;  // exceptions follow the fields
      const std::uint64_t n0 =
          rotation ? 0 : std::max({std::abs(first[0]), std::abs(first[1]), std::abs(first[2])});
      const bool in_range =
          decode_residuals_any<kLanes>(br, K, w, ew, epos, n, order2, exceptions, n0);
      if (!in_range) return false;
      br.skip(epos - br.pos());
    }
    if (br.pos() > br.bits()) return false;

    // Key values: only those the curve reads at frames 0..frames_out-1 (a padded last block
    // stops early): the keys up to the first at or after frames_out, and one more for its slope.
    // Kc: the keys at frames below frames_out (all K but in a padded last block), searched
    // after the leading run (keys k < run are at frame k).
    std::size_t Kc = K;
    if (t[K - 1] >= frames_out)
      for (Kc = std::min(run, frames_out); t[Kc] < frames_out;) ++Kc;
    // When the frames below frames_out are all keys, one run (keys 0..Kc-1 at frames 0..Kc-1: a
    // padded block of keys at every real frame), nothing is interpolated: only those keys.
    const std::size_t Ku = run >= Kc && Kc == frames_out ? Kc : std::min(K, Kc + 2);
    if (rotation) {
      const float ax = float(q0.x), ay = float(q0.y), az = float(q0.z), aw = float(q0.w);
      F4 prev = {ax, ay, az, aw};
      store4(y, prev);
      const float sf = float(s);
      // The hemisphere rule (key k negated when its dot product with the adjusted key k-1 is
      // negative) only needs the sign of each raw product with the raw key before it, flipped
      // along the block: one bit of loop-carried work instead of a chain of dot products.
      bool flip = false;
      std::size_t k = 1;
      if (!relative_indices) {
        // Every relative key drops w (the usual case): four keys at a time, one component per
        // vector, so the square roots and the product with key 0 run on four keys at once. The
        // last group runs past the last key on zeros (y and n have room for it), so the number
        // of keys needs no remainder loop, whose varying trip count would mispredict.
        for (int c = 0; c < 3; ++c) n[c][K] = n[c][K + 1] = n[c][K + 2] = 0;
        const F4 one = F4{} + 1.0f;
        // The raw key before each group (not yet hemisphere-adjusted) in lane 3, one component
        // per vector, and the flip carried from group to group (all ones: flipped).
        F4 qx = F4{} + ax, qy = F4{} + ay, qz = F4{} + az, qw = F4{} + aw;
        I4 flips = {};
        for (; k < Ku; k += 4) {
          I4 v[3];
          for (int c = 0; c < 3; ++c) std::memcpy(&v[c], n[c] + k, sizeof v[c]);
          const F4 bx = __builtin_convertvector(v[0], F4) * sf;
          const F4 by = __builtin_convertvector(v[1], F4) * sf;
          const F4 bz = __builtin_convertvector(v[2], F4) * sf;
          const F4 sum = bx * bx + by * by + bz * bz;
          const F4 bw = sqrt4(max4(one - sum, F4{}));
          F4 rx = aw * bx - az * by + ay * bz + ax * bw;
          F4 ry = az * bx + aw * by - ax * bz + ay * bw;
          F4 rz = -ay * bx + ax * by + aw * bz + az * bw;
          F4 rw = -ax * bx - ay * by - az * bz + aw * bw;
          // Rare: the three alone exceed 1; otherwise the divisor is 1 (a branch, not a division
          // and a square root per group).
          if (__builtin_expect(any4(sum > one), 0)) {
            const F4 inv = one / sqrt4(max4(sum, one));
            rx *= inv, ry *= inv, rz *= inv, rw *= inv;
          }
          // The raw keys before these: lane 3 of the last group's (key 0's at first).
          const F4 px = __builtin_shufflevector(qx, rx, 3, 4, 5, 6);
          const F4 py = __builtin_shufflevector(qy, ry, 3, 4, 5, 6);
          const F4 pz = __builtin_shufflevector(qz, rz, 3, 4, 5, 6);
          const F4 pw = __builtin_shufflevector(qw, rw, 3, 4, 5, 6);
          const F4 d = rx * px + ry * py + rz * pz + rw * pw;
          qx = rx, qy = ry, qz = rz, qw = rw;
          // The sign of each key: the running parity of the negative products (a prefix XOR
          // across the four lanes, then the groups' before), as a sign-bit mask.
          I4 neg = d < 0;  // -1 where negative
          neg ^= __builtin_shufflevector(neg, I4{}, 4, 0, 1, 2);
          neg ^= __builtin_shufflevector(neg, I4{}, 4, 5, 0, 1);
          neg ^= flips;
          flips = __builtin_shufflevector(neg, neg, 3, 3, 3, 3);
          const I4 sign = neg & (I4{} + std::numeric_limits<std::int32_t>::min());
          // Signs applied (one component per vector), then back to one key per vector (a 4 x 4
          // transpose), stored.
          const F4 sx = reinterpret_cast<F4>(reinterpret_cast<I4>(rx) ^ sign);
          const F4 sy = reinterpret_cast<F4>(reinterpret_cast<I4>(ry) ^ sign);
          const F4 sz = reinterpret_cast<F4>(reinterpret_cast<I4>(rz) ^ sign);
          const F4 sw = reinterpret_cast<F4>(reinterpret_cast<I4>(rw) ^ sign);
          const F4 t0 = __builtin_shufflevector(sx, sy, 0, 4, 1, 5);
          const F4 t1 = __builtin_shufflevector(sz, sw, 0, 4, 1, 5);
          const F4 t2 = __builtin_shufflevector(sx, sy, 2, 6, 3, 7);
          const F4 t3 = __builtin_shufflevector(sz, sw, 2, 6, 3, 7);
          float* o = y + 4 * k;
          store4(o, __builtin_shufflevector(t0, t1, 0, 1, 4, 5));
          store4(o + 4, __builtin_shufflevector(t0, t1, 2, 3, 6, 7));
          store4(o + 8, __builtin_shufflevector(t2, t3, 0, 1, 4, 5));
          store4(o + 12, __builtin_shufflevector(t2, t3, 2, 3, 6, 7));
        }
      }
      if (k < Ku) {  // keys with coded dropped components (the groups above took the others)
        // Key 0 (x) b is linear in b: the columns of that matrix, per dropped component ordered
        // as the relative key's components are coded (the three others, then the rebuilt one).
        const F4 col[4] = {
            {aw, az, -ay, -ax}, {-az, aw, ax, -ay}, {ay, -ax, aw, -az}, {ax, ay, az, aw}};
        F4 cols[4][4];
        for (int i = 0; i < 4; ++i) {
          for (int c = 0; c < 3; ++c) cols[i][c] = col[kOthers[i][c]];
          cols[i][3] = col[i];
        }
        for (; k < Ku; ++k) {
          const I4 ni = {n[0][k], n[1][k], n[2][k], 0};
          const F4 b = __builtin_convertvector(ni, F4) * sf;
          const float sum = dot4(b, b);
          const float bi = std::sqrt(std::max(0.0f, 1.0f - sum));
          const float inv = sum > 1.0f ? 1.0f / std::sqrt(sum) : 1.0f;
          const F4* c = cols[dropped[k]];  // relative_indices here
          const F4 r = ((b[0] * c[0] + b[1] * c[1]) + (b[2] * c[2] + bi * c[3])) * inv;
          flip ^= dot4(r, prev) < 0;
          prev = r;
          store4(y + 4 * k, flip ? -r : r);
        }
      }
    } else {
      for (std::size_t k = 0; k < Ku; ++k) {
        for (int c = 0; c < 3; ++c) y[4 * k + c] = float(double(n[c][k]) * s);
        y[4 * k + 3] = 0;
      }
    }
    float* base = out + ch.value_offset;
    if (!rotation) {
      hermite_frames<false>(t, y, K, Kc, run, frames_out, [&](std::size_t f, F4 v) {
        float* o = base + f * vpf;
        o[0] = v[0], o[1] = v[1], o[2] = v[2];
      });
    } else if (quaternions) {
      hermite_frames<true>(t, y, K, Kc, run, frames_out,
                           [&](std::size_t f, F4 v) { store4(base + f * vpf, v); });
    } else {
      hermite_frames<true>(t, y, K, Kc, run, frames_out, [&](std::size_t f, F4 v) {
        const AxisAngle r = from_quaternion({v[0], v[1], v[2], v[3]});
        float* o = base + f * vpf;
        o[0] = r.x, o[1] = r.y, o[2] = r.z, o[3] = r.angle;
      });
    }
  }
  return true;
}

bool decode_segment_baseline(std::span<const KeyedChannel> channels,
                             std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                             std::size_t frames_out, float* out, std::size_t vpf, bool quaternions,
                             KeyedScratch& scratch, bool v4) {
  return decode_segment<false>(channels, segment, frames_per_block, frames_out, out, vpf,
                               quaternions, scratch, v4);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
__attribute__((target("avx2,bmi,bmi2"))) bool decode_segment_avx2(
    std::span<const KeyedChannel> channels, std::span<const std::uint8_t> segment,
    std::size_t frames_per_block, std::size_t frames_out, float* out, std::size_t vpf,
    bool quaternions, KeyedScratch& scratch, bool v4) {
  return decode_segment<true>(channels, segment, frames_per_block, frames_out, out, vpf,
                              quaternions, scratch, v4);
}
// Static initialisation may run before the CPU model is filled in: initialise it first.
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("bmi2") != 0;
}();
#endif

}  // namespace

bool decode_keyed_segment(std::span<const KeyedChannel> channels,
                          std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                          std::size_t frames_out, float* out, std::size_t vpf, bool quaternions,
                          KeyedScratch& scratch, std::uint8_t version) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (kHaveAvx2)
    return decode_segment_avx2(channels, segment, frames_per_block, frames_out, out, vpf,
                               quaternions, scratch, version >= 4);
#endif
  return decode_segment_baseline(channels, segment, frames_per_block, frames_out, out, vpf,
                                 quaternions, scratch, version >= 4);
}

bool decode_keyed_segment_baseline(std::span<const KeyedChannel> channels,
                                   std::span<const std::uint8_t> segment,
                                   std::size_t frames_per_block, std::size_t frames_out, float* out,
                                   std::size_t vpf, bool quaternions, KeyedScratch& scratch,
                                   std::uint8_t version) {
  return decode_segment_baseline(channels, segment, frames_per_block, frames_out, out, vpf,
                                 quaternions, scratch, version >= 4);
}

}  // namespace hanim::codec::detail
