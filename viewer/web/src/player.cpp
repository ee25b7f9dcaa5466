// The web player's module: a C API the element (hanim-player.js) calls through the emscripten
// module. One Player draws one world on one canvas (a WebGL 2 context), posed by a motion given
// whole (a BVH or .hms file the page fetched) or by a stream played through the shared client
// logic (stream::ClientCore) with the page's fetch() as its transport, the world's own VRML97
// runtime running beside it, as hanim-view runs it.
//
// Every call that can fail returns 0 on success and non-zero otherwise, with hp_message() the
// reason (the last failing call's, or the last load's diagnostics). Nothing throws across the
// API; the strings returned stay valid until the next call on the same player.
//
// hanim-view's headless path is followed step for step, through the same GL-free viewer core
// (hanim/viewer/: world.hpp, motion.hpp, run.hpp), so a frame at time t is the frame hanim-view
// --headless draws at t: the world parsed and flattened, uploaded, the humanoid's motion
// retargeted onto its skeleton (a scene's characters each onto the humanoid the world names for
// it, hanim/characters.hpp), each frame's pose posted into its Joints as events
// (runtime::JointEvents) and the runtime's changes carried into the drawing
// (render::WorldUpdater). What is the page's own: files from memory, fetch() as the stream's
// transport, the WebGL 2 context, and messages instead of printing.
#include <GLES3/gl3.h>
#include <emscripten/emscripten.h>
#include <emscripten/html5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/format.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/characters.hpp"
#include "hanim/render/camera.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/text.hpp"
#if __has_include("hanim/render/webgl.hpp")
#include "hanim/render/webgl.hpp"
#endif
#include "hanim/stream/client_core.hpp"
#include "hanim/stream/transport.hpp"
#include "hanim/viewer/motion.hpp"
#include "hanim/viewer/run.hpp"
#include "hanim/viewer/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "hanim/vrml/resolver.hpp"

#define HANIM_API extern "C" EMSCRIPTEN_KEEPALIVE

namespace {

using namespace hanim;

// Files the page fetched, by URL as the world names them (relative to the world's own URL).
class MemoryFiles {
 public:
  void add(std::string url, std::string bytes) { files_[std::move(url)] = std::move(bytes); }
  vrml::ResolveResult operator()(std::string_view url, std::string_view base) const {
    vrml::ResolveResult r;
    const std::string path = join(std::string(vrml::split_fragment(url).first), base);
    r.url = path;
    if (vrml::is_network_url(path) && files_.find(path) == files_.end()) {
      r.error = vrml::ErrorCode::NetworkDisabled;
      r.detail = "not fetched by the page";
      return r;
    }
    const auto it = files_.find(path);
    if (it == files_.end()) {
      r.error = vrml::ErrorCode::FileNotFound;
      r.detail = "the page did not fetch it";
      return r;
    }
    r.stream = vrml::make_memory_stream(it->second);
    return r;
  }
  // `url` relative to the directory of `base`, with "." and ".." segments resolved.
  static std::string join(const std::string& url, std::string_view base) {
    std::string path = url;
    if (!base.empty() && url.find("://") == std::string::npos && (url.empty() || url[0] != '/')) {
      const std::size_t slash = base.rfind('/');
      if (slash != std::string_view::npos) path = std::string(base.substr(0, slash + 1)) + url;
    }
    std::vector<std::string> parts;
    std::string prefix;
    if (const std::size_t scheme = path.find("://"); scheme != std::string::npos) {
      const std::size_t host_end = path.find('/', scheme + 3);
      prefix = path.substr(0, host_end == std::string::npos ? path.size() : host_end);
      path = host_end == std::string::npos ? "" : path.substr(host_end);
    }
    const bool absolute = !path.empty() && path[0] == '/';
    std::size_t i = 0;
    while (i <= path.size()) {
      const std::size_t j = std::min(path.find('/', i), path.size());
      const std::string seg = path.substr(i, j - i);
      if (seg == "..") {
        if (!parts.empty() && parts.back() != "..")
          parts.pop_back();
        else if (!absolute)
          parts.push_back(seg);
      } else if (!seg.empty() && seg != ".") {
        parts.push_back(seg);
      }
      i = j + 1;
    }
    std::string out = prefix + (absolute ? "/" : "");
    for (std::size_t k = 0; k < parts.size(); ++k) out += (k ? "/" : "") + parts[k];
    return out;
  }

 private:
  std::map<std::string, std::string, std::less<>> files_;
};

struct Player;

// The page's fetch() as the stream client's transport: start() and cancel() call the element's
// transport on the module (hanim-player.js, Module.hanimTransport), which reports back through
// hp_stream_headers / hp_stream_bytes / hp_stream_finish. Both return at once (fetch is async),
// so neither calls back into the core, as transport.hpp requires.
EM_JS(void, hp_js_fetch_start, (Player * p, double id, const char* url), {
  if (Module.hanimTransport) Module.hanimTransport.start(p, id, UTF8ToString(url));
});
EM_JS(void, hp_js_fetch_cancel, (Player * p, double id), {
  if (Module.hanimTransport) Module.hanimTransport.cancel(p, id);
});

class FetchTransport final : public stream::Transport {
 public:
  explicit FetchTransport(Player* p) : p_(p) {}
  void start(const stream::TransportRequest& r) override {
    hp_js_fetch_start(p_, double(r.id), r.url.c_str());
  }
  void cancel(std::uint64_t id) override { hp_js_fetch_cancel(p_, double(id)); }

 private:
  Player* p_;
};

// A stream read through the shared client logic (hp_stream_open): the core, its transport, and
// the playback clock that takes one frame from it per frame period.
// What a stream's recorder may hold in the page's memory (a wasm heap of at most 2 GiB, shared
// with everything else): 64 MiB, over an hour of the sample humanoid at 30 frames/s.
constexpr stream::RecorderLimits kRecordLimits{6 * 3600, std::size_t{64} << 20};

struct CoreStream {
  std::unique_ptr<FetchTransport> transport;
  std::unique_ptr<stream::ClientCore> core;
  double next_due = -1;  // when the next frame is due (-1: at the next tick)
  double started = 0;
  std::uint64_t played = 0;  // frames taken (Ok)
  bool pose_new = false;     // a frame taken, not yet posted into the Joints
  stream::PoseStatus status = stream::PoseStatus::Waiting;
  // Every frame played, kept to be looped once the stream has ended (Player::loop), as
  // hanim-view loops a stream it has received whole. Bounded (kRecordLimits): a longer stream
  // loops what was kept.
  stream::PoseRecorder recorded{kRecordLimits};
  bool looping = false;   // ended: Player::motion's clip (the recorded frames) plays, looped
  double loop_from = -1;  // the world time the loop's frame 0 showed at (-1: the next frame)
  // Its characters as its frames bring them: mapped onto the world's humanoids at the first
  // frame, and again when one first plays or its joints change (map_live).
  viewer::LiveCharacters characters;
  bool mapped = false;            // the characters put on the world's humanoids
  std::uint64_t mappings = 0;     // times they were (1 for a stream whose characters never change)
  std::uint64_t first_frame = 0;  // the timestamp of the first frame played
  std::string mapping;  // what the latest mapping said (hp_stream_stats), empty when all is well
};

// A humanoid beside the first one that a scene's character moves (a stream of several
// characters, format version 5, on a world of several humanoids: hanim/characters.hpp's map,
// as hanim-view's Animator::Other): its character's clip or latest pose, and its own Joint events.
// All follow the player's one clock.
struct Other {
  viewer::Motion motion;
  std::size_t humanoid = 0;  // in LoadedWorld::humanoids
  int character = 0;
  std::unique_ptr<runtime::JointEvents> events;
  stream::PoseRecorder recorded{kRecordLimits};  // a stream's frames of this character (loop)
  bool pose_new = false;
};

struct Player {
  EMSCRIPTEN_WEBGL_CONTEXT_HANDLE context = 0;
  std::unique_ptr<render::Renderer> renderer;
  int width = 0, height = 0;
  std::string message;
  std::string json;
  MemoryFiles files;

  // The world and its runtime (the viewer core's, as hanim-view holds them).
  std::string world_url;
  viewer::LoadedWorld loaded;
  bool has_world = false;    // parsed and flattened
  bool uploaded = false;     // and on the GPU (hp_attach)
  viewer::RunningWorld run;  // after `loaded`: it ends before the scene it runs on
  double run_time = -1;      // the runtime's last timestamp (-1: none since start_runtime)

  // The camera: the world's (its first Viewpoint) until the page moves it.
  render::Camera camera;
  Vec3 target;

  // The motion (the viewer core's, as hanim-view's Animator): a whole file's clip, or a stream's
  // latest pose.
  viewer::Motion motion;
  std::size_t humanoid = 0;          // the humanoid `motion` moves (in LoadedWorld::humanoids)
  int character = 0;                 // the character it plays (a scene's)
  std::vector<Other> others;         // a scene's other humanoids that play
  bool moving = false;               // a motion (file or stream) drives the humanoid's Joints
  std::unique_ptr<CoreStream> live;  // destroyed before the rest: it calls nothing on exit
  // At the motion's end: play it again (hanim-view's way, the default), or hold the last pose.
  bool loop = true;
  std::size_t frames_drawn = 0;
};

float aspect_of(const Player& p) {
  return p.height > 0 ? float(p.width) / float(p.height) : 1.0f;
}

// The point the camera orbits (window.cpp's orbit_target): the centre of the geometry, moved onto
// the view axis at its distance, so the first drag from a Viewpoint does not jump.
Vec3 orbit_target(const render::Camera& c, const render::Bounds& b) {
  if (b.empty()) return c.position + rotate(c.orientation, Vec3{0, 0, -10});
  const Vec3 forward = rotate(c.orientation, Vec3{0, 0, -1});
  const float d = std::max(dot(b.center() - c.position, forward), 1e-3f);
  return c.position + forward * d;
}

void reset_camera(Player& p) {
  p.camera = p.renderer->default_camera(aspect_of(p));
  p.target = orbit_target(p.camera, p.renderer->bounds());
}

// The Joint eventIns of every humanoid that plays resolved in the runtime (Animator::drive), each
// motion's next frame posted anew.
void drive(Player& p) {
  p.motion.posted_frame = SIZE_MAX;
  if (p.moving) p.run.drive(p.motion.skeleton);
  for (Other& o : p.others) {
    o.events.reset();
    o.motion.posted_frame = SIZE_MAX;
    if (p.run.runtime && p.moving)
      o.events = std::make_unique<runtime::JointEvents>(*p.run.runtime, o.motion.skeleton);
  }
}

// The runtime from the world's load (WorldRun::start), no events yet.
void start_runtime(Player& p) {
  for (Other& o : p.others) o.events.reset();  // before the runtime they post into ends
  p.run.start_runtime(
      *p.loaded.parsed.scene, p.loaded.world, 30,
      [&p](std::string_view url, std::string_view base) { return p.files(url, base); },
      p.loaded.world_options);
  p.run_time = -1;
  drive(p);
}

// One timestamp of the world at `seconds` (headless.cpp's step): the motion's frame posted into
// the Joints, the cascade, a newly bound Viewpoint as the camera, the changes into the World and
// the renderer's copy.
void advance(Player& p, double seconds) {
  if (!p.run.runtime) return;
  if (seconds < p.run_time) start_runtime(p);  // back in time: the world from its load again
  const bool load = p.run_time < 0;
  // Every humanoid that plays (the first, `motion`, and a scene's others), on one clock.
  const auto post = [&](viewer::Motion& m, runtime::JointEvents* events, bool& pose_new) {
    if (!events) return;
    if (!p.live) {
      m.post_pose(seconds, *events);
    } else if (p.live->looping) {
      // The ended stream's frames again, from the first, one clip period after another.
      m.post_pose(seconds - p.live->loop_from, *events);
    } else if (pose_new) {
      // The stream's latest frame (hp_stream_tick took it from the core), posted once.
      pose_new = false;
      events->post(m.pose);
    }
  };
  if (p.live && p.live->looping && (p.live->loop_from < 0 || seconds < p.live->loop_from))
    p.live->loop_from = seconds;
  bool unused = false;
  post(p.motion, p.run.joint_events.get(), p.live ? p.live->pose_new : unused);
  for (Other& o : p.others) post(o.motion, o.events.get(), o.pose_new);
  p.run.runtime->advance(seconds);
  p.run_time = seconds;
  if (load)
    p.run.loaded_at();  // the load's binding: the camera chosen at load stands
  else if (p.run.binds_changed())
    p.run.bound_viewpoint(p.loaded.world, p.camera);
  switch (p.run.apply_changes(p.loaded.world)) {
    case viewer::RunningWorld::Change::None:
      break;
    case viewer::RunningWorld::Change::Drawn:
      if (render::Status s = p.renderer->update_state(p.loaded.world); !s)
        p.message = render::format(s);
      break;
    case viewer::RunningWorld::Change::Structure: {
      // Nodes put into node-valued fields (a Script's addChildren): the World built again.
      render::World next;
      render::Status s = p.run.rebuild(p.loaded, next);
      if (s) s = p.renderer->upload(next);
      if (!s) {
        p.message = render::format(s);
        break;
      }
      p.loaded.world = std::move(next);
      p.run.rebuilt(p.loaded);
      break;
    }
  }
  if (!load) p.run.moved_viewpoint(p.loaded.world, p.camera);  // the bound Viewpoint changed
}

bool make_current(Player& p) {
  return emscripten_webgl_make_context_current(p.context) == EMSCRIPTEN_RESULT_SUCCESS;
}

// The world loaded to the GPU (the player has its renderer), the world's camera from it. 0, or 1
// with the message.
int upload(Player& p) {
  if (!p.has_world || p.uploaded) return 0;
  if (render::Status s = p.renderer->upload(p.loaded.world); !s) {
    p.message = render::format(s);
    return 1;
  }
  p.loaded.world.meshes.clear();  // on the GPU now; no picking yet
  p.loaded.world.meshes.shrink_to_fit();
  p.uploaded = true;
  reset_camera(p);
  return 0;
}

// A motion put on the humanoid (viewer::retarget_motion, stream_motion) takes the place of the
// one playing; the world's runtime starts from its load again.
int take_motion(Player& p, viewer::MotionOnSkeleton&& m, const std::string& what) {
  if (!m.ok) {
    p.message = what + ": " + m.error;
    for (const Diagnostic& d : m.diagnostics) p.message += "\n" + format(d);
    return 1;
  }
  p.motion.clip = std::move(m.clip);
  p.motion.pose = Pose::rest(p.motion.skeleton);
  p.motion.loop = p.loop;
  p.motion.active = p.moving = p.motion.clip.frame_count > 0;
  p.motion.description = what;
  start_runtime(p);
  if (!p.moving) return 1;
  // Damage is skipped (the decoder resynchronises on the next packet) and said.
  if (m.stream_errors.empty()) return 0;
  p.message = what + ": damaged stream, " + std::to_string(m.stream_errors.size()) + " problem(s):";
  for (const codec::StreamError& e : m.stream_errors)
    p.message +=
        "\n  " + std::string(codec::message_text(e.code)) + " at byte " + std::to_string(e.offset);
  return 2;
}

// The diagnostics, one a line after a newline each (format()), for the message.
std::string lines(const std::vector<Diagnostic>& ds) {
  std::string s;
  for (const Diagnostic& d : ds) s += "\n" + format(d);
  return s;
}

std::string damage_text(const std::vector<codec::StreamError>& errors) {
  std::string s = "damaged stream, " + std::to_string(errors.size()) + " problem(s):";
  for (const codec::StreamError& e : errors)
    s += "\n  " + std::string(codec::message_text(e.code)) + " at byte " + std::to_string(e.offset);
  return s;
}

// A whole .hms stream on the world's humanoids, as hanim-view plays a file (viewer::scene_motion):
// every humanoid the world gives a character of the stream (hanim/characters.hpp), the first of
// them `motion`, the rest `others`; one humanoid for a stream of one. 0; 2 when it plays with
// something to say (the mapping's and the retarget's diagnostics, damage skipped: the message
// lists them); 1 when no humanoid can play it.
int take_stream(Player& p, std::span<const std::uint8_t> bytes, const std::string& what) {
  viewer::SceneMotion sm = viewer::scene_motion(bytes, p.loaded, p.world_url);
  std::string notes = lines(sm.diagnostics);
  if (!sm.stream_errors.empty()) notes += "\n" + damage_text(sm.stream_errors);
  if (sm.playing.empty()) {
    p.message = what + ": the stream does not fit the humanoid" + notes;
    return 1;
  }
  p.others.clear();
  for (std::size_t k = 0; k < sm.playing.size(); ++k) {
    viewer::HumanoidMotion& h = sm.playing[k];
    viewer::Motion& m = k == 0 ? p.motion : p.others.emplace_back().motion;
    if (k == 0) {
      p.humanoid = h.humanoid;
      p.character = h.character;
    } else {
      p.others.back().humanoid = h.humanoid;
      p.others.back().character = h.character;
    }
    m.skeleton = std::move(h.skeleton);
    m.clip = std::move(h.motion.clip);
    m.pose = Pose::rest(m.skeleton);
    m.loop = p.loop;
    m.active = m.clip.frame_count > 0;
  }
  p.moving = p.motion.active;
  p.motion.description = what;
  if (sm.characters > 1)
    p.motion.description += " (stream of " + std::to_string(sm.characters) + " characters, on " +
                            std::to_string(sm.playing.size()) + " humanoids)";
  start_runtime(p);
  if (!p.moving) return 1;
  if (notes.empty()) return 0;
  p.message = what + ":" + notes;
  return 2;
}

// Character `c`'s frame of a stream's pose: the pose itself for a stream of one character. False
// when the pose has none of it (its block lost).
bool character_pose(const stream::Pose& pose, int c, stream::Pose& out) {
  if (pose.characters.empty()) {
    if (c != 0) return false;
    out = pose;
    return true;
  }
  for (const stream::CharacterPose& cp : pose.characters)
    if (cp.character == c) {
      out = stream::Pose{pose.frame, cp.def, cp.values, pose.representation};
      return true;
    }
  return false;
}

// A character that starts to play after the stream did (its definition sent later): its first
// frame, `pose`'s, recorded at the stream's first frame too, so that the loop of an ended stream
// (recorded_motion of each) keeps every character on the stream's one timeline, as hanim-view's
// receptions do.
void hold_from_start(const CoreStream& s, const stream::Pose& pose, int c,
                     stream::PoseRecorder& to) {
  stream::Pose mine;
  if (pose.frame <= s.first_frame || !character_pose(pose, c, mine)) return;
  mine.frame = s.first_frame;
  (void)to.add(mine);
}

// A stream's characters, as its frames have brought them (CoreStream::characters), on the world's
// humanoids (hanim-view's map_stream, through the same hanim/characters.hpp): mapped at the first
// frame, and again when a character first plays or its joints change (its definition sent later
// or redefined: FORMAT.md 4.3), each humanoid driven from the next tick. A humanoid that played
// before goes on as it was (its recorded frames: the recorder matches channels by name) and the
// first humanoid that plays stays `motion`. What the mapping says is kept for the page
// (CoreStream::mapping), the latest mapping's, so that it is said once per change, not per frame.
// Nothing changes when no humanoid can play (the frames then do not fit `motion`, which stands
// still).
void map_live(Player& p, const stream::Pose& pose) {
  CoreStream& s = *p.live;
  const bool before = s.mapped;
  s.mapped = true;
  ++s.mappings;
  viewer::HumanoidMap map = s.characters.map(p.loaded, p.world_url);
  s.mapping = lines(map.diagnostics);
  if (!s.mapping.empty()) s.mapping.erase(0, 1);  // its first newline
  if (map.humanoids.empty()) return;
  // The humanoid `motion` played before, if it still plays the same character; else the first.
  auto primary = map.humanoids.begin();
  for (auto h = map.humanoids.begin(); before && h != map.humanoids.end(); ++h)
    if (h->humanoid == p.humanoid && h->character == p.character) primary = h;
  const bool kept = before && primary->humanoid == p.humanoid && primary->character == p.character;
  if (!kept) {
    p.humanoid = primary->humanoid;
    p.character = primary->character;
    p.motion.skeleton = std::move(primary->skeleton);
    p.motion.pose = Pose::rest(p.motion.skeleton);
    p.motion.loop = p.loop;
    s.recorded = stream::PoseRecorder(kRecordLimits);  // its frames from here
    hold_from_start(s, pose, p.character, s.recorded);
  }
  std::vector<Other> others;
  for (auto h = map.humanoids.begin(); h != map.humanoids.end(); ++h) {
    if (h == primary) continue;
    const auto was = std::find_if(p.others.begin(), p.others.end(), [&](const Other& o) {
      return o.humanoid == h->humanoid && o.character == h->character;
    });
    if (was != p.others.end()) {
      others.push_back(std::move(*was));
      continue;
    }
    Other& o = others.emplace_back();
    o.humanoid = h->humanoid;
    o.character = h->character;
    o.motion.skeleton = std::move(h->skeleton);
    o.motion.pose = Pose::rest(o.motion.skeleton);
    o.motion.loop = p.loop;
    hold_from_start(s, pose, o.character, o.recorded);
  }
  for (Other& o : p.others) o.events.reset();
  p.others = std::move(others);
  drive(p);  // the runtime goes on: only the Joints it is given change
}

int prepare_skeleton(Player& p) {
  if (!p.has_world) {
    p.message = "no world loaded";
    return 1;
  }
  if (!p.loaded.humanoid) {
    p.message = "the world '" + p.world_url + "' has no humanoid to move";
    return 1;
  }
  if (p.motion.skeleton.joint_count() == 0 &&
      !viewer::humanoid_skeleton(p.loaded, p.motion.skeleton, p.message))
    return 1;
  return 0;
}

template <class F>
int guarded(Player* p, F&& f) {
  if (!p) return 1;
  try {
    return f(*p);
  } catch (const std::bad_alloc&) {
    p->message = "out of memory";
  } catch (const std::exception& e) {
    p->message = e.what();
  }
  return 1;
}

}  // namespace

// A player with no world and no canvas yet: the world and the motion can be loaded (parsed,
// flattened, retargeted: no GL) while the page's first WebGL context starts, which on software GL
// takes longest of all (docs/PERFORMANCE.md); hp_attach then gives it its canvas. The caller owns
// it (hp_destroy). Null only when memory runs out.
HANIM_API Player* hp_new() {
  return new (std::nothrow) Player();
}

// Gives the player its canvas: `selector` (a CSS selector, e.g. "#id"), width x height pixels, in
// a WebGL 2 context of its own, and uploads the world loaded so far. `preserve`: keep the drawing
// buffer after a frame is shown (so the page can read pixels back, at some cost). 0, or 1 with
// the message when WebGL 2, the shaders or the upload fail (or it has a canvas already).
HANIM_API int hp_attach(Player* p, const char* selector, int width, int height, int preserve) {
  return guarded(p, [&](Player& pl) {
    if (pl.renderer) {
      pl.message = "the player has its canvas already";
      return 1;
    }
    EmscriptenWebGLContextAttributes attrs;
    emscripten_webgl_init_context_attributes(&attrs);
    attrs.majorVersion = 2;
    attrs.minorVersion = 0;
    attrs.alpha = false;
    attrs.depth = true;
    attrs.antialias = false;  // as hanim-view --headless (1 sample): the same pixels
    attrs.preserveDrawingBuffer = preserve != 0;
    // The renderer uses WebGL 2's core only. emscripten's default enables every extension the
    // context offers, one synchronous round trip to the GPU process each: about 65 waits, 200
    // of the 300 ms this call took before the first frame (docs/PERFORMANCE.md, first frame).
    attrs.enableExtensionsByDefault = false;
    const EMSCRIPTEN_WEBGL_CONTEXT_HANDLE ctx = emscripten_webgl_create_context(selector, &attrs);
    if (ctx <= 0) {
      pl.message = "this browser gives no WebGL 2 context";
      return 1;
    }
    pl.context = ctx;
    EM_ASM(performance.mark("hanim-attach-context"));
    pl.width = width;
    pl.height = height;
    if (!make_current(pl)) {
      pl.message = "the WebGL 2 context cannot be made current";
      return 1;
    }
    render::Status status;
#if __has_include("hanim/render/webgl.hpp")
    // render's own table of the WebGL 2 functions it uses (links no more of emscripten's GL).
    pl.renderer = render::Renderer::create(render::webgl_proc_resolver(), status);
#else
    pl.renderer = render::Renderer::create(
        [](const char* name) {
          return reinterpret_cast<render::GlFunction>(emscripten_webgl_get_proc_address(name));
        },
        status);
#endif
    if (!pl.renderer) {
      pl.message = render::format(status);
      return 1;
    }
    EM_ASM(performance.mark("hanim-attach-programs"));
#if !__has_include("hanim/render/webgl.hpp")
    // The stand-in renderer (cmake/render.cmake) only; render's web build does this itself. An
    // unskinned mesh leaves mesh.vert's `uvec4 a_joints` (location 4) without an array, so it
    // reads the generic attribute value, a float vec4 until set: desktop GL does not mind, WebGL 2
    // refuses the draw ("vertex shader input type does not match"). It is context state: set once.
    glVertexAttribI4ui(4, 0, 0, 0, 0);
#endif
    return upload(pl);
  });
}

HANIM_API void hp_destroy(Player* p) {
  if (!p) return;
  const EMSCRIPTEN_WEBGL_CONTEXT_HANDLE ctx = p->context;
  if (ctx > 0) make_current(*p);
  delete p;  // the renderer frees its GL objects in its context
  if (ctx > 0) emscripten_webgl_destroy_context(ctx);
}

HANIM_API const char* hp_message(Player* p) {
  return p ? p->message.c_str() : "";
}

// A file the world refers to (an Inline, EXTERNPROTO, texture or Script), fetched by the page,
// under the URL the world's own URL and its reference resolve to.
HANIM_API int hp_add_file(Player* p, const char* url, const std::uint8_t* bytes, int size) {
  return guarded(p, [&](Player& pl) {
    pl.files.add(url, std::string(reinterpret_cast<const char*>(bytes), std::size_t(size)));
    return 0;
  });
}

// A font file for Text (one of the DejaVu files the page fetched from beside the script, e.g.
// "DejaVuSerif.ttf"), written into the module's font directory, /fonts (render's
// HANIM_RENDER_FONT_DIR in viewer/web/cmake/freetype.cmake), where Text finds it by name; before
// the world that needs it is loaded. 0, or 1 with the message (a name with a '/', a write that
// failed).
HANIM_API int hp_add_font(Player* p, const char* name, const std::uint8_t* bytes, int size) {
  return guarded(p, [&](Player& pl) {
    const std::string n = name;
    if (n.empty() || n.find('/') != std::string::npos || n[0] == '.') {
      pl.message = "font '" + n + "': not a file name";
      return 1;
    }
    ::mkdir("/fonts", 0755);  // exists after the first font
    const std::string path = "/fonts/" + n;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    const std::size_t want = std::size_t(std::max(size, 0));
    const bool ok = f && std::fwrite(bytes, 1, want, f) == want;
    if (f && std::fclose(f) != 0) {
      pl.message = "font '" + n + "' cannot be written";
      return 1;
    }
    if (!ok) {
      pl.message = "font '" + n + "' cannot be written";
      return 1;
    }
    // Faces looked for before (and not found) are looked for again.
    render::TextFonts::reset_system();
    return 0;
  });
}

// Parses the world `url` (its bytes: plain VRML, gzip already inflated by the page), flattens
// it, starts its runtime, and uploads it when the player has its canvas (else hp_attach does).
// 0 when it can be drawn; 2 when it can, with errors read past (the message lists them, as
// hanim-view prints them); 1 when nothing could be read or it cannot be drawn.
HANIM_API int hp_load_world(Player* p, const char* url, const std::uint8_t* bytes, int size) {
  return guarded(p, [&](Player& pl) {
    if (pl.renderer) make_current(pl);
    pl.has_world = false;
    pl.uploaded = false;
    pl.live.reset();
    pl.others.clear();  // their Joint events post into the runtime
    pl.run.end();
    pl.motion = {};
    pl.humanoid = 0;
    pl.character = 0;
    pl.moving = false;
    pl.message.clear();
    pl.world_url = url;
    const std::string text(reinterpret_cast<const char*>(bytes), std::size_t(size));
    if (text.size() >= 2 && std::uint8_t(text[0]) == 0x1f && std::uint8_t(text[1]) == 0x8b) {
      pl.message = pl.world_url + ": gzip bytes: the page inflates them first";
      return 1;
    }
    vrml::ParseOptions po;
    po.resolver = [&pl](std::string_view u, std::string_view base) { return pl.files(u, base); };
    vrml::ParseResult& parsed = pl.loaded.parsed;
    parsed = vrml::parse_string(text, pl.world_url, po);
    std::string diagnostics;
    for (const vrml::Diagnostic& d : parsed.diagnostics) diagnostics += vrml::format(d) + "\n";
    if (!viewer::parse_usable(parsed) || (!parsed.ok() && parsed.scene->roots().empty())) {
      pl.message = "cannot load '" + pl.world_url + "'\n" + diagnostics;
      return 1;
    }
    render::WorldOptions wo;
    wo.resolver = po.resolver;
    wo.threads = 1;  // no threads in this module
    if (render::Status s = viewer::build_loaded_world(pl.loaded, wo); !s) {
      pl.message = render::format(s);
      return 1;
    }
    for (const render::WorldWarning& w : pl.loaded.world.warnings) diagnostics += w.message + "\n";
    pl.has_world = true;
    if (pl.renderer && upload(pl) != 0) {
      pl.has_world = false;
      return 1;
    }
    start_runtime(pl);
    pl.message = diagnostics;
    if (parsed.ok()) return 0;
    pl.message =
        "drawing what was read of '" + pl.world_url + "' despite the errors:\n" + diagnostics;
    return 2;
  });
}

// The humanoid's motion from a whole file the page fetched: BVH text, or a .hms stream (by its
// magic). Replaces the motion playing. 1 (message) when it cannot be read or does not fit; 2 when
// a stream plays with damaged packets skipped (the message lists them).
HANIM_API int hp_load_motion(Player* p, const char* url, const std::uint8_t* bytes, int size) {
  return guarded(p, [&](Player& pl) {
    pl.motion.skeleton = {};  // a scene's first humanoid may have been another
    if (const int r = prepare_skeleton(pl); r != 0) return r;
    pl.live.reset();
    const std::span<const std::uint8_t> in(bytes, std::size_t(size));
    const bool hms = in.size() >= codec::kMagic.size() &&
                     std::equal(codec::kMagic.begin(), codec::kMagic.end(), in.begin());
    if (hms || std::string_view(url).ends_with(".hms"))
      return take_stream(pl, in, std::string(url) + " (stream)");
    // A motion file is one character, character 0: the humanoid the world names for it (else
    // the first), as hanim-view plays it.
    for (Other& o : pl.others) o.events.reset();
    pl.others.clear();
    pl.character = 0;
    pl.humanoid = 0;
    if (const std::vector<std::size_t> hs = map_characters(pl.loaded.humanoids, 1).humanoids_of(0);
        !hs.empty() && hs[0] != 0) {
      if (!viewer::humanoid_skeleton(pl.loaded, hs[0], pl.motion.skeleton, pl.message)) return 1;
      pl.humanoid = hs[0];
    }
    BvhReadResult r =
        read_bvh(std::string_view(reinterpret_cast<const char*>(bytes), in.size()), url);
    if (!r.ok) {
      pl.message = std::string("cannot read the motion '") + url + "'";
      for (const Diagnostic& d : r.diagnostics) pl.message += "\n" + format(d);
      return 1;
    }
    return take_motion(
        pl,
        viewer::retarget_motion(r.document.skeleton, bvh_to_clip(r.document), pl.motion.skeleton),
        url);
  });
}

// The canvas's drawing size, pixels.
HANIM_API void hp_resize(Player* p, int width, int height) {
  if (!p || width <= 0 || height <= 0) return;
  p->width = width;
  p->height = height;
}

// Camera moves from the page's pointer: orbit by pixels dragged, pan by pixels, zoom by a factor
// (< 1 nearer), and back to the world's own camera.
HANIM_API void hp_orbit(Player* p, double dx, double dy) {
  if (!p || !p->uploaded) return;
  p->camera = render::orbit(p->camera, p->target, float(-dx * 0.01), float(-dy * 0.01));
}
HANIM_API void hp_pan(Player* p, double dx, double dy) {
  if (!p || !p->uploaded) return;
  const float scale = std::max(length(p->target - p->camera.position), 0.01f);
  p->camera = render::pan(p->camera, p->target, float(dx) * scale, float(dy) * scale, p->height);
}
HANIM_API void hp_zoom(Player* p, double factor) {
  if (!p || !p->uploaded || !(factor > 0)) return;
  p->camera = render::dolly(p->camera, p->target, float(factor));
}
HANIM_API void hp_reset_camera(Player* p) {
  if (p && p->uploaded) reset_camera(*p);
}

// Draws the world at `seconds` of world time (the motion's frame then, the runtime advanced to
// it) into the canvas. Time going back starts the world's runtime from its load again, so the
// same time always draws the same picture. 0, or 1 with the message.
HANIM_API int hp_frame(Player* p, double seconds) {
  return guarded(p, [&](Player& pl) {
    if (!pl.uploaded) {
      pl.message = pl.has_world ? "no canvas (hp_attach)" : "no world loaded";
      return 1;
    }
    make_current(pl);
    advance(pl, seconds);
    render::DrawParams params;
    params.width = pl.width;
    params.height = pl.height;
    params.camera = pl.camera;
    if (render::Status s = pl.renderer->draw(params); !s) {
      pl.message = render::format(s);
      return 1;
    }
    ++pl.frames_drawn;
    return 0;
  });
}

// A stream through the shared client logic (stream::ClientCore), fetch() its transport: the
// jitter buffer, the adaptive choice of representation, reconnects from the last timestamp and
// the stats are the desktop client's. `url`: a manifest (its body `manifest`, fetched by the
// page) or one representation's .hms URL (manifest ignored); `representation`: forced, or ""
// for the automatic choice. `now`: performance.now() in seconds, as every call below takes it.
// 1 with the message when the manifest is refused or the humanoid cannot move.
HANIM_API int hp_stream_open(Player* p, const char* url, const char* manifest,
                             const char* representation, double now) {
  return guarded(p, [&](Player& pl) {
    pl.motion.skeleton = {};  // a scene's first humanoid may have been another
    if (const int r = prepare_skeleton(pl); r != 0) return r;
    pl.live.reset();
    for (Other& o : pl.others) o.events.reset();
    pl.others.clear();  // a scene's humanoids are mapped at its first frame (map_live)
    pl.character = 0;
    pl.humanoid = 0;
    auto live = std::make_unique<CoreStream>();
    live->transport = std::make_unique<FetchTransport>(&pl);
    stream::ClientOptions o;
    o.url = url;
    o.representation = representation;
    // A page gives up sooner than the desktop (9 connections, up to ~50 s on a stalling
    // server): 3 connections in a row that bring nothing, then the element's message.
    o.max_reconnects = 2;
    live->core = std::make_unique<stream::ClientCore>(o, *live->transport);
    live->started = now;
    std::string error;
    if (!live->core->start(now, manifest, error)) {
      pl.message = error;
      return 1;
    }
    pl.live = std::move(live);
    pl.motion.clip = {};
    pl.motion.pose = Pose::rest(pl.motion.skeleton);
    pl.motion.active = false;
    pl.moving = true;
    pl.motion.description = std::string(url) + " (stream)";
    start_runtime(pl);
    return 0;
  });
}

// The transport's reports for request `id` (a double: JS numbers): the head, each chunk of the
// body, and its end (`code` 0: the server ended it; else a stream::ClientErrorCode, e.g.
// ConnectionCut, with the browser's `text`). hp_stream_bytes returns whether the core wants more
// now: the page's reader pauses while it is 0 (hp_stream_wants says when to go on).
// `stream_ended`: the response's Hanim-Stream-Ended field is 1 (a block route's 404 at the end of
// a live stream that ended; the page reads it same-origin, or where the server exposes it).
// `epoch`: its Hanim-Epoch field (a live long response's run, so that the core tells an origin's
// restart from a stall), empty when absent or not exposed.
HANIM_API void hp_stream_headers(Player* p, double id, double now, int status, double head_bytes,
                                 double retry_after_s, const char* location, int stream_ended,
                                 const char* epoch) {
  if (!p || !p->live) return;
  stream::ResponseHead h;
  h.status = status;
  h.bytes = std::uint64_t(std::max(0.0, head_bytes));
  h.retry_after_s = retry_after_s;
  h.location = location ? location : "";
  h.stream_ended = stream_ended != 0;
  h.epoch = epoch ? epoch : "";
  guarded(p, [&](Player& pl) {
    pl.live->core->on_headers(std::uint64_t(id), now, h);
    return 0;
  });
}
HANIM_API int hp_stream_bytes(Player* p, double id, double now, const std::uint8_t* bytes,
                              int size) {
  if (!p || !p->live) return 0;
  guarded(p, [&](Player& pl) {
    pl.live->core->on_bytes(std::uint64_t(id), now, {bytes, std::size_t(std::max(size, 0))});
    return 0;
  });
  return p->live->core->live(std::uint64_t(id)) && p->live->core->wants_bytes() ? 1 : 0;
}
HANIM_API void hp_stream_finish(Player* p, double id, double now, int code, const char* text) {
  if (!p || !p->live) return;
  stream::TransportEnd e;
  e.code = stream::ClientErrorCode(code);
  e.text = text ? text : "";
  guarded(p, [&](Player& pl) {
    // The bytes that came before the end are decoded first, so that a reconnect after a cut
    // resumes after the last block they brought (the core resumes after the last block it
    // decoded). Bounded: what is pending is under the core's 64 KiB pause, or waits for room.
    stream::ClientCore& core = *pl.live->core;
    for (int i = 0; i < 64 && core.live(std::uint64_t(id)); ++i)
      if (!core.pump(now, 64).more) break;
    core.on_end(std::uint64_t(id), now, e);
    return 0;
  });
}
// 1 while request `id` is live and the core wants its bytes; 0 to pause; -1 when it is no
// longer live (the reader stops).
HANIM_API int hp_stream_wants(Player* p, double id) {
  if (!p || !p->live || !p->live->core->live(std::uint64_t(id))) return -1;
  return p->live->core->wants_bytes() ? 1 : 0;
}

// Per animation frame (and on a timer while paused): bounded decoding (64 steps), the core's
// timers, and, when `playing`, the frames due by `now` taken from the jitter buffer (one per
// frame period; the latest is posed by the next hp_frame). Returns the status of the last
// next_frame (0 Ok, 1 Buffering, 2 Waiting, 3 Ended), plus 16 when decoding work is left that
// could be done now (call again soon); -1 with no stream.
HANIM_API int hp_stream_tick(Player* p, double now, int playing) {
  if (!p || !p->live) return -1;
  CoreStream& s = *p->live;
  bool more = false;
  const int r = guarded(p, [&](Player& pl) {
    more = s.core->pump(now, 64).more;
    if (!playing) {
      s.next_due = -1;
      return 0;
    }
    const double rate = s.core->frame_rate();
    const double period = rate > 0 ? 1 / rate : 1.0 / 30;
    if (s.next_due < 0 || now - s.next_due > 0.25) s.next_due = now;  // (re)started, or late
    if (s.looping) return 0;
    stream::Pose pose;
    bool took = false;
    stream::Pose mine;  // one character's frame
    while (s.next_due <= now) {
      s.status = s.core->next_frame(now, pose);
      if (s.status != stream::PoseStatus::Ok) break;
      s.next_due += period;
      ++s.played;
      took = true;
      if (s.played == 1) s.first_frame = pose.frame;
      if (s.characters.note(pose))
        map_live(pl, pose);  // the first frame, or a character new or changed
      // Refused past the limits (or for memory): the loop is what was kept.
      if (character_pose(pose, pl.character, mine)) (void)s.recorded.add(mine);
      for (Other& o : pl.others)
        if (character_pose(pose, o.character, mine)) (void)o.recorded.add(mine);
    }
    if (s.status == stream::PoseStatus::Ended && pl.loop && s.recorded.frames() > 0) {
      viewer::MotionOnSkeleton m = viewer::recorded_motion(s.recorded, pl.motion.skeleton);
      if (m.ok && m.clip.frame_count > 0) {
        pl.motion.clip = std::move(m.clip);
        pl.motion.active = true;
        pl.motion.loop = true;
        pl.motion.posted_frame = SIZE_MAX;
        s.looping = true;
        s.loop_from = -1;
        s.recorded = stream::PoseRecorder(kRecordLimits);  // the clip holds the frames now
        // A scene's other humanoids loop their own character's frames, on the same clock.
        for (Other& o : pl.others) {
          viewer::MotionOnSkeleton om = viewer::recorded_motion(o.recorded, o.motion.skeleton);
          o.recorded = stream::PoseRecorder(kRecordLimits);
          if (!om.ok) continue;  // its last pose holds
          o.motion.clip = std::move(om.clip);
          o.motion.active = o.motion.clip.frame_count > 0;
          o.motion.loop = true;
          o.motion.posted_frame = SIZE_MAX;
        }
        return 0;
      }
    }
    if (s.status != stream::PoseStatus::Ok) s.next_due = now + period;  // the clock waits
    if (!took) return 0;
    // The latest frame onto each humanoid that plays, the way a .hms file is played.
    for (Other& o : pl.others)
      if (character_pose(pose, o.character, mine) &&
          viewer::stream_pose(mine, o.motion.skeleton, o.motion.pose))
        o.pose_new = true;
    if (!character_pose(pose, pl.character, mine) ||
        !viewer::stream_pose(mine, pl.motion.skeleton, pl.motion.pose))
      return 0;
    s.pose_new = true;
    return 0;
  });
  (void)r;
  return int(s.status) + (more ? 16 : 0);
}

// When hp_stream_tick must next run at the latest (the core's wake_at, seconds; -1: none).
HANIM_API double hp_stream_wake_at(Player* p) {
  if (!p || !p->live) return -1;
  const double w = p->live->core->wake_at();
  return std::isfinite(w) ? w : -1;
}

// At the motion's end (a file's clip, or a stream once it has ended): `on` plays it again from
// its start, as hanim-view does (the default); 0 holds the last pose. Takes effect at once.
HANIM_API void hp_set_loop(Player* p, int on) {
  if (!p) return;
  p->loop = on != 0;
  p->motion.loop = p->loop;  // a stream looping already then holds the loop's last frame
  for (Other& o : p->others) o.motion.loop = p->loop;  // a scene's other humanoids alike
}

// Forces representation `id` of the manifest, or "auto" (or "") for the automatic choice; the
// stream goes on from the frame after the last block received. 1 with the message when refused.
HANIM_API int hp_stream_set_representation(Player* p, const char* id, double now) {
  return guarded(p, [&](Player& pl) {
    if (!pl.live) {
      pl.message = "no stream";
      return 1;
    }
    std::string want = id;
    if (want == "auto") want.clear();
    std::string error;
    if (!pl.live->core->set_representation(now, want, error)) {
      pl.message = error;
      return 1;
    }
    return 0;
  });
}

namespace {
std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (std::uint8_t(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", unsigned(std::uint8_t(c)));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}
}  // namespace

// The core's ClientStats for the overlay, as JSON: representation (the one requested now),
// forced, kbits (the throughput estimate), rate_kbits (the representation's own), buffer
// (seconds received ahead of the frame shown: estimated from the body bytes and the
// representation's rate, as ClientStats has no buffer level), stalls, stall_ms, bytes, blocks,
// switches, reconnects, damaged, damage, startup_ms, played, status, ended, failed, looping (the
// ended stream's frames play again), error, code, mapped (a scene's characters put on the
// humanoids, at its first frame), mappings (how many times: again when a character first plays
// or its joints change, map_live) and mapping (what hanim/characters.hpp's map said the last
// time, one diagnostic a line; empty when all is well).
HANIM_API const char* hp_stream_stats(Player* p, double now) {
  if (!p) return "{}";
  if (!p->live) return "{}";
  const CoreStream& s = *p->live;
  const stream::ClientStats st = s.core->stats(now);
  double rate = 0;
  for (const stream::Representation& r : s.core->manifest().representations)
    if (r.id == st.requested) rate = r.bytes_per_s;
  const double fps = s.core->frame_rate();
  const double played_s = fps > 0 ? double(s.played) / fps : 0;
  const double buffer = rate > 0 ? std::max(0.0, double(st.bytes) / rate - played_s) : 0;
  std::string j =
      "{\"representation\":" + json_string(st.requested) + ",\"forced\":" + json_string(st.forced);
  char b[512];
  std::snprintf(
      b, sizeof b,
      ",\"kbits\":%.3f,\"rate_kbits\":%.3f,\"buffer\":%.3f,\"stalls\":%llu,"
      "\"stall_ms\":%.1f,\"bytes\":%llu,\"blocks\":%llu,\"switches\":%llu,"
      "\"reconnects\":%llu,\"damaged\":%llu,\"startup_ms\":%.1f,\"played\":%llu,"
      "\"status\":%d,\"ended\":%s,\"failed\":%s,\"looping\":%s,",
      st.throughput_bytes_per_s * 8 / 1000, rate * 8 / 1000, buffer,
      static_cast<unsigned long long>(st.stalls), st.stall_ms,
      static_cast<unsigned long long>(st.bytes), static_cast<unsigned long long>(st.blocks),
      static_cast<unsigned long long>(st.switches), static_cast<unsigned long long>(st.reconnects),
      static_cast<unsigned long long>(st.damaged), st.startup_ms,
      static_cast<unsigned long long>(s.played), int(s.status), st.ended ? "true" : "false",
      st.failed ? "true" : "false", s.looping ? "true" : "false");
  j += b;
  j += "\"damage\":" + json_string(st.damage) + ",\"error\":" + json_string(st.error) +
       ",\"code\":" + json_string(stream::code_name(st.error_code)) +
       ",\"mapped\":" + (s.mapped ? "true" : "false") +
       ",\"mappings\":" + std::to_string(s.mappings) + ",\"mapping\":" + json_string(s.mapping) +
       "}";
  p->json = j;
  return p->json.c_str();
}

// The player's state for the overlay, as JSON: {"frames":N,"fps":F,"duration":S,"drawn":N,
// "humanoid":B,"humanoids":N,"playing":[H,...],"characters":[C,...],"motion":"..."}: the world's
// humanoids, and those that play (their indices in file order) with the character each plays.
HANIM_API const char* hp_status(Player* p) {
  if (!p) return "{}";
  char b[256];
  std::snprintf(b, sizeof b,
                "{\"frames\":%zu,\"fps\":%g,\"duration\":%g,\"drawn\":%zu,"
                "\"humanoid\":%s,\"humanoids\":%zu,",
                p->motion.clip.frame_count, p->motion.clip.frame_rate,
                p->motion.clip.frame_rate > 0
                    ? double(p->motion.clip.frame_count) / p->motion.clip.frame_rate
                    : 0.0,
                p->frames_drawn, p->loaded.humanoid ? "true" : "false", p->loaded.humanoids.size());
  std::string playing, characters;
  if (p->moving) {
    playing = std::to_string(p->humanoid);
    characters = std::to_string(p->character);
    for (const Other& o : p->others) {
      playing += "," + std::to_string(o.humanoid);
      characters += "," + std::to_string(o.character);
    }
  }
  p->json = std::string(b) + "\"playing\":[" + playing + "],\"characters\":[" + characters +
            "],\"motion\":" + json_string(p->motion.description) + "}";
  return p->json.c_str();
}

// Where the world's Scripts run from the next world (or motion) loaded on: `page` 1, the page's
// own JavaScript engine (runtime::make_page_engine: fast, but not pre-empted, so with no CPU or
// memory limit, and with the page's powers); 0, Duktape in this module (the sandbox of
// hanim-view: CPU and memory limits per script, no access to the page). The player's default
// is Duktape; the element chooses (hanim-player.js, the scripts attribute).
HANIM_API void hp_set_scripts(Player* p, int page) {
  if (!p) return;
  p->run.make_engine = page ? &runtime::make_page_engine : nullptr;
}

// The runtime's diagnostics from number `from` on (a Script's exception, timeout or memory, a
// cascade cut, a link refused: hanim-view prints the same), as JSON:
// {"count":N,"new":[{"code":"script-exception","text":"...","detail":"..."}, ...]}, `count`
// being the number so far (the next `from`). Empty without a runtime.
HANIM_API const char* hp_runtime_diagnostics(Player* p, int from) {
  if (!p) return "{\"count\":0,\"new\":[]}";
  const auto* ds = p->run.runtime ? &p->run.runtime->diagnostics() : nullptr;
  const std::size_t n = ds ? ds->size() : 0;
  std::string j = "{\"count\":" + std::to_string(n) + ",\"new\":[";
  for (std::size_t i = std::size_t(std::max(from, 0)); i < n; ++i) {
    const runtime::RuntimeDiagnostic& d = (*ds)[i];
    if (j.back() == '}') j += ',';
    j += "{\"code\":" + json_string(runtime::code_name(d.code)) +
         ",\"text\":" + json_string(runtime::message_text(d.code)) +
         ",\"detail\":" + json_string(d.detail) + "}";
  }
  p->json = j + "]}";
  return p->json.c_str();
}
