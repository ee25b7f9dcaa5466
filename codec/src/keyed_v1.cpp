// Format version 1's keyed segment (FORMAT.md section 6.2.6): one adaptive binary range coder
// over every keyed channel of a block. Decode only; this library writes version 2's bit-packed
// layout (keyed.cpp). This is the decoder of commit fbda369^ (the last one that wrote version
// 1), kept as it was so that version 1 streams decode to the same floats as they did then:
// codec_KeyedGolden.Version1DecodesAsBefore checks golden_v1_keyed.hms against the checksum
// that decoder gave.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "hanim/codec/rotation.hpp"
#include "keyed.hpp"

namespace hanim::codec::detail {

void KeyedScratchV1::reserve(std::size_t frames) {
  keys.resize(frames);
  values.resize(4 * frames);
  slopes.resize(4 * frames);
  ints.resize(3 * frames);
  dropped.resize(frames);
}

namespace {

// ---- The range decoder (LZMA's binary coder: 12-bit probabilities, adaptation shift 4).

constexpr int kProbBits = 12;                  // probabilities of a 0 in 1/4096
constexpr std::uint32_t kProbInit = 1u << 11;  // 1/2
constexpr int kAdaptShift = 4;                 // fast adaptation: blocks are short
constexpr std::uint32_t kTop = 1u << 24;       // renormalise below this range

struct BitModel {
  std::uint16_t p = kProbInit;  // probability that the next bit is 0, in 1/4096
};

// Never reads outside its span: bytes past the end read as zero (the encoder dropped trailing
// zero bytes, so a correct stream relies on that); damaged bytes give garbage values, which the
// caller range-checks.
class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const std::uint8_t> in) : in_(in) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next();
  }
  unsigned bit(BitModel& m) {
    const std::uint32_t bound = (range_ >> kProbBits) * m.p;
    unsigned b;
    if (code_ < bound) {
      range_ = bound;
      m.p = static_cast<std::uint16_t>(m.p + (((1u << kProbBits) - m.p) >> kAdaptShift));
      b = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      m.p = static_cast<std::uint16_t>(m.p - (m.p >> kAdaptShift));
      b = 1;
    }
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next();
    }
    return b;
  }
  std::uint32_t direct(int count) {
    std::uint32_t v = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      unsigned b = 0;
      if (code_ >= range_) {
        code_ -= range_;
        b = 1;
      }
      v = (v << 1) | b;
      while (range_ < kTop) {
        range_ <<= 8;
        code_ = (code_ << 8) | next();
      }
    }
    return v;
  }

 private:
  std::uint32_t next() {
    const std::size_t p = pos_++;
    return p < in_.size() ? in_[p] : 0u;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  std::uint32_t code_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
};

// Signed integers: a zero flag; then the sign and the magnitude m >= 1 as e = floor(log2 m) in
// unary (adaptive, one model per position, capped at kMaxExponent where no terminating 0
// follows) and the e bits below the leading one as direct bits.
constexpr int kMaxExponent = 30;
constexpr int kUnaryModels = 16;
struct IntModel {
  BitModel zero, sign;
  std::array<BitModel, kUnaryModels> unary;
};

std::int64_t get_int(RangeDecoder& d, IntModel& m) {
  if (d.bit(m.zero) == 0) return 0;
  const bool negative = d.bit(m.sign) != 0;
  int e = 0;
  while (e < kMaxExponent && d.bit(m.unary[std::min(e, kUnaryModels - 1)]) != 0) ++e;
  const std::int64_t mag = (std::int64_t(1) << e) + (e > 0 ? d.direct(e) : 0);
  return negative ? -mag : mag;
}

// ---- The segment.

constexpr int kKeyContexts = 8;
constexpr int kInitialStep = 96;
constexpr std::int64_t kMaxInt = (std::int64_t(1) << 31) - 1;

// The adaptive models of one coding; a segment has one set for rotations, one for vectors.
struct Models {
  IntModel step;
  BitModel constant;
  std::array<BitModel, kKeyContexts> key;
  BitModel order;
  std::array<BitModel, 3> index;
  std::array<BitModel, 3> relative_index;
  IntModel first;
  std::array<IntModel, 3> residual;
};
struct SegmentState {
  std::array<Models, 2> models;
  std::array<int, 2> prev_step{kInitialStep, kInitialStep};
};

int residual_context(std::int64_t r) {
  const std::int64_t a = r < 0 ? -r : r;
  return a == 0 ? 0 : a <= 3 ? 1 : 2;
}

// floor((2a + b) / (2b)) for b > 0: a / b rounded to nearest, halves up.
std::int64_t div_round(std::int64_t a, std::int64_t b) {
  const std::int64_t n = 2 * a + b, d = 2 * b;
  std::int64_t q = n / d;
  if (n % d != 0 && n < 0) --q;
  return q;
}

// Prediction of key k's integers from the earlier keys' (3 per key); order 2 extrapolates by
// the key spacing.
void predict(const std::int64_t* n, const std::uint16_t* t, std::size_t k, bool order2,
             std::int64_t* pred) {
  for (int c = 0; c < 3; ++c) {
    pred[c] = n[3 * (k - 1) + c];
    if (order2 && k >= 2)
      pred[c] += div_round((n[3 * (k - 1) + c] - n[3 * (k - 2) + c]) * (t[k] - t[k - 1]),
                           t[k - 1] - t[k - 2]);
  }
}

// Smallest three: component i rebuilt as the positive square root, the others in x, y, z, w
// order as integers times the step; then divided by its length.
Q4 first_key(int i, const std::int64_t* a, double s) {
  double c[4];
  double sum = 0;
  for (int j = 0, k = 0; j < 4; ++j) {
    if (j == i) continue;
    c[j] = double(a[k++]) * s;
    sum += c[j] * c[j];
  }
  c[i] = std::sqrt(std::max(0.0, 1.0 - sum));
  const double n = std::sqrt(sum + c[i] * c[i]);
  return {c[0] / n, c[1] / n, c[2] / n, c[3] / n};
}

// Key k > 0 of a rotation: relative to key 0, smallest three again.
Q4 relative_key(const Q4& first, int i, const std::int64_t* n, double s) {
  return mul(first, first_key(i, n, s));
}

// Consecutive keys in one hemisphere, so the curve between them takes the short way.
void continuous_keys(double* y, std::size_t K) {
  for (std::size_t k = 1; k < K; ++k) {
    double* q = y + 4 * k;
    const double* p = q - 4;
    if (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3] < 0)
      for (int c = 0; c < 4; ++c) q[c] = -q[c];
  }
}

// Catmull-Rom slopes (per frame) of `dim` components at the K keys (values 4 apart).
void hermite_slopes(const std::uint16_t* t, const double* y, std::size_t K, int dim, double* m) {
  for (std::size_t k = 0; k < K; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == K ? K - 1 : k + 1;
    const double dt = double(t[b]) - double(t[a]);
    for (int c = 0; c < dim; ++c) m[4 * k + c] = dt > 0 ? (y[4 * b + c] - y[4 * a + c]) / dt : 0.0;
  }
}

// Calls emit(f, v) for frames f < count with v the `dim` interpolated components (rotations not
// yet normalised). Key frames get exactly their key's values.
template <class Emit>
void hermite_frames(const std::uint16_t* t, const double* y, const double* m, std::size_t K,
                    int dim, std::size_t count, Emit emit) {
  double v[4];
  if (K == 1) {
    for (std::size_t f = 0; f < count; ++f) emit(f, y);
    return;
  }
  for (std::size_t k = 0; k + 1 < K; ++k) {
    const std::size_t f0 = t[k], f1 = t[k + 1];
    if (f0 >= count) break;
    const double h = double(f1 - f0), inv = 1.0 / h;
    double c1[4], c2[4], c3[4];
    for (int c = 0; c < dim; ++c) {
      const double y0 = y[4 * k + c], y1 = y[4 * k + 4 + c];
      const double m0 = h * m[4 * k + c], m1 = h * m[4 * k + 4 + c];
      c1[c] = m0;
      c2[c] = 3.0 * (y1 - y0) - 2.0 * m0 - m1;
      c3[c] = 2.0 * (y0 - y1) + m0 + m1;
    }
    emit(f0, y + 4 * k);
    for (std::size_t f = f0 + 1; f < f1 && f < count; ++f) {
      const double u = double(f - f0) * inv;
      for (int c = 0; c < dim; ++c) v[c] = ((c3[c] * u + c2[c]) * u + c1[c]) * u + y[4 * k + c];
      emit(f, v);
    }
  }
  if (t[K - 1] < count) emit(t[K - 1], y + 4 * (K - 1));
}

}  // namespace

bool decode_keyed_segment_v1(std::span<const KeyedChannel> channels,
                             std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                             std::size_t frames_out, float* out, std::size_t vpf, bool quaternions,
                             KeyedScratchV1& scratch) {
  SegmentState st;
  RangeDecoder dec(segment);
  const std::size_t F = frames_per_block;
  if (scratch.keys.size() < F) scratch.reserve(F);
  std::uint16_t* t = scratch.keys.data();
  double* y = scratch.values.data();
  double* m = scratch.slopes.data();
  std::int64_t* n = scratch.ints.data();

  for (const KeyedChannel& ch : channels) {
    const bool rotation = ch.rotation;
    Models& md = st.models[rotation ? 0 : 1];
    int& prev = st.prev_step[rotation ? 0 : 1];
    const std::int64_t q = prev + get_int(dec, md.step);
    if (q < 0 || q > 255) return false;
    prev = static_cast<int>(q);
    const double s = keyed_step(prev);

    std::size_t K = 0;
    t[K++] = 0;
    if (dec.bit(md.constant) == 0) {
      if (F < 2) return false;
      std::size_t last = 0;
      for (std::size_t f = 1; f + 1 < F; ++f)
        if (dec.bit(md.key[std::min<std::size_t>(f - last, kKeyContexts) - 1]))
          t[K++] = static_cast<std::uint16_t>(f), last = f;
      t[K++] = static_cast<std::uint16_t>(F - 1);
    }
    const bool order2 = K >= 3 && dec.bit(md.order) != 0;
    int index = 3;
    if (rotation) {
      const unsigned hi = dec.bit(md.index[0]);
      index = int(2 * hi + dec.bit(md.index[1 + hi]));
    }
    std::int64_t first[3];
    for (int c = 0; c < 3; ++c) first[c] = get_int(dec, md.first);
    for (int c = 0; c < 3; ++c) n[c] = rotation ? 0 : first[c];
    std::int64_t prev_res[3] = {1, 1, 1}, pred[3];
    std::uint8_t* dropped = scratch.dropped.data();
    for (std::size_t k = 1; k < K; ++k) {
      predict(n, t, k, order2, pred);
      if (rotation) {
        const unsigned hi = dec.bit(md.relative_index[0]);
        dropped[k] = static_cast<std::uint8_t>(2 * hi + dec.bit(md.relative_index[1 + hi]));
      }
      for (int c = 0; c < 3; ++c) {
        const std::int64_t r = get_int(dec, md.residual[residual_context(prev_res[c])]);
        prev_res[c] = r;
        n[3 * k + c] = pred[c] + r;
        if (n[3 * k + c] > kMaxInt || n[3 * k + c] < -kMaxInt) return false;
      }
    }

    if (rotation) {
      const Q4 q0 = first_key(index, first, s);
      y[0] = q0.x, y[1] = q0.y, y[2] = q0.z, y[3] = q0.w;
      for (std::size_t k = 1; k < K; ++k) {
        const Q4 qk = relative_key(q0, dropped[k], n + 3 * k, s);
        y[4 * k] = qk.x, y[4 * k + 1] = qk.y, y[4 * k + 2] = qk.z, y[4 * k + 3] = qk.w;
      }
      continuous_keys(y, K);
    } else {
      for (std::size_t k = 0; k < K; ++k)
        for (int c = 0; c < 3; ++c) y[4 * k + c] = double(n[3 * k + c]) * s;
    }
    const int dim = rotation ? 4 : 3;
    hermite_slopes(t, y, K, dim, m);
    float* base = out + ch.value_offset;
    if (!rotation) {
      hermite_frames(t, y, m, K, 3, frames_out, [&](std::size_t f, const double* v) {
        float* o = base + f * vpf;
        o[0] = static_cast<float>(v[0]), o[1] = static_cast<float>(v[1]);
        o[2] = static_cast<float>(v[2]);
      });
      continue;
    }
    hermite_frames(t, y, m, K, 4, frames_out, [&](std::size_t f, const double* v) {
      const double n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
      const double inv = n2 > 1e-18 ? 1.0 / std::sqrt(n2) : 0.0;
      const Quaternion qf = inv > 0 ? Quaternion{v[0] * inv, v[1] * inv, v[2] * inv, v[3] * inv}
                                    : Quaternion{y[0], y[1], y[2], y[3]};
      float* o = base + f * vpf;
      if (quaternions) {
        o[0] = static_cast<float>(qf.x), o[1] = static_cast<float>(qf.y);
        o[2] = static_cast<float>(qf.z), o[3] = static_cast<float>(qf.w);
      } else {
        const AxisAngle r = from_quaternion(qf);
        o[0] = r.x, o[1] = r.y, o[2] = r.z, o[3] = r.angle;
      }
    });
  }
  return true;
}

}  // namespace hanim::codec::detail
