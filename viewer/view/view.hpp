// hanim-view internals: options, the loaded world, and the two ways to show it.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "hanim/render/world_update.hpp"
#include "hanim/runtime/joint_events.hpp"
#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "hanim/viewer/motion.hpp"
#include "hanim/viewer/run.hpp"
#include "hanim/viewer/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "stream_clip.hpp"

namespace hanim::view {

enum class CameraChoice { Viewpoint, Frame, Humanoid };

struct Options {
  std::string world;
  std::string motion;  // BVH, VRML world or .hms stream file, stream URL; "" none
  // With a motion: the VRML animation (TimeSensor DEF name) of that file to play. Without: a
  // TimeSensor of the world to start at load (WorldRun).
  std::string clip;
  std::string representation;  // a manifest URL as motion: play this representation (forced)
  bool headless = false;
  int width = 640, height = 480;
  std::string out;  // headless: file, or a %d pattern with frames
  bool frames_given = false;
  int first_frame = 0, last_frame = 0;  // inclusive
  double fps = 30;
  std::string contact_sheet;
  int columns = 0;
  CameraChoice camera = CameraChoice::Viewpoint;
  bool skeleton = false;
  bool follow = false;   // the camera keeps pace with the humanoid's root across the floor
  int samples = 0;       // 0: 1 headless (fast, exact goldens), 4 in a window
  float line_width = 2;  // IndexedLineSet lines, pixels (render::DrawParams::line_width)
  std::string text;  // --text: "texture" or "outline" (WorldOptions::text_rendering), "" default
  std::string screenshot;  // window mode
  bool strict = false, quiet = false, timing = false;
  std::vector<std::string> allow;
  std::string events;  // --events FILE: the pointer (and keys) over time
};

// One line of an --events file: at `time` (world seconds), the pointer at (x, y) pixels from the
// top left of the view, moved there, or its button pressed or released there; or a navigation
// key pressed and released (Key: held for one world step), pressed (KeyDown) or released.
struct InputEvent {
  enum class Kind : std::uint8_t { Move, Press, Release, Key, KeyDown, KeyUp } kind = Kind::Move;
  double time = 0;
  float x = 0, y = 0;
  std::string key;
  int line = 0;
};

// Reads an --events file: one event a line, "TIME move X Y", "TIME press X Y", "TIME release X
// Y", or "TIME key|keydown|keyup NAME" with a navigation key's name (navigation_key); '#' starts a
// comment; times never go back. False with `error` (FILE:LINE: what) for anything else.
bool read_events(const std::string& path, std::vector<InputEvent>& out, std::string& error);

// NavigationInfo (6.29) as the viewer follows it: the first NavigationInfo's first type it knows
// (EXAMINE, WALK, FLY, NONE; "ANY" alone is EXAMINE), speed and avatarSize. Without one, the
// spec's defaults (WALK). The mouse orbits in every mode but NONE; WALK and FLY move the eye by
// the navigation keys at `speed` m/s.
struct Navigation {
  enum class Mode : std::uint8_t { Examine, Walk, Fly, None };
  Mode mode = Mode::Walk;
  float speed = 1;  // m/s, as the file gives it (6.29: 0 stops the keys' motion)
  float avatar_radius = 0.25f, avatar_height = 1.6f, step_height = 0.75f;
};
[[nodiscard]] Navigation read_navigation(const vrml::Scene& scene);  // the first one's
[[nodiscard]] Navigation read_navigation(const vrml::Node* info, const vrml::InstanceFrame* frame);
[[nodiscard]] std::string_view mode_name(Navigation::Mode mode);

// The navigation keys held: Up/Down forward and back, Left/Right turn (1 rad/s), PageUp/PageDown
// up and down (FLY).
struct NavigationKeys {
  bool forward = false, back = false, left = false, right = false, up = false, down = false;
  [[nodiscard]] bool any() const { return forward || back || left || right || up || down; }
};
// The flag of key `name` ("Up", "Down", "Left", "Right", "PageUp", "PageDown"); null for others.
[[nodiscard]] bool* navigation_key(NavigationKeys& keys, std::string_view name);
[[nodiscard]] bool navigation_key(std::string_view name);

// Moves `camera` for `seconds` with `keys` held, as `nav` says, against the drawn geometry of
// `world` (posed by `transforms`, from compute_transforms; `lod_levels` as drawn): WALK keeps
// the eye avatar_height above the ground under it while it moves (gravity and terrain
// following: a rise up to step_height is climbed) and does not move closer than avatar_radius to
// geometry ahead (collision), FLY collides but has no gravity, EXAMINE and NONE do not move.
// Needs the World's meshes (pick.hpp). True when the camera moved.
bool navigate(const Navigation& nav, const NavigationKeys& keys, double seconds,
              const render::World& world, const std::vector<Mat4>& transforms,
              const std::vector<int>* lod_levels, render::Camera& camera);

// Parses argv into `opt`. Returns -1 to go on, or the exit status to stop with (0 after --help,
// 2 after a usage error; both already printed).
int parse_options(int argc, char** argv, Options& opt);

// The world as parsed and flattened, plus the humanoid if there is one (the viewer core's).
using Loaded = viewer::LoadedWorld;

// The directories files may be read from: opt.allow and the world's own directory.
std::vector<std::string> world_roots(const Options& opt);

// Whether a node of `scene`, or of a world one of its Inlines loaded (which the runtime runs
// too), is of a type `is` takes.
bool any_node(const vrml::Scene& scene, bool (*is)(const vrml::Node& n));

// Parses and flattens opt.world, printing diagnostics and warnings (unless quiet). Returns 0,
// or 1 when the world cannot be used.
int load_world(const Options& opt, Loaded& loaded);

// The skeleton overlay's joint positions for the rest pose (empty without a humanoid).
std::vector<Vec3> skeleton_positions(const Loaded& loaded);

struct StreamFeed;  // a stream URL being received (motion.cpp)
struct WorldRun;

// The humanoid's motion (the viewer core's Motion: a clip on its skeleton, whose frames enter the
// world's Joint nodes as events, post_pose), with what hanim-view adds: FK for --follow, and a
// stream URL received on a thread. Inactive (a still figure) without motion.
struct Animator : viewer::Motion {
  FkSetup setup;
  Mat4 above;                         // the world's transform above the Humanoid node
  double stream_bits_per_second = 0;  // a .hms stream played: its size over its duration
  // A stream URL played: its frames arrive while it plays (a net::StreamClient on a thread).
  // Until the stream ends, time past the frames received holds the last one (buffering)
  // instead of looping (Motion::streaming).
  std::shared_ptr<StreamFeed> feed;
  // Takes the frames received since the last call into `clip` (StreamClipBuilder, in
  // stream_clip.hpp: only those are converted, so a frame costs the same at minute 30 of a live
  // stream as at minute 1). True when the clip grew or the stream's end was first seen.
  bool update_from_stream();
  // For the title: representation (auto or forced), bit rate received over the last seconds
  // (wall clock), seconds buffered ahead of `seconds`, stalls.
  std::string stream_status(double seconds);
  std::deque<std::pair<double, std::uint64_t>> received;  // (wall time, bytes) per call
  // Stalls as playback sees them: times the clock at `seconds` ran past the frames received
  // while the stream was still arriving. Call once per frame drawn. (The client's own count is
  // of the feeding thread, which takes every frame as soon as it is decoded.)
  void note_playback(double seconds);
  std::uint64_t stalls = 0;
  bool stalled = false;
  // Forces the stream's representation `index` (manifest order, from 0), or with -1 returns to
  // the automatic choice; takes effect at the next block. False with `message` set when there
  // is no stream URL, no manifest, no such representation, or the stream has ended; otherwise
  // `message` says what was chosen.
  bool choose_representation(int index, std::string& message);
  // How far the root is across the floor (x, z) from where the world's file stands it; with
  // several humanoids playing (a scene), the mean of theirs, so --follow keeps pace with the
  // group.
  Vec3 travel_at(double seconds) const;
  // A stream of several characters (a scene) on a world of several humanoids: the Animator's own
  // clip is the first humanoid that plays (`humanoid`, in Loaded::humanoids), these the others,
  // each with its character's clip and its own Joint events; all follow one clock.
  std::size_t humanoid = 0;
  int character = 0;
  struct Other {
    viewer::Motion motion;
    std::size_t humanoid = 0;
    int character = 0;
    std::unique_ptr<runtime::JointEvents> events;
    std::unique_ptr<StreamClipBuilder> builder;  // a stream URL: this character's frames
    Mat4 above;  // the world's transform above its Humanoid node (Animator::above's)
  };
  std::vector<Other> others;
  // A stream URL's mapping of characters onto humanoids: the feed's count of changes when it
  // was made (0: not yet). See follow_characters.
  std::uint64_t mapped_generation = 0;
  // Resolves the Joint eventIns of every humanoid that plays in run's runtime (after start()).
  void drive(WorldRun& run);
  // The frame shown at `seconds`, of every humanoid that plays, posted (post_pose).
  void post_all(double seconds, WorldRun& run);
};

// The joints the skeleton overlay draws: every humanoid's that the motion plays on (`animator`
// active), else every humanoid's of the world; one list, each humanoid's parents offset into it.
struct OverlayJoints {
  std::vector<const vrml::Node*> joints;
  std::vector<int> parents;
};
OverlayJoints overlay_joints(const Loaded& loaded, const Animator& animator);
// Their positions as the world stands (empty without joints).
std::vector<Vec3> skeleton_positions(const Loaded& loaded, const OverlayJoints& joints);

// The world as VRML97 runs it: the runtime on the loaded scene, driven by the world clock
// (headless frame N is time N / fps; the window's wall clock since load), and the fields its
// cascades change carried into the drawn World and the renderer's copy of it. A motion given on
// the command line (Animator) enters the humanoid's Joints as events (drive(), post_pose()).
// The runtime, updater, joint events and binding are the viewer core's (RunningWorld).
struct WorldRun : viewer::RunningWorld {
  std::size_t reported = 0;  // runtime diagnostics printed so far
  std::size_t printed = 0;   // script log lines printed so far
  bool quiet = false;
  bool pressed = false;  // the pointer's button, as last given
  // Where the view is, for the Proximity- and VisibilitySensors: call before advance().
  void set_viewer(const render::Camera& camera, float aspect);
  // The pointer at (x, y) pixels of a w x h view seen by `camera` at world time `t`: picks
  // what is drawn there (loaded.world as it stands, skinned humanoids posed) and gives the
  // runtime that input for its next advance(). `pressed`: the button now. Returns whether a
  // sensor (or Anchor) takes the pointer there.
  bool pointer(double t, bool pressed, float x, float y, const render::Camera& camera, int w, int h,
               const Loaded& loaded);
  // --events: the events up to world time `t` not given yet (from `next_event` on), each picked
  // at its own time with `camera` on a w x h view. Key events are reported once (nothing takes
  // them).
  std::vector<InputEvent> events;
  std::string events_path;
  std::size_t next_event = 0;
  // The world's NavigationInfo and the navigation keys held (from --events or the window).
  Navigation navigation;
  NavigationKeys keys;
  bool tapped = false;  // a "key" event: its key is let go after one step
  double navigated_to = 0;
  void feed_events(double t, const render::Camera& camera, int w, int h, const Loaded& loaded);
  // Moves `camera` for the keys held since the last call (world time `t`), as the world's
  // NavigationInfo says. True when it moved.
  bool navigate(double t, render::Camera& camera, const Loaded& loaded);
  // After start(): resolves the Joint eventIns of `skeleton` (the Animator's) in the runtime,
  // into joint_events, warning (unless quiet) of joints that take no events.
  void drive(const Skeleton& skeleton);
  // Binding (set_bind, a link to "#Name"): when the runtime's bound nodes changed since
  // `binds_seen` (set after the load's advance, so the camera chosen at load stays), takes the
  // bound NavigationInfo's navigation, and when the bound Viewpoint changed, sets `camera` to it,
  // drawn where loaded.world has it, and returns true.
  bool bound_camera(const Loaded& loaded, render::Camera& camera);
  // The world a link (an Anchor clicked, Browser.loadURL) asks for, as the runtime's resolver
  // found it (so inside the allowed roots): set by advance(), followed by the caller, which
  // replaces the world with it. Empty: none.
  std::string next_world, next_viewpoint;  // and its "#Name", if the link gave one
  // A Viewpoint by DEF name that start() binds at load (a link to "world.wrl#Name"), and the
  // call after the load's advance that makes it the camera (else keeps the camera chosen).
  std::string start_viewpoint;
  void loaded_at(const Loaded& loaded, render::Camera& camera);
  // Follows next_world: parses it (printing as load_world does). When it loads, this run is
  // reset (its runtime ended; the --events not given yet kept), `loaded` replaced by the new
  // world, and `o` set to the options to start() it with: `opt` for that world, without the
  // motion, --clip and events file given for the first. When it does not load, false: the world
  // is left as it was and next_world cleared.
  bool follow_link(const Options& opt, Loaded& loaded, Options& o);
  // Whether the world has pointing-device sensors or Anchors (or --events was given): else the
  // window does not pick on every mouse move, and the meshes need not stay in memory.
  bool has_pointer_sensors = false;
  // Makes the runtime and the updater for `loaded` (which must outlive them). With --clip and no
  // motion, posts that TimeSensor's startTime 0; reads --events. 1 (printed) when there is no
  // such TimeSensor or the events file is bad.
  int start(const Options& opt, const Loaded& loaded);
  // One timestamp of the world at `seconds` (not before the last one): the cascade, then its
  // changes applied to loaded.world and given to `renderer`. True when something drawn changed.
  // New runtime diagnostics are printed (unless quiet). When the runtime changed which nodes a
  // drawn node holds (children added, a Shape given other geometry), loaded.world is built again
  // and uploaded.
  bool advance(double seconds, Loaded& loaded, render::Renderer& renderer);
};

// Loads opt.motion onto the first humanoid (the world's own TimeSensors are WorldRun's). 0, or 1
// when a motion was asked for and cannot be played (printed).
int prepare_motion(const Options& opt, const Loaded& loaded, Animator& animator);
// A stream URL's characters mapped onto the world's humanoids again when they changed since the
// last mapping (a character's definition sent later, or redefined with other joints: FORMAT.md
// 4.3): a new humanoid starts playing, with its Joint events in `run`; what the mapping says is
// printed once per change. Once per frame drawn, before update_from_stream(); nothing without a
// stream URL. True when the humanoids were mapped again (the skeleton overlay's joints change).
bool follow_characters(const Options& opt, const Loaded& loaded, Animator& animator, WorldRun& run);

// True when the first humanoid has joints but its subtree draws nothing (its body parts are
// missing, as for several corpus humanoids whose Inline files are gone upstream): then its
// skeleton is all there is to see, and hanim-view draws it without being asked.
bool humanoid_without_geometry(const Loaded& loaded, const render::Renderer& renderer);

// The frame's camera for the chosen mode: the world's first Viewpoint (without one the VRML
// default, at 0 0 10), all geometry, or the first humanoid's shapes. Where that leaves nothing to
// frame (no Viewpoint and no geometry) and `joints` is not empty, the camera frames the joints, so
// a skeleton-only figure is seen.
render::Camera choose_camera(const Options& opt, const Loaded& loaded,
                             const render::Renderer& renderer, float aspect,
                             const std::vector<Vec3>& joints);

// "frame_%04d.png" with 12 -> "frame_0012.png". False when `pattern` has no single %d / %0Nd.
bool format_frame_path(const std::string& pattern, int frame, std::string& out);
bool has_frame_field(const std::string& pattern);

// Each loads opt.world itself (headless makes its GL context on a thread meanwhile) and returns
// the exit status.
int run_headless(const Options& opt);
int run_window(const Options& opt);

// Sets malloc up so that the memory a big world touches first comes in transparent huge pages
// (heap.cpp says why): call first thing in main, before any thread. `reserve_bytes` of address
// space are advised. False when it could not (nothing changed then, or only malloc's options);
// HANIM_VIEW_HUGE_HEAP=0 in the environment turns it off.
bool prepare_heap(std::size_t reserve_bytes);

// Seconds since an arbitrary start, for --timing and progress.
double now_seconds();

}  // namespace hanim::view
