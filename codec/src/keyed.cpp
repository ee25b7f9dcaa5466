#include "keyed.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hanim/codec/rotation.hpp"
#include "range_coder.hpp"

namespace hanim::codec::detail {

BitCost::BitCost() {
  for (std::size_t i = 0; i < table.size(); ++i) {
    const double p = std::clamp(double(i) * 16.0, 8.0, 4088.0) / 4096.0;
    table[i] = static_cast<std::uint16_t>(std::lround(-std::log2(p) * 256.0));
  }
}

const BitCost& bit_cost() {
  static const BitCost cost;
  return cost;
}

void KeyedScratch::reserve(std::size_t frames) {
  keys.resize(frames);
  values.resize(4 * frames);
  slopes.resize(4 * frames);
  ints.resize(3 * frames);
  dropped.resize(frames);
}

double keyed_step(int q) {
  static constexpr double kQuarterOctaves[4] = {1.0, 1.189207115002721, 1.4142135623730951,
                                                1.681792830507429};
  return std::ldexp(kQuarterOctaves[q & 3], (q >> 2) - 40);
}

namespace {

constexpr int kKeyContexts = 8;
constexpr int kInitialStep = 96;
constexpr std::int64_t kMaxInt = (std::int64_t(1) << 31) - 1;
// Step index ranges the encoder uses: rotations need steps of at most 1 and integers below
// 2^29; vectors any step that keeps |value| / step below 2^29.
constexpr int kMinRotationStep = 52, kMaxRotationStep = 160;
constexpr double kMaxQuantised = double(1 << 29);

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

// Prediction of key k's integers from the earlier keys' (3 per key).
void predict(const std::int64_t* n, const std::uint16_t* t, std::size_t k, bool order2,
             std::int64_t* pred) {
  for (int c = 0; c < 3; ++c) {
    pred[c] = n[3 * (k - 1) + c];
    if (order2 && k >= 2)
      pred[c] += div_round((n[3 * (k - 1) + c] - n[3 * (k - 2) + c]) * (t[k] - t[k - 1]),
                           t[k - 1] - t[k - 2]);
  }
}

struct Q4 {
  double x, y, z, w;
};
Q4 mul(const Q4& a, const Q4& b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// Smallest-three key 0: the largest component (index i) is dropped and rebuilt as the positive
// square root; the others in x, y, z, w order, as integers times the step.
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

// Key k > 0 of a rotation: the rotation relative to key 0, smallest three again (its largest
// component i, made positive, rebuilt from the unit norm), so no relative angle is ill
// conditioned; then key 0 times it.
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
// yet normalised). Node frames get exactly their key's values.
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

// ---- Encoder side.

// One channel's coded form.
struct Coded {
  int step = kInitialStep;
  bool constant = true;
  bool order2 = false;
  int index = 3;  // rotations: the dropped component of key 0
  std::vector<std::uint16_t> keys;
  std::int64_t first[3] = {0, 0, 0};  // key 0: the smallest three, or the vector's integers
  std::vector<std::int64_t> ints;     // 3 per key; key 0 of a rotation: 0 0 0
  std::vector<std::uint8_t> dropped;  // rotations: per key, the relative key's dropped component
};

template <class Coder>
void write_channel(Coder& c, SegmentState& st, bool rotation, const Coded& cd, std::size_t frames) {
  Models& m = st.models[rotation ? 0 : 1];
  int& prev = st.prev_step[rotation ? 0 : 1];
  put_int(c, m.step, cd.step - prev);
  prev = cd.step;
  c.bit(m.constant, cd.constant ? 1 : 0);
  const std::size_t K = cd.keys.size();
  if (!cd.constant) {
    std::size_t last = 0, next = 1;
    for (std::size_t f = 1; f + 1 < frames; ++f) {
      const bool key = next + 1 < K && cd.keys[next] == f;
      c.bit(m.key[std::min<std::size_t>(f - last, kKeyContexts) - 1], key ? 1 : 0);
      if (key) last = f, ++next;
    }
    if (K >= 3) c.bit(m.order, cd.order2 ? 1 : 0);
  }
  if (rotation) {
    c.bit(m.index[0], unsigned(cd.index >> 1));
    c.bit(m.index[1 + (cd.index >> 1)], unsigned(cd.index & 1));
  }
  for (int k = 0; k < 3; ++k) put_int(c, m.first, cd.first[k]);
  // Key 0's integers in `ints` are the prediction origin: 0 0 0 for a rotation (the other keys
  // are relative to key 0), the first key itself for a vector.
  std::int64_t prev_res[3] = {1, 1, 1};
  std::int64_t pred[3];
  for (std::size_t k = 1; k < K; ++k) {
    predict(cd.ints.data(), cd.keys.data(), k, cd.order2, pred);
    if (rotation) {
      const unsigned i = cd.dropped[k];
      c.bit(m.relative_index[0], i >> 1);
      c.bit(m.relative_index[1 + (i >> 1)], i & 1);
    }
    for (int j = 0; j < 3; ++j) {
      const std::int64_t r = cd.ints[3 * k + j] - pred[j];
      put_int(c, m.residual[residual_context(prev_res[j])], r);
      prev_res[j] = r;
    }
  }
}

class ChannelEncoder {
 public:
  ChannelEncoder(bool rotation, std::size_t frames, std::size_t real)
      : rotation_(rotation), dim_(rotation ? 4 : 3), frames_(frames), real_(real) {
    orig_.resize(4 * frames);
    dec_.resize(4 * frames);
    ints_.resize(3 * frames);
    dropped_.assign(frames, 3);
    recon_.resize(4 * frames);
    y_.resize(4 * frames);
    m_.resize(4 * frames);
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
      }
    }
  }

  // The cheapest coding within `tol` given the models' state before this channel.
  Coded best(double tol, const SegmentState& state) {
    static constexpr double kRotationSteps[] = {0.12, 0.2, 0.3, 0.45};
    static constexpr double kVectorSteps[] = {0.25, 0.45, 0.7, 1.0};
    const double* mult = rotation_ ? kRotationSteps : kVectorSteps;
    Coded best;
    std::uint64_t best_cost = std::numeric_limits<std::uint64_t>::max();
    for (int i = 0; i < 4; ++i) {
      Coded cd;
      if (!try_step(tol, tol * mult[i], cd)) continue;
      for (int order = 0; order < (cd.keys.size() >= 3 ? 2 : 1); ++order) {
        cd.order2 = order == 1;
        if (!residuals_fit(cd)) continue;
        SegmentState s = state;
        CostCounter counter;
        write_channel(counter, s, rotation_, cd, frames_);
        if (counter.cost() < best_cost) best_cost = counter.cost(), best = cd;
      }
    }
    if (best_cost == std::numeric_limits<std::uint64_t>::max()) {
      // No step met the bound (a tolerance near float precision): every frame a key at the
      // finest step tried.
      try_step(0.0, tol * mult[0], best);
      best.order2 = false;
    }
    return best;
  }

 private:
  int step_index(double target) const {
    int q = target > 0 ? int(std::floor(4.0 * (std::log2(target) + 40.0))) : 0;
    if (rotation_) return std::clamp(q, kMinRotationStep, kMaxRotationStep);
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

  // Quantises every frame as a key candidate at step index of `target`, then inserts keys where
  // the curve is worst until every real frame is within tol. False when some frame cannot be
  // (its own quantisation is off by more than tol). tol = 0: every frame a key.
  bool try_step(double tol, double target, Coded& cd) {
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
      for (int c = 0, k = 0; c < 4; ++c)
        if (c != i) a[k++] = std::llround(sign * o0[c] / s);
      const Q4 first = first_key(i, a, s);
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
        for (int c = 0, k = 0; c < 4; ++c)
          if (c != ri) n[k++] = std::llround(rs * rc[c] / s);
        dropped_[f] = static_cast<std::uint8_t>(ri);
        const Q4 q = relative_key(first, ri, n, s);
        d[0] = q.x, d[1] = q.y, d[2] = q.z, d[3] = q.w;
      }
    } else {
      for (std::size_t f = 0; f < frames_; ++f)
        for (int c = 0; c < 3; ++c) {
          ints_[3 * f + c] = std::llround(orig_[4 * f + c] / s);
          dec_[4 * f + c] = double(ints_[3 * f + c]) * s;
        }
    }
    const double tol2 = tol * tol;
    cd.keys.assign(1, 0);
    cd.constant = true;
    double worst = 0;
    for (std::size_t f = 0; f < real_; ++f) worst = std::max(worst, error2(f, dec_.data()));
    if (worst > tol2 && frames_ > 1) {
      cd.constant = false;
      cd.keys.push_back(static_cast<std::uint16_t>(frames_ - 1));
      if (tol == 0.0) {
        cd.keys.clear();
        for (std::size_t f = 0; f < frames_; ++f) cd.keys.push_back(static_cast<std::uint16_t>(f));
      }
      for (;;) {
        const std::size_t K = cd.keys.size();
        for (std::size_t k = 0; k < K; ++k)
          std::copy(dec_.begin() + 4 * cd.keys[k], dec_.begin() + 4 * cd.keys[k] + 4,
                    y_.begin() + 4 * k);
        if (rotation_) continuous_keys(y_.data(), K);
        hermite_slopes(cd.keys.data(), y_.data(), K, dim_, m_.data());
        std::size_t worst_f = 0;
        worst = 0;
        hermite_frames(cd.keys.data(), y_.data(), m_.data(), K, dim_, real_,
                       [&](std::size_t f, const double* v) {
                         const double e = error2(f, v);
                         if (e > worst) worst = e, worst_f = f;
                       });
        if (worst <= tol2 || tol == 0.0) break;
        const auto at = std::lower_bound(cd.keys.begin(), cd.keys.end(), worst_f);
        if (at != cd.keys.end() && *at == worst_f) return false;  // quantisation alone is off
        cd.keys.insert(at, static_cast<std::uint16_t>(worst_f));
      }
      // Greedy insertion leaves keys that later ones made redundant: drop each interior key
      // whose removal keeps every frame within the bound.
      for (std::size_t k = 1; tol > 0.0 && k + 1 < cd.keys.size();) {
        const std::uint16_t removed = cd.keys[k];
        cd.keys.erase(cd.keys.begin() + std::ptrdiff_t(k));
        if (max_error2(cd.keys) <= tol2) continue;
        cd.keys.insert(cd.keys.begin() + std::ptrdiff_t(k), removed);
        ++k;
      }
    } else if (worst > tol2) {
      return false;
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

  // The largest squared error over the real frames of the curve through `keys`.
  double max_error2(const std::vector<std::uint16_t>& keys) {
    const std::size_t K = keys.size();
    for (std::size_t k = 0; k < K; ++k)
      std::copy(dec_.begin() + 4 * keys[k], dec_.begin() + 4 * keys[k] + 4, y_.begin() + 4 * k);
    if (rotation_) continuous_keys(y_.data(), K);
    hermite_slopes(keys.data(), y_.data(), K, dim_, m_.data());
    double worst = 0;
    hermite_frames(keys.data(), y_.data(), m_.data(), K, dim_, real_,
                   [&](std::size_t f, const double* v) { worst = std::max(worst, error2(f, v)); });
    return worst;
  }

  // Residuals must stay within the integer code's range (order 2 can overshoot).
  bool residuals_fit(const Coded& cd) const {
    if (!cd.order2) return true;
    for (std::size_t k = 2; k < cd.keys.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        const std::int64_t* n = cd.ints.data();
        const std::int64_t d =
            div_round((n[3 * (k - 1) + c] - n[3 * (k - 2) + c]) * (cd.keys[k] - cd.keys[k - 1]),
                      cd.keys[k - 1] - cd.keys[k - 2]);
        const std::int64_t r = n[3 * k + c] - n[3 * (k - 1) + c] - d;
        if (r > kMaxInt || r < -kMaxInt) return false;
      }
    return true;
  }

  bool rotation_;
  int dim_;
  std::size_t frames_, real_;
  double max_abs_ = 0;
  std::vector<double> orig_, dec_, recon_, y_, m_;
  std::vector<std::int64_t> ints_;
  std::vector<std::uint8_t> dropped_;  // per frame: its relative key's dropped component
};

}  // namespace

bool encode_keyed_segment(std::span<const KeyedChannel> channels, std::span<const double> tolerance,
                          const float* frames, std::size_t values_per_frame,
                          std::size_t frames_per_block, std::size_t real_frames,
                          std::vector<std::uint8_t>& out) {
  SegmentState state;
  RangeEncoder enc(out);
  ChannelEncoder rot(true, frames_per_block, real_frames);
  ChannelEncoder vec(false, frames_per_block, real_frames);
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const KeyedChannel& ch = channels[i];
    if (!ch.rotation)
      for (std::size_t f = 0; f < frames_per_block; ++f)
        for (int c = 0; c < 3; ++c)
          if (std::fabs(frames[f * values_per_frame + ch.value_offset + c]) > kMaxKeyedVector)
            return false;
    ChannelEncoder& ce = ch.rotation ? rot : vec;
    ce.load(frames, values_per_frame, ch.value_offset);
    const Coded cd = ce.best(tolerance[i], state);
    write_channel(enc, state, ch.rotation, cd, frames_per_block);
  }
  enc.finish();
  return true;
}

bool decode_keyed_segment(std::span<const KeyedChannel> channels,
                          std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                          std::size_t frames_out, float* out, std::size_t vpf, bool quaternions,
                          KeyedScratch& scratch) {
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
