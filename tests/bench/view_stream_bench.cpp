// hanim-view's work per frame drawn while a `hanim serve --live` stream plays, after the stream
// has run 1 minute and 30 minutes: the frame time must not grow with the stream's length.
//
// The stream is samples/walk.bvh at 30 fps replayed in a loop by the server's LiveStream, in one
// representation (paper30 by default: a block a second), its packets decoded by a
// codec::Decoder into one net::Pose per frame, as the client hands them out
// (tests/support/live_poses.hpp). One iteration is a frame drawn that has new data: the block's
// poses go into the StreamReception (what StreamFeed's thread does as they arrive), then
// StreamClipBuilder::update (Animator::update_from_stream) and the pose of the newest frame
// (sample_clip_frame and forward kinematics, as Animator::pose_at). Every repetition starts from
// a copy of the stream received so far and adds the same ten blocks, so the length stays
// "minute N" to within ten seconds.
//
// usage: hanim_view_stream_bench [--benchmark_repetitions=N] [google benchmark flags]
// Environment: HANIM_BENCH_REP (representation, default paper30).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/pose.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"
#include "live_poses.hpp"
#include "stream_clip.hpp"

namespace {

constexpr int kBlocksTimed = 10;

// A stream received for `minutes`, and the blocks that come next.
struct Received {
  hanim::view::StreamReception reception;
  std::unique_ptr<hanim::view::StreamClipBuilder> builder;
  hanim::Clip clip;
  std::vector<std::vector<hanim::net::Pose>> next;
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

const Received* received(int minutes) {
  static std::map<int, std::unique_ptr<Received>> cache;
  std::unique_ptr<Received>& r = cache[minutes];
  if (r) return r.get();
  const Figure* fig = figure();
  hanim::MotionFile m = hanim::load_motion(HANIM_BENCH_SOURCE_DIR "/samples/walk.bvh");
  if (!fig || !m.ok) return nullptr;
  const char* rep = std::getenv("HANIM_BENCH_REP");
  hanim::test::LivePoses live(hanim::resample(m.clip, 30), m.skeleton, rep ? rep : "paper30");
  if (!live.ok()) return nullptr;
  auto x = std::make_unique<Received>();
  x->builder = std::make_unique<hanim::view::StreamClipBuilder>(fig->skeleton);
  std::mutex mu;
  const std::size_t frames = std::size_t(minutes) * 60 * 30;
  std::vector<hanim::net::Pose> poses;
  while (x->reception.frames() < frames) {
    poses.clear();
    if (!live.next_block(poses)) return nullptr;
    for (const hanim::net::Pose& p : poses) x->reception.add(p);
  }
  bool streaming = false;
  if (!x->builder->update(x->reception, mu, x->clip, streaming)) return nullptr;
  for (int b = 0; b < kBlocksTimed; ++b) {
    x->next.emplace_back();
    if (!live.next_block(x->next.back())) return nullptr;
  }
  r = std::move(x);
  return r.get();
}

void BM_FrameWithNewBlock(benchmark::State& state) {
  const Figure* fig = figure();
  const Received* base = received(int(state.range(0)));
  if (!fig || !base) {
    state.SkipWithError("cannot build the stream (samples/figure.wrl, samples/walk.bvh)");
    return;
  }
  // This repetition's own copy of the stream so far (not timed).
  hanim::view::StreamReception reception = base->reception;
  hanim::view::StreamClipBuilder builder = *base->builder;
  hanim::Clip clip = base->clip;
  std::mutex mu;
  bool streaming = true;
  hanim::Pose pose = hanim::Pose::rest(fig->skeleton);
  std::vector<hanim::Mat4> model(fig->skeleton.joint_count());
  std::size_t block = 0;
  for (auto _ : state) {
    {
      std::lock_guard<std::mutex> lock(mu);
      for (const hanim::net::Pose& p : base->next[block % base->next.size()]) reception.add(p);
    }
    ++block;
    if (!builder.update(reception, mu, clip, streaming)) {
      state.SkipWithError("the update found no new frames");
      return;
    }
    hanim::sample_clip_frame(clip, clip.frame_count - 1, pose);
    static_cast<void>(hanim::compute_model_matrices(fig->setup, pose, model));
    benchmark::DoNotOptimize(model.data());
    benchmark::ClobberMemory();
  }
  state.counters["frames_received"] = double(clip.frame_count);
}
BENCHMARK(BM_FrameWithNewBlock)
    ->ArgName("minute")
    ->Arg(1)
    ->Arg(30)
    ->Iterations(kBlocksTimed)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
