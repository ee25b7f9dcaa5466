// Motion for hanim-view: the humanoid's skeleton, a clip on it (from a BVH or VRML file, a .hms
// stream file or a stream URL), and its frames as events into the humanoid's Joints for the
// runtime (world_run.cpp), which also runs the world's own interpolators.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <thread>

#include "hanim/core/file.hpp"
#include "hanim/hanim/characters.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/client.hpp"
#include "stream_clip.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {
bool ends_with(std::string s, const char* ext) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string e = ext;
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

void report(const Options& opt, const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds)
    if (!opt.quiet || d.severity == Severity::Error)
      std::fprintf(stderr, "%s\n", format(d).c_str());
}
}  // namespace

// A stream URL received on a thread: every decoded pose goes into the reception (a recorder, a
// clip of the stream's joints); the animator's builder converts it onto the humanoid as it grows.
struct StreamFeed {
  StreamFeed(net::ClientOptions o, const Skeleton& target)
      : client(o), limits{o.max_stream_s, o.max_stream_bytes}, reception(limits), builder(target) {}
  ~StreamFeed() {
    stop = true;
    if (thread.joinable()) thread.join();
    client.stop();
  }
  bool start(std::string& error) {
    if (!client.start(error)) return false;
    thread = std::thread([this] {
      net::Pose pose;
      while (!stop) {
        const net::PoseStatus st = client.next_frame(pose);
        if (st == net::PoseStatus::Ended) break;
        if (st != net::PoseStatus::Ok) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        std::lock_guard<std::mutex> lock(mu);
        if (!have_first) first_frame = pose.frame, have_first = true;
        last_frame = std::max(last_frame, pose.frame);
        representation = pose.representation;
        // A character new, or whose joints changed (its definition sent later, or redefined:
        // FORMAT.md 4.3): the drawing thread maps the humanoids again (take_map). Its frames go
        // on into the same reception, whose recorder matches channels by name.
        if (live.note(pose)) ++generation;
        stream::RecordStatus r = stream::RecordStatus::Added;
        if (pose.characters.empty()) {
          r = reception.add(pose);
        } else {
          // A scene: each character's frames in its own reception (character 0's in
          // `reception`). One that begins after the stream did holds its first frame from the
          // stream's first, so that every clip's frame 0 is the same time.
          for (const stream::CharacterPose& cp : pose.characters) {
            StreamReception* to = &reception;
            if (cp.character > 0) {
              std::unique_ptr<StreamReception>& o = others[cp.character];
              if (!o) o = std::make_unique<StreamReception>(limits);
              to = o.get();
            }
            const stream::Pose mine{pose.frame, cp.def, cp.values, pose.representation};
            if (to->frames() == 0 && pose.frame > first_frame) {
              stream::Pose held = mine;
              held.frame = first_frame;
              (void)to->add(held);
            }
            const stream::RecordStatus s = to->add(mine);
            if (cp.character == 0) r = s;
            count = std::max<std::size_t>(count, std::size_t(cp.character) + 1);
          }
        }
        // The clip's bound (the client's stream budget): what arrived so far is what plays.
        if (r == stream::RecordStatus::LimitReached || r == stream::RecordStatus::OutOfMemory)
          break;
      }
      std::lock_guard<std::mutex> lock(mu);
      reception.finish();
      for (std::unique_ptr<StreamReception>& r : others)
        if (r) r->finish();
    });
    return true;
  }
  // The stream's frames received so far (its timeline, whichever characters they move).
  std::size_t frames() {
    std::lock_guard<std::mutex> lock(mu);
    return have_first ? std::size_t(last_frame - first_frame + 1) : 0;
  }
  bool has_ended() {
    std::lock_guard<std::mutex> lock(mu);
    return reception.ended();
  }
  // The characters seen so far (1 until a scene's first frame with several arrives).
  std::size_t characters() {
    std::lock_guard<std::mutex> lock(mu);
    return count;
  }
  // Character c's frames: `reception` for 0. Null for a character not seen (see characters()); a
  // reception, once made, stays where it is for the feed's life.
  StreamReception* of(std::size_t c) {
    std::lock_guard<std::mutex> lock(mu);
    return c == 0 ? &reception : c < others.size() ? others[c].get() : nullptr;
  }
  // The characters received so far on the world's humanoids (LiveCharacters::map), when they
  // changed since `seen` (0: never mapped), which it then moves on. Nullopt when nothing
  // changed.
  std::optional<viewer::HumanoidMap> take_map(const Loaded& loaded, std::string_view file,
                                              std::uint64_t& seen) {
    std::lock_guard<std::mutex> lock(mu);
    if (seen == generation) return std::nullopt;
    seen = generation;
    return live.map(loaded, file);
  }
  net::StreamClient client;
  stream::RecorderLimits limits;
  std::thread thread;
  std::atomic<bool> stop{false};
  std::mutex mu;
  StreamReception reception;  // guarded by mu, as are all below but the builder
  std::array<std::unique_ptr<StreamReception>, 256> others;  // characters 1..254 of a scene
  std::size_t count = 1;
  bool have_first = false;
  std::uint64_t first_frame = 0, last_frame = 0;  // the stream's timeline received
  viewer::LiveCharacters live;                    // the characters as the frames brought them
  std::uint64_t generation = 0;                   // changes of `live` (note())
  std::string representation;
  StreamClipBuilder builder;  // the drawing thread's
};

bool Animator::update_from_stream() {
  if (!feed) return false;
  for (Other& o : others)
    if (StreamReception* r = feed->of(std::size_t(o.character));
        r && o.builder && o.builder->update(*r, feed->mu, o.motion.clip, o.motion.streaming))
      o.motion.active = o.motion.clip.frame_count > 0;
  StreamReception* r = feed->of(std::size_t(character));
  if (!r || !feed->builder.update(*r, feed->mu, clip, streaming)) return false;
  active = clip.frame_count > 0;
  return true;
}

void Animator::drive(WorldRun& run) {
  run.drive(skeleton);
  for (Other& o : others) {
    o.events.reset();
    if (run.runtime)
      o.events = std::make_unique<runtime::JointEvents>(*run.runtime, o.motion.skeleton);
  }
}

void Animator::post_all(double seconds, WorldRun& run) {
  if (run.joint_events) post_pose(seconds, *run.joint_events);
  for (Other& o : others)
    if (o.events && o.motion.active) o.motion.post_pose(seconds, *o.events);
}

std::string Animator::stream_status(double seconds) {
  if (!feed) return "";
  const net::ClientStats st = feed->client.stats();
  std::string rep;
  {
    std::lock_guard<std::mutex> lock(feed->mu);
    rep = feed->representation;
  }
  // What arrives, and whether it is chosen or forced; a forced one still on its way is named.
  std::string mode = " (auto)";
  if (feed->client.manifest().representations.empty())
    mode.clear();  // one representation's URL: nothing to choose
  else if (!st.forced.empty())
    mode = st.forced == rep ? " (forced)" : " (forcing " + st.forced + ")";
  // What arrives, not the adaptation's throughput estimate (a stream sent ahead in one burst
  // and a live one arriving at its own rate leave that at 0), over about 3 s: blocks come a
  // second or so apart, the title more often.
  const double now = now_seconds();
  received.emplace_back(now, st.bytes);
  while (received.size() > 2 && now - received[1].first >= 3) received.pop_front();
  const auto& [t0, b0] = received.front();
  const double kbits = now > t0 ? double(st.bytes - b0) * 8 / 1000 / (now - t0) : 0;
  char b[256];
  const double have = clip.frame_rate > 0 ? double(clip.frame_count) / clip.frame_rate : 0;
  std::snprintf(b, sizeof b, "  %s%s  %.1f kbit/s  buffer %.1f s  stalls %llu%s", rep.c_str(),
                mode.c_str(), kbits, std::max(0.0, have - seconds),
                static_cast<unsigned long long>(stalls),
                streaming && seconds >= have ? "  BUFFERING"
                : streaming                  ? ""
                                             : "  (ended)");
  // Why the client gave up (a hostile server, a budget reached): its specific message.
  return st.failed ? std::string(b) + "  failed: " + st.error : std::string(b);
}

void Animator::note_playback(double seconds) {
  if (!feed) return;
  const double have = clip.frame_rate > 0 ? double(clip.frame_count) / clip.frame_rate : 0;
  const bool dry = streaming && seconds >= have;
  if (dry && !stalled) ++stalls;
  stalled = dry;
}

bool Animator::choose_representation(int index, std::string& message) {
  if (!feed) {
    message = "no stream URL playing: no representation to choose";
    return false;
  }
  const std::vector<net::Representation> reps = feed->client.manifest().representations;
  if (reps.empty()) {
    message = "the stream URL names one representation: nothing to choose";
    return false;
  }
  if (index >= int(reps.size())) {
    message = "no representation " + std::to_string(index + 1) + " (the manifest lists " +
              std::to_string(reps.size()) + ")";
    return false;
  }
  if (feed->client.stats().ended) {
    message = "the stream has been received to its end: nothing to switch";
    return false;
  }
  const std::string id = index < 0 ? "" : reps[std::size_t(index)].id;
  if (!feed->client.set_representation(id, message)) return false;
  message = index < 0 ? "representation: automatic choice" : "representation " + id + " forced";
  return true;
}

namespace {
// What lies above humanoid h in the world (its parents' transforms): the renderer's own transform
// of its Humanoid node, less the humanoid's transform FK already applies (`setup`'s base).
Mat4 above_humanoid(const Loaded& loaded, std::size_t h, const FkSetup& setup) {
  std::vector<Mat4> transforms;
  render::compute_transforms(loaded.world, nullptr, transforms);
  Mat4 humanoid;
  if (!render::find_node_transform(loaded.world, transforms, loaded.humanoids[h].node, humanoid))
    return Mat4{};
  return mul_affine(humanoid, inverse_affine(setup.base));
}

std::string scene_description(const Options& opt, std::size_t characters, std::size_t humanoids) {
  std::string d = opt.motion;
  if (characters > 1)
    d += " (stream of " + std::to_string(characters) + " characters, on " +
         std::to_string(humanoids) + " humanoids)";
  return d;
}
}  // namespace

// A stream URL's characters, as its frames have brought them (StreamFeed::take_map), on the
// world's humanoids (hanim/characters.hpp): the primary (the Animator's own clip, feed->builder)
// and the others. The first time, the first humanoid that plays is the primary; afterwards it
// stays, and the others are those of the new mapping: one that played before goes on as it was,
// a new one starts from its rest pose with its Joint events in `run`'s runtime, if given.
// Diagnostics printed, once per mapping. False when no humanoid plays, or nothing changed since the
// last mapping.
bool map_stream(const Options& opt, const Loaded& loaded, Animator& a, WorldRun* run) {
  const bool before = a.mapped_generation != 0;
  std::optional<viewer::HumanoidMap> map = a.feed->take_map(loaded, opt.world, a.mapped_generation);
  if (!map) return false;
  report(opt, map->diagnostics);
  std::vector<Animator::Other> others;
  for (viewer::MappedHumanoid& m : map->humanoids) {
    if (!before && &m == &map->humanoids.front()) {
      a.humanoid = m.humanoid;
      a.character = m.character;
      a.skeleton = m.skeleton;
      a.feed->builder = StreamClipBuilder(m.skeleton);
      continue;
    }
    if (before && m.humanoid == a.humanoid && m.character == a.character) continue;
    const auto was = std::find_if(a.others.begin(), a.others.end(), [&](const Animator::Other& o) {
      return o.humanoid == m.humanoid && o.character == m.character;
    });
    if (was != a.others.end()) {
      others.push_back(std::move(*was));
      continue;
    }
    Animator::Other& o = others.emplace_back();
    o.humanoid = m.humanoid;
    o.character = m.character;
    o.builder = std::make_unique<StreamClipBuilder>(m.skeleton);
    o.motion.pose = Pose::rest(m.skeleton);
    o.motion.streaming = true;
    o.motion.skeleton = std::move(m.skeleton);
    o.above = above_humanoid(loaded, o.humanoid, make_fk_setup(o.motion.skeleton));
    if (run && run->runtime)
      o.events = std::make_unique<runtime::JointEvents>(*run->runtime, o.motion.skeleton);
  }
  a.others = std::move(others);
  a.description = scene_description(opt, a.feed->characters(), a.others.size() + 1);
  if (before && !opt.quiet)
    std::fprintf(stderr, "hanim-view: the stream's characters changed: now on %zu humanoids\n",
                 a.others.size() + 1);
  return !map->humanoids.empty();
}

bool follow_characters(const Options& opt, const Loaded& loaded, Animator& a, WorldRun& run) {
  if (!a.feed || a.mapped_generation == 0) return false;
  const std::uint64_t seen = a.mapped_generation;
  (void)map_stream(opt, loaded, a, &run);  // false also when the new mapping plays no humanoid
  return a.mapped_generation != seen;
}

int prepare_motion(const Options& opt, const Loaded& loaded, Animator& a) {
  a = {};
  // Without a motion the figure is the world's: its TimeSensors and interpolators run in the
  // runtime (WorldRun), as VRML97 says, not as a clip.
  if (opt.motion.empty()) return 0;
  std::string note;  // for the "playing" line only (the title shows the live state)
  if (!loaded.humanoid) {
    std::fprintf(stderr, "hanim-view: '%s' has no humanoid to move\n", opt.world.c_str());
    return 1;
  }
  std::string unused;  // the world has a humanoid: said above
  if (!viewer::humanoid_skeleton(loaded, a.skeleton, unused)) return 1;
  const Skeleton& s = a.skeleton;

  if (opt.motion.rfind("http://", 0) == 0) {
    net::ClientOptions o;
    o.url = opt.motion;
    o.lead_s = 10;  // as far ahead as the server allows: headless frames come from the buffer
    o.representation = opt.representation;
    a.feed = std::make_shared<StreamFeed>(o, s);
    std::string error;
    if (!a.feed->start(error)) {
      std::fprintf(stderr, "hanim-view: %s\n", error.c_str());
      return 1;
    }
    if (!opt.representation.empty() && a.feed->client.manifest().representations.empty()) {
      std::fprintf(stderr,
                   "hanim-view: --representation needs a manifest URL (.../manifest.json); %s "
                   "is one representation\n",
                   opt.motion.c_str());
      return 1;
    }
    // The first block, or the client giving up (it retries a refused connection with back-off).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (!a.feed->client.wait_started(50)) {
      const net::ClientStats st = a.feed->client.stats();
      if (st.failed || std::chrono::steady_clock::now() > give_up) {
        std::fprintf(stderr, "hanim-view: no motion from %s %s\n", opt.motion.c_str(),
                     st.failed ? ("(" + st.error + ")").c_str()
                               : "within 15 s (no server there, or nothing sent)");
        return 1;
      }
    }
    if (opt.headless) {
      // Frame N shows time N / fps whatever the network does: wait until every frame asked
      // for has arrived (or the stream has ended).
      const double rate = a.feed->client.frame_rate() > 0 ? a.feed->client.frame_rate() : 30;
      const std::size_t need =
          std::size_t(std::ceil((opt.frames_given ? opt.last_frame : 0) / opt.fps * rate)) + 1;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
      while (a.feed->frames() < need && !a.feed->has_ended() &&
             std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } else {
      while (a.feed->frames() == 0 && !a.feed->has_ended())
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!map_stream(opt, loaded, a, nullptr)) {
      std::fprintf(stderr, "hanim-view: the stream %s does not fit the humanoid of '%s'\n",
                   opt.motion.c_str(), opt.world.c_str());
      return 1;
    }
    a.setup = make_fk_setup(s);  // update_from_stream() below needs the skeleton only
    if (!a.update_from_stream()) {
      std::fprintf(stderr, "hanim-view: the stream %s does not fit the humanoid of '%s'\n",
                   opt.motion.c_str(), opt.world.c_str());
      return 1;
    }
    if (!opt.representation.empty()) {
      // What arrived, not the option echoed: forced from the first request, it is the one.
      std::lock_guard<std::mutex> lock(a.feed->mu);
      note = " (representation " + a.feed->representation + ", forced)";
    }
  } else if (ends_with(opt.motion, ".hms")) {
    std::vector<std::uint8_t> bytes;
    std::string why;
    if (core::read_regular_file(opt.motion, bytes, why) != core::ReadFileStatus::Ok) {
      std::fprintf(stderr, "%s: error: cannot read file: %s\n", opt.motion.c_str(), why.c_str());
      return 1;
    }
    // Every humanoid the world gives a character of the stream (one, for a stream of one).
    viewer::SceneMotion m = viewer::scene_motion(bytes, loaded, opt.world);
    for (const codec::StreamError& e : m.stream_errors)
      if (!opt.quiet)
        std::fprintf(stderr, "%s: %s at byte %llu\n", opt.motion.c_str(),
                     std::string(codec::message_text(e.code)).c_str(),
                     static_cast<unsigned long long>(e.offset));
    report(opt, m.diagnostics);
    if (m.playing.empty()) {
      std::fprintf(stderr, "hanim-view: the stream '%s' does not fit the humanoid of '%s'\n",
                   opt.motion.c_str(), opt.world.c_str());
      return 1;
    }
    for (std::size_t k = 0; k < m.playing.size(); ++k) {
      viewer::HumanoidMotion& p = m.playing[k];
      if (k == 0) {
        a.humanoid = p.humanoid;
        a.character = p.character;
        a.skeleton = std::move(p.skeleton);
        a.clip = std::move(p.motion.clip);
        continue;
      }
      Animator::Other o;
      o.humanoid = p.humanoid;
      o.character = p.character;
      o.motion.skeleton = std::move(p.skeleton);
      o.motion.clip = std::move(p.motion.clip);
      o.motion.pose = Pose::rest(o.motion.skeleton);
      o.motion.active = o.motion.clip.frame_count > 0;
      a.others.push_back(std::move(o));
    }
    a.description = opt.motion + " (stream)";
    if (m.characters > 1)
      a.description = opt.motion + " (stream of " + std::to_string(m.characters) +
                      " characters, on " + std::to_string(m.playing.size()) + " humanoids)";
    // What the stream costs on the wire on average (definition packet included), for the title.
    if (a.clip.frame_count > 0 && a.clip.frame_rate > 0)
      a.stream_bits_per_second =
          double(bytes.size()) * 8 / (double(a.clip.frame_count) / a.clip.frame_rate);
  } else {
    // A motion file is one character, character 0: the humanoid the world names for it (else
    // the first).
    const std::vector<std::size_t> hs = map_characters(loaded.humanoids, 1).humanoids_of(0);
    if (!hs.empty() && hs[0] != 0) {
      std::string unused_error;
      if (!viewer::humanoid_skeleton(loaded, hs[0], a.skeleton, unused_error)) return 1;
      a.humanoid = hs[0];
    }
    MotionOptions mo;
    mo.clip = opt.clip;
    mo.frame_rate = opt.fps;
    MotionFile m = load_motion(opt.motion, mo);
    report(opt, m.diagnostics);
    if (!m.ok) return 1;
    viewer::MotionOnSkeleton r = viewer::retarget_motion(m.skeleton, m.clip, s);
    if (!opt.quiet) report(opt, r.diagnostics);
    if (!r.ok) return 1;
    a.clip = std::move(r.clip);
    a.description = opt.motion + " (rig " + r.rig + ")";
  }
  a.setup = make_fk_setup(s);
  a.pose = Pose::rest(s);
  // What lies above the humanoid in the world, and above a scene's other humanoids, for
  // --follow's travel.
  a.above = above_humanoid(loaded, a.humanoid, a.setup);
  for (Animator::Other& o : a.others)
    o.above = above_humanoid(loaded, o.humanoid, make_fk_setup(o.motion.skeleton));
  a.active = a.clip.frame_count > 0;
  if (a.active && !opt.quiet)
    std::fprintf(stderr, "hanim-view: playing %s%s: %zu frames at %g fps\n", a.description.c_str(),
                 note.c_str(), a.clip.frame_count, a.clip.frame_rate);
  return 0;
}

namespace {
// How far motion m's root is across the floor (x, z) at `seconds` from where the world's file
// stands it, `above` being the world's transform above its Humanoid node.
Vec3 travel(const viewer::Motion& m, const Mat4& above, double seconds) {
  // Where the figure is now, in the world, relative to where the file stands it (the camera was
  // placed for that): a clip that starts away from it, e.g. a live stream joined mid-walk, is
  // still centred. When the clip loops the figure goes back, and so does the camera.
  const Vec3 rest = m.skeleton.rest.empty() ? m.clip.root_translation.front()
                                            : m.skeleton.rest.front().translation;
  const Vec3 d = transform_point(above, m.clip.root_translation[m.frame_at(seconds)]) -
                 transform_point(above, rest);
  return {d.x, 0, d.z};
}
}  // namespace

Vec3 Animator::travel_at(double seconds) const {
  // Several humanoids (a scene): the mean of their travels, which keeps the group in view.
  Vec3 sum{};
  std::size_t n = 0;
  if (clip.frame_count > 0) sum = travel(*this, above, seconds), n = 1;
  for (const Other& o : others)
    if (o.motion.clip.frame_count > 0) sum = sum + travel(o.motion, o.above, seconds), ++n;
  return n ? sum / float(n) : Vec3{};
}

}  // namespace hanim::view
