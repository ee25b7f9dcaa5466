// hanim-view's work per frame drawn while a `hanim serve --live` stream plays, after the stream
// has run 1 minute and 30 minutes: the frame time must not grow with the stream's length.
//
// The stream is samples/walk.bvh at 30 fps replayed in a loop by the server's LiveStream, in one
// representation (paper30 by default: a block a second), its packets decoded by a
// codec::Decoder into one stream::Pose per frame, as the client hands them out
// (tests/support/live_poses.hpp). One iteration is a frame drawn that has new data: the block's
// poses go into the StreamReception (what StreamFeed's thread does as they arrive), then
// StreamClipBuilder::update (Animator::update_from_stream) and the pose of the newest frame
// (sample_clip_frame and forward kinematics, as Animator::pose_at). Every repetition receives
// the stream up to minute N afresh and three such frames (not timed), then times one, so the
// repetitions' median is the median frame.
//
// usage: hanim_view_stream_bench [--benchmark_repetitions=N] [google benchmark flags]
// tests/bench/view_stream_side_by_side.py runs two builds of it interleaved.
// Environment: HANIM_BENCH_REP (representation, default paper30).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hanim/core/growth.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/pose.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"
#include "live_poses.hpp"
#include "stream_clip.hpp"

namespace {

// Blocks received after the first `frames` frames: kWarm untimed ones (the update's code and
// data in cache as in a running viewer), then the timed one.
constexpr int kWarm = 3;

// The poses of a stream's first `frames` frames, and of the block that comes next.
struct Received {
  std::vector<hanim::stream::Pose> poses;
  std::vector<std::vector<hanim::stream::Pose>> next;
};

struct Figure {
  hanim::vrml::ParseResult parsed;  // the skeleton points into its scene
  hanim::Skeleton skeleton;
  hanim::FkSetup setup;
};

const Figure* figure() {
  static std::unique_ptr<Figure> f = [] {
    auto x = std::make_unique<Figure>();
    x->parsed = hanim::vrml::parse_file(HANIM_BENCH_SOURCE_DIR "/samples/figure.wrl");
    if (!x->parsed.scene) return std::unique_ptr<Figure>();
    std::vector<hanim::SkeletonResult> all = hanim::build_skeletons(*x->parsed.scene);
    if (all.empty() || !all[0].ok) return std::unique_ptr<Figure>();
    x->skeleton = std::move(all[0].skeleton);
    x->setup = hanim::make_fk_setup(x->skeleton);
    return x;
  }();
  return f.get();
}

const Received* received(std::size_t frames) {
  static std::map<std::size_t, std::unique_ptr<Received>> cache;
  std::unique_ptr<Received>& r = cache[frames];
  if (r) return r.get();
  hanim::MotionFile m = hanim::load_motion(HANIM_BENCH_SOURCE_DIR "/samples/walk.bvh");
  if (!m.ok) return nullptr;
  const char* rep = std::getenv("HANIM_BENCH_REP");
  hanim::test::LivePoses live(hanim::resample(m.clip, 30), m.skeleton, rep ? rep : "paper30");
  if (!live.ok()) return nullptr;
  auto x = std::make_unique<Received>();
  while (x->poses.size() < frames)
    if (!live.next_block(x->poses)) return nullptr;
  x->poses.resize(frames);  // the next block's first frames are dropped (a gap: the recorder
                            // holds the frame before it, as when the client skips a lost block)
  for (int b = 0; b < kWarm + 1; ++b) {
    x->next.emplace_back();
    if (!live.next_block(x->next.back())) return nullptr;
  }
  r = std::move(x);
  return r.get();
}

// One frame drawn with a new block after the stream's first `frames` frames. `room`: the
// clip's vectors have room for the block, as a clip appended to block by block has but for the
// frame where one doubles (once per doubling of the stream's length); without it that frame's
// copy is timed too.
void frame_with_new_block(benchmark::State& state, std::size_t frames, bool room, int warm) {
  const Figure* fig = figure();
  const Received* base = received(frames);
  if (!fig || !base) {
    state.SkipWithError("cannot build the stream (samples/figure.wrl, samples/walk.bvh)");
    return;
  }
  // This repetition's own stream so far (not timed): the poses received one by one, as the
  // feeding thread adds them (so the recorder's vectors have grown as they do in hanim-view),
  // and the clip brought up to date once.
  std::mutex mu;
  hanim::view::StreamReception reception;
  for (const hanim::stream::Pose& p : base->poses) reception.add(p);
  hanim::view::StreamClipBuilder builder(fig->skeleton);
  hanim::Clip clip;
  bool streaming = true;
  if (!builder.update(reception, mu, clip, streaming)) {
    state.SkipWithError("the stream does not fit samples/figure.wrl");
    return;
  }
  if (room) {  // as the builder grows them (core::reserve_touched), pages mapped
    hanim::core::reserve_touched(clip.root_translation, clip.root_translation.size() + 1);
    hanim::core::reserve_touched(clip.rotations, clip.rotations.size() + 1);
    if (!clip.translations.empty())
      hanim::core::reserve_touched(clip.translations, clip.translations.size() + 1);
  }
  hanim::Pose pose = hanim::Pose::rest(fig->skeleton);
  std::vector<hanim::Mat4> model(fig->skeleton.joint_count());
  std::size_t block = 0;
  // What hanim-view does for a frame drawn: the block's poses arrive (the feeding thread), the
  // clip is brought up to date, the newest frame posed.
  const auto frame = [&] {
    {
      std::lock_guard<std::mutex> lock(mu);
      for (const hanim::stream::Pose& p : base->next[block % base->next.size()]) reception.add(p);
    }
    ++block;
    if (!builder.update(reception, mu, clip, streaming)) return false;
    hanim::sample_clip_frame(clip, clip.frame_count - 1, pose);
    static_cast<void>(hanim::compute_model_matrices(fig->setup, pose, model));
    benchmark::DoNotOptimize(model.data());
    benchmark::ClobberMemory();
    return true;
  };
  for (int w = 0; w < warm; ++w)
    if (!frame()) {
      state.SkipWithError("the update found no new frames");
      return;
    }
  // Page faults of the timed frame (memory touched for the first time: on the VMs measured
  // they cost microseconds each).
  rusage before{}, after{};
  getrusage(RUSAGE_THREAD, &before);
  for (auto _ : state)
    if (!frame()) {
      state.SkipWithError("the update found no new frames");
      return;
    }
  getrusage(RUSAGE_THREAD, &after);
  state.counters["frames_received"] = double(clip.frame_count);
  state.counters["minor_faults"] = double(after.ru_minflt - before.ru_minflt);
}

// Minute N of the stream (30 fps).
void BM_FrameWithNewBlock(benchmark::State& state) {
  frame_with_new_block(state, std::size_t(state.range(0)) * 60 * 30, true, kWarm);
}
BENCHMARK(BM_FrameWithNewBlock)
    ->ArgName("minute")
    ->Arg(1)
    ->Arg(30)
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

// The worst frame: the recorder's vectors are full (2^15 frames, 18.2 minutes) and the clip's
// have no room, so the block's frame copies both (timed without warm-up blocks, which would
// grow them first).
void BM_FrameWhenVectorsGrow(benchmark::State& state) {
  frame_with_new_block(state, std::size_t(state.range(0)), false, 0);
}
BENCHMARK(BM_FrameWhenVectorsGrow)
    ->ArgName("frames")
    ->Arg(32768 - 10)
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
