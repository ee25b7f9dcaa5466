// `hanim plan`: several clips as one scene on a link of a given rate. Per character, the keyed
// representation that fits the link with the lowest worst error over all characters; prints
// the budget, and with -o writes the scene (format version 5) as `hanim pack` does.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/net/catalog.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace hanim::cli {

namespace {

// The tolerances tried, in millimetres (keyed, error-bounded, 1 s blocks).
const double kLadder[] = {1, 2, 5, 10, 20, 50};

// The scene's stream against its characters' own streams side by side: per data packet a packet
// header (20) and the scene's header (9), per block about 5 bytes of block header in place of
// the 32 of a packet and block header alone; per definition 2 bytes (character, count).
double scene_extra_bytes(std::size_t characters, std::size_t blocks, std::size_t packets) {
  return 29.0 * double(packets) - 27.0 * double(blocks) + 2.0 * double(characters);
}

}  // namespace

int plan_command(int argc, char** argv) {
  std::vector<std::string> inputs;
  std::string out;
  double link_bps = 0, margin = 1.0, duration = 0, loop = 0;
  bool quiet = false;
  unsigned jobs = 0;
  CLI::App app{"", "hanim plan"};
  setup_app(app,
            "usage: hanim plan --link BPS CLIP... [-o DIR] [--margin M] [--duration S] "
            "[--loop S] [--jobs N] [--quiet]",
            "Plans a scene of several clips (BVH or VRML motions, CLIP i as character i) for a\n"
            "link of BPS bits per second: each clip is encoded keyed at the tolerances\n"
            "1 2 5 10 20 50 mm (1 s blocks at 30 fps, measured as 'hanim\n"
            "eval' does), and the plan is the lowest worst error W over the characters such\n"
            "that, each character taking its cheapest representation whose max error is at most\n"
            "W, the scene's bytes per second (definitions included, over the longest clip's\n"
            "duration) times M fit BPS / 8. Prints per character the tolerance, bytes per second\n"
            "and max error, then the budget. With -o DIR, writes the planned scene as 'hanim\n"
            "pack' does (one representation, 'plan').",
            "exit status: 0 a plan fits the link, 1 a clip did not load or nothing fits (the\n"
            "cheapest is printed), or DIR could not be written, 2 bad usage");
  app.add_option("CLIP", inputs, "motion files, one per character")->required()->type_name("");
  app.add_option("--link", link_bps, "the link's rate, bits per second (28800: a modem)")
      ->required()
      ->type_name("BPS")
      ->check(positive_number(1e12));
  app.add_option("--margin", margin, "the link's share kept free: rate x M must fit (default 1)")
      ->type_name("M")
      ->check(CLI::Range(1.0, 10.0));
  app.add_option("--duration", duration, "cut each motion to S seconds")
      ->type_name("S")
      ->check(positive_number());
  app.add_option("--loop", loop, "play each motion over and over to S seconds (as 'hanim pack')")
      ->type_name("S")
      ->check(positive_number(86400));
  app.add_option("-o", out, "write the planned scene into DIR")->type_name("DIR");
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_option("--jobs", jobs,
                 "clips encoded at once (default: one per core; each clip's keyed search uses\n"
                 "every core either way)")
      ->type_name("N")
      ->check(CLI::Range(1u, 256u));
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (inputs.size() > codec::kMaxCharacters) {
    std::fprintf(stderr, "hanim plan: at most %zu clips\n", codec::kMaxCharacters);
    return 2;
  }

  std::vector<net::RepresentationSpec> specs;
  for (const double t : kLadder)
    specs.push_back({"keyed-" + std::to_string(int(t)) + "mm", "keyed", t, 0});
  // Each clip alone, at every tolerance: its bytes per second and measured error. The clips are
  // encoded `jobs` at a time: each one's keyed blocks are searched on every core already, but
  // the rest of its trials (loading, resampling, measuring each representation) is one thread,
  // which the other clips overlap. The figures do not depend on the count.
  std::vector<net::StoredStream> clips(inputs.size());
  std::vector<std::string> errors(inputs.size());
  std::vector<char> loaded(inputs.size(), 0);
  {
    ProgressLine line(quiet);
    std::mutex mu;  // the progress line, from every worker
    std::atomic<std::size_t> next{0}, done{0};
    const auto work = [&] {
      for (std::size_t i; (i = next++) < inputs.size();) {
        loaded[i] = net::load_stored_scene({inputs[i]}, specs, duration, loop, clips[i], errors[i],
                                           [&](const net::StoreProgress& p) {
                                             const std::lock_guard<std::mutex> lock(mu);
                                             line.update(p, std::to_string(done.load()) + "/" +
                                                                std::to_string(inputs.size()) +
                                                                " clips done, " + inputs[i] + ": ");
                                           });
        ++done;
      }
    };
    if (jobs == 0) jobs = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    try {
      while (pool.size() + 1 < std::min<std::size_t>(jobs, inputs.size())) pool.emplace_back(work);
    } catch (const std::system_error&) {
      // Fewer threads to be had: those made and this one share the clips.
    }
    work();
    for (std::thread& t : pool) t.join();
  }
  double duration_s = 0;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (!loaded[i]) {
      std::fprintf(stderr, "%s: error: %s\n", inputs[i].c_str(), errors[i].c_str());
      return 1;
    }
    duration_s = std::max(duration_s, clips[i].duration_s);
  }
  const double budget = link_bps / 8 / margin;
  // A character's cheapest representation whose error is within w (its most accurate when none).
  auto pick = [&](const net::StoredStream& c, double w) {
    std::size_t best = c.reps.size();
    for (std::size_t r = 0; r < c.reps.size(); ++r) {
      const net::Representation& x = c.reps[r].info;
      if (x.max_error_mm >= 0 && x.max_error_mm <= w &&
          (best == c.reps.size() || x.bytes < c.reps[best].info.bytes))
        best = r;
    }
    return best == c.reps.size() ? std::size_t(0) : best;
  };
  // Candidate worst errors: every error measured; the lowest that fits is the plan.
  std::vector<double> worst;
  for (const net::StoredStream& c : clips)
    for (const net::StoredRepresentation& r : c.reps)
      if (r.info.max_error_mm >= 0) worst.push_back(r.info.max_error_mm);
  std::sort(worst.begin(), worst.end());
  auto rate_of = [&](double w, std::vector<std::size_t>& chosen) {
    chosen.clear();
    double bytes = 0;
    std::size_t blocks = 0, packets = 0;
    for (const net::StoredStream& c : clips) {
      chosen.push_back(pick(c, w));
      const net::Representation& x = c.reps[chosen.back()].info;
      bytes += double(x.bytes);
      blocks += x.blocks;
      packets = std::max<std::size_t>(packets, x.blocks);
    }
    bytes += scene_extra_bytes(clips.size(), blocks, packets);
    return bytes / std::max(1.0, duration_s);
  };
  std::vector<std::size_t> chosen;
  double w = worst.empty() ? 0 : worst.back(), rate = rate_of(w, chosen);
  bool fits = rate <= budget;
  for (const double cand : worst) {
    std::vector<std::size_t> c;
    const double r = rate_of(cand, c);
    if (r <= budget) {
      w = cand, rate = r, chosen = c, fits = true;
      break;
    }
  }
  std::printf("%-4s %-44s %9s %10s %12s\n", "char", "clip", "tolerance", "B/s alone",
              "max error mm");
  double planned_worst = 0;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const net::Representation& x = clips[i].reps[chosen[i]].info;
    planned_worst = std::max(planned_worst, x.max_error_mm);
    std::printf("%-4zu %-44s %6g mm %10.1f %12.3f\n", i, inputs[i].c_str(),
                specs[chosen[i]].tolerance_mm, x.bytes_per_s, x.max_error_mm);
  }
  std::printf(
      "budget: %.1f B/s of %.1f B/s (%g bit/s / 8 / margin %g), worst error %.3f mm, %zu "
      "characters, %.1f s%s\n",
      rate, budget, link_bps, margin, planned_worst, clips.size(), duration_s,
      fits ? "" : ": nothing fits; the cheapest shown");
  if (!fits) return 1;
  if (out.empty()) return 0;
  // The plan as one stream: each character's chosen representation, joined.
  std::vector<std::vector<std::uint8_t>> streams;
  for (std::size_t i = 0; i < clips.size(); ++i) streams.push_back(clips[i].reps[chosen[i]].bytes);
  auto joined = codec::join_streams(streams);
  if (!joined) {
    std::fprintf(stderr, "hanim plan: the clips do not join: %s\n",
                 std::string(codec::message_text(joined.error())).c_str());
    return 1;
  }
  net::StoredStream scene;
  scene.name = "plan";
  scene.duration_s = duration_s;
  scene.skeleton_bvh = clips[0].skeleton_bvh;
  for (const net::StoredStream& c : clips) scene.skeletons_bvh.push_back(c.skeleton_bvh);
  std::string error;
  // Written and read back, so the manifest's figures are the packed folder's own.
  net::StoredRepresentation rep;
  rep.bytes = std::move(joined->bytes);
  rep.info.id = rep.info.url = "plan";
  rep.info.mode = "keyed";
  rep.info.max_error_mm = planned_worst;
  scene.reps.push_back(std::move(rep));
  if (!net::write_packed(scene, out, error)) {
    std::fprintf(stderr, "hanim plan: error: %s\n", error.c_str());
    return 1;
  }
  net::StoredStream check;
  if (!net::load_stored_stream(out, {}, 0, check, error)) {
    std::fprintf(stderr, "hanim plan: error: %s\n", error.c_str());
    return 1;
  }
  check.reps[0].info.max_error_mm = planned_worst;
  check.reps[0].info.target = "plan: link=" + std::to_string(std::int64_t(link_bps));
  if (!net::write_packed(check, out, error)) {
    std::fprintf(stderr, "hanim plan: error: %s\n", error.c_str());
    return 1;
  }
  std::printf("wrote %s: representation 'plan', %.1f B/s\n", out.c_str(),
              check.reps[0].info.bytes_per_s);
  return 0;
}

}  // namespace hanim::cli
