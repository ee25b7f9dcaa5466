// The VRML97 runtime (ISO/IEC 14772-1 clauses 4.10-4.12, 6.50, the interpolators): the current
// value of every field of a parsed world, events along its ROUTEs with one timestamp per cascade,
// TimeSensors on a world clock the caller drives, and the six interpolators. No GL, no window, no
// clock of its own, no printing: a caller (hanim-view, a test) calls advance(now) once a frame and
// reads the fields that changed.
//
// What it runs today: every node reachable from the scene's roots; PROTO instances with their
// interface and their body, expanded once per instance (vrml::InstanceFrame, the same view of IS
// the renderer uses): every node statement of the body, the body's ROUTEs, and events through
// IS (clause 4.8.3) into the body from the instance's eventIns and exposedFields and out of it
// through its eventOuts and exposedFields, nested PROTOs included. An event to a Joint's
// set_rotation sets the instance's rotation (which the renderer reads) and its body Transform's,
// and comes back out as the instance's rotation_changed. The top-level ROUTEs; exposedField
// semantics for every node (set_x sets x and sends x_changed); TimeSensor; Color-, Coordinate-,
// Normal-, Orientation-, Position- and ScalarInterpolator; the sensors the viewer drives
// (pointer(), set_viewer()); Scripts through a ScriptEngine (script.hpp) the caller gives
// (without one, events to a Script are dropped with one diagnostic); a grouping node's
// addChildren and removeChildren. Nodes made by createVrmlFromString are held like the file's,
// their ROUTEs added and their Scripts loaded once the call that made them returns. The worlds
// Inlines loaded (vrml::Node::inline_scene) run as part of the world: their nodes held below
// their Inline (a pointing sensor of an Inline's world senses its shapes), their ROUTEs and
// Scripts (whose .js urls are relative to that world's url); their bindable nodes are not
// bound at load (6.25: only by set_bind). A node of an Inline's world is a top-level node here
// (a null frame), as a renderer's World has it.
//
// Ownership and threads: a Runtime refers to the Scene it was made from (which must outlive it)
// and owns the field values; it is not thread-safe (one thread drives it). Nothing throws except
// std::bad_alloc from the constructor.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "hanim/runtime/script.hpp"
#include "hanim/vrml/instance.hpp"
#include "hanim/vrml/resolver.hpp"
#include "hanim/vrml/scene.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::runtime {

// What the runtime reports: a closed set (append only), each with a stable name and text.
enum class RuntimeCode : std::uint16_t {
  ScriptNotRun = 1,  // an event reached a Script and no ScriptEngine was given (once per Script)
  CascadeLimit,      // a timestamp's cascade passed RuntimeOptions::max_events_per_step
  BadPost,  // post(): an unknown node or member, not an eventIn, or a value of the wrong type
  ScriptException,    // a Script threw (or did not compile); that event is dropped
  ScriptTimeout,      // a call ran past ScriptLimits::cpu_ms_per_call; the Script is disabled
  ScriptOutOfMemory,  // a Script's heap passed ScriptLimits::memory_bytes; it is disabled
  ScriptNoCode,       // no url of the Script is code the runtime can run; it does not run
  ScriptJava,         // a Script in Java (a .class url): not supported; it does not run
  LinkNotLocal,       // an Anchor or loadURL named network URLs only: not loaded
  LinkRefused,        // no url of an Anchor or loadURL could be read (outside the roots, missing)
  InterpolatorKeys,   // keyValue does not fit key (once per interpolator); interpolated anyway
};
[[nodiscard]] std::string_view code_name(RuntimeCode code);     // e.g. "script-not-run"
[[nodiscard]] std::string_view message_text(RuntimeCode code);  // its fixed text

struct RuntimeDiagnostic {
  RuntimeCode code{};
  std::string detail;  // which node (DEF name or type, line:col) or limit
  const vrml::Node* node = nullptr;
};

struct RuntimeOptions {
  // Events one timestamp may process (a cascade beyond is cut, with a CascadeLimit diagnostic):
  // loop breaking already ends every cascade, this bounds a huge fan-out.
  std::size_t max_events_per_step = 1'000'000;
  // Runs the world's Scripts (the caller's, outliving the Runtime); null: Scripts do not run.
  ScriptEngine* scripts = nullptr;
  ScriptLimits script_limits;
  // Reads a Script's .js urls (relative to the scene's url); empty: only inline code runs. The
  // caller's resolver carries its sandbox (hanim-view passes its --allow roots).
  vrml::Resolver resolver;
  double frame_rate = 60;  // what Browser.getCurrentFrameRate() says
};

// The pointing device as the viewer sees it at one moment (clause 4.6.7.2): the button, the ray
// through the pointer and what it hits, in the world's root coordinates. The viewer picks; the
// runtime finds the sensors that geometry is under and runs them.
struct PointerInput {
  double time = 0;       // when (not before the previous advance's time; taken as that then)
  bool pressed = false;  // the primary button is down
  const vrml::Node* shape = nullptr;  // the Shape under the pointer (one the runtime holds); null
                                      // when the ray hits nothing
  vrml::Vec3f ray_origin, ray_direction;  // ray_direction need not be unit length
  vrml::Vec3f hit_point, hit_normal;      // meaningful when shape is set
  vrml::Vec2f hit_texcoord;
};

// Where the viewer is, for ProximitySensor and VisibilitySensor (6.38, 6.52): in the world's root
// coordinates, with the view's frustum.
struct ViewerInput {
  vrml::Vec3f position{0, 0, 10};
  vrml::Rotation orientation{0, 0, 1, 0};  // turns the default view (down -Z, +Y up) into place
  float field_of_view = 0.785398f;         // radians, of the smaller side
  float aspect = 4.0f / 3.0f;              // width / height
  float near_distance = 0.1f, far_distance = 1000;
};

struct StepStats {
  std::size_t events = 0;      // events delivered to eventIns in this step
  std::size_t suppressed = 0;  // eventOuts not sent again in the same timestamp (loop breaking)
};

class Runtime {
 public:
  // Takes every node reachable from scene.roots() (through SFNode/MFNode fields, and into the
  // worlds Inlines loaded) with its fields as the file gives them, every PROTO instance's body once
  // per instance (fields as IS gives them), and the ROUTEs of the scene and of each body. No event
  // is sent yet: the first advance() is the world's load. TimeSensors active at read time become
  // active then (isActive, cycleTime); the load is not a tick, so their fraction_changed and time
  // come from the next advance() on, and the load's picture is the world as read.
  explicit Runtime(const vrml::Scene& scene, RuntimeOptions options = {});

  // One timestamp `now` (seconds; VRML time is absolute, so a caller picks the load time, e.g.
  // 0 for a deterministic headless run): the events posted since the last step, then every
  // TimeSensor's, then the cascade along the ROUTEs, each eventOut at most once (and the events
  // posted PostOrder::AfterSensors after those of the sensors). `now` before
  // the previous step's is taken as the previous one (time does not go back).
  StepStats advance(double now);

  // An event from outside (a sensor of the viewer, the motion stream) into `member` of `node`
  // (an eventIn or exposedField, e.g. "set_rotation" or "rotation"), sent with the next
  // advance(). False, with a BadPost diagnostic, for a node the runtime does not hold, a member
  // that is not an eventIn, or a value of another type.
  [[nodiscard]] bool post(const vrml::Node* node, std::string_view member, vrml::Value value);
  // The same into a node of a PROTO body as expanded in `frame` (from frame() below).
  [[nodiscard]] bool post(const vrml::Node* node, const vrml::InstanceFrame* frame,
                          std::string_view member, vrml::Value value);

  // An eventIn resolved once, for a caller that posts into it every frame (the motion stream,
  // runtime/joint_events.hpp): post(EventIn, value) then looks nothing up by name.
  struct EventIn {
    std::uint32_t node = 0xffffffffu;  // the runtime's node state; 0xffffffff: none
    std::uint16_t field = 0;
    vrml::FieldType type{};
    [[nodiscard]] bool valid() const { return node != 0xffffffffu; }
  };
  // `member` of `node` (in `frame`) if post() would take it there; otherwise an EventIn that is
  // not valid() (no diagnostic: the caller decides what a missing member means).
  [[nodiscard]] EventIn event_in(const vrml::Node* node, std::string_view member,
                                 const vrml::InstanceFrame* frame = nullptr) const;
  // When a posted event is delivered in the next advance(): with the other outside events,
  // before the TimeSensors (a sensor's startTime set now starts it in this timestamp), or after
  // the TimeSensors and the viewer's sensors have sent theirs. The motion stream posts After, so
  // where the world's own interpolators drive the same joint in the same timestamp, the stream's
  // value is the one left (clause 4.10.5 leaves the order of such events to the browser).
  enum class PostOrder : std::uint8_t { BeforeSensors, AfterSensors };
  // post() into a resolved eventIn (of this Runtime). False, with a BadPost diagnostic, when
  // `in` is not valid() or `value` is of another type.
  [[nodiscard]] bool post(const EventIn& in, vrml::Value value,
                          PostOrder order = PostOrder::BeforeSensors);

  // A pointer state for the next advance(): each is run in a timestamp of its own (its time),
  // before that advance's own, so a press and a release in one frame are two cascades.
  // TouchSensor, PlaneSensor, SphereSensor and CylinderSensor (6.49, 6.34, 6.44, 6.11): the
  // sensors of the lowest grouping node above `shape` that has enabled ones are "over"; a press
  // over them activates them until the release, dragging in the coordinates their group had at
  // the press.
  void pointer(const PointerInput& input) { pointer_queue_.push_back(input); }
  // Whether a pointer over `shape` would be taken by an enabled pointing-device sensor or an
  // Anchor (so a viewer can leave its own navigation to them).
  [[nodiscard]] bool sensed(const vrml::Node* shape) const;
  // The viewer for this and later advance()s (until set again): ProximitySensors (isActive,
  // enterTime/exitTime, position_changed and orientation_changed in the sensor's coordinates)
  // and VisibilitySensors (a box visible when any of it may be inside the frustum). Without a
  // call, neither kind sends anything.
  void set_viewer(const ViewerInput& viewer) {
    viewer_ = viewer;
    has_viewer_ = true;
  }

  // The bindable node on top of the stack of `type` ("Viewpoint", "NavigationInfo",
  // "Background" or "Fog"; clause 4.6.10): at load the first of its type in the file, then as
  // set_bind events (and a link to "#Name", which binds that Viewpoint) push and pop it. Both
  // null when none is bound. `binds()` counts the changes of any stack's top, so a viewer can
  // see when to follow one.
  struct BoundNode {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
  };
  [[nodiscard]] BoundNode bound(std::string_view type) const;
  [[nodiscard]] std::uint64_t binds() const { return binds_; }

  // The current value of a field or exposedField (or an eventOut's last value) of `node`; null
  // for a node not held or an unknown member.
  [[nodiscard]] const vrml::Value* value(const vrml::Node* node, std::string_view member) const;
  [[nodiscard]] const vrml::Value* value(const vrml::Node* node, int field_index) const;
  // The same for a node of a PROTO body as expanded in `frame`.
  [[nodiscard]] const vrml::Value* value(const vrml::Node* node, const vrml::InstanceFrame* frame,
                                         std::string_view member) const;
  [[nodiscard]] const vrml::Value* value(const vrml::Node* node, const vrml::InstanceFrame* frame,
                                         int field_index) const;
  // The frame in which the body of `instance` (a PROTO instance living in `outer`, nullptr for
  // the top level) was expanded; nullptr for a node that is not a held instance. Owned by the
  // Runtime.
  [[nodiscard]] const vrml::InstanceFrame* frame(const vrml::Node* instance,
                                                 const vrml::InstanceFrame* outer = nullptr) const;

  // The nodes whose fields or exposedFields changed in the last advance(), each once, in the
  // order they first changed.
  // Top-level nodes only (PROTO instances included, whose exposedFields follow their bodies).
  [[nodiscard]] std::span<const vrml::Node* const> changed() const { return changed_; }
  // The nodes of PROTO bodies whose fields changed in the last advance(), with their frames.
  struct BodyNode {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
  };
  [[nodiscard]] std::span<const BodyNode> changed_in_bodies() const { return changed_in_bodies_; }
  // Every node whose fields changed in some advance() since the load (top-level nodes into
  // `top`, PROTO body nodes into `bodies`; both replaced), in node order: what a caller that
  // builds its drawing again from the scene (render::build_world) carries in afterwards.
  void changed_since_load(std::vector<const vrml::Node*>& top, std::vector<BodyNode>& bodies) const;
  [[nodiscard]] double now() const { return now_; }
  // Node states: the top-level nodes and every PROTO body node once per instance.
  [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
  [[nodiscard]] std::size_t route_count() const { return route_count_; }
  [[nodiscard]] const std::vector<RuntimeDiagnostic>& diagnostics() const { return diagnostics_; }
  // Lines the Scripts printed (print, Browser.print), at most kMaxLogLines; and the last
  // Browser.setDescription text.
  static constexpr std::size_t kMaxLogLines = 1000;
  [[nodiscard]] const std::vector<std::string>& script_log() const { return log_; }
  [[nodiscard]] const std::string& description() const { return description_; }
  [[nodiscard]] std::size_t scripts_running() const;
  // The description of the Anchor the pointer is over (6.2), for the viewer to show; empty when
  // none.
  [[nodiscard]] const std::string& pointer_description() const { return anchor_description_; }
  // What the Scripts asked the viewer for with Browser.loadURL, and the Anchors clicked (their
  // url and parameter), oldest first, until taken. `script` is the Script or the Anchor. The
  // urls are tried in order through RuntimeOptions::resolver (relative to the scene's url, so
  // its sandbox applies): `world` is the first that resolves to a world that can be read (the
  // resolver's url for it), with its "#Name" fragment in `viewpoint`; a url that is only
  // "#Name" names a Viewpoint of this world (`viewpoint` alone). When no url can be used, both
  // are empty and a LinkNotLocal (network URLs only) or LinkRefused diagnostic says why.
  struct UrlRequest {
    std::vector<std::string> urls, parameters;
    const vrml::Node* script = nullptr;
    std::string world, viewpoint;
  };
  [[nodiscard]] std::vector<UrlRequest> take_url_requests() { return std::move(url_requests_); }

  // One node's state (the implementation's; public only so that its helpers can name it).
  struct NodeState {
    enum class Kind : std::uint8_t {
      Generic,  // exposedField semantics only
      TimeSensor,
      ColorInterpolator,
      CoordinateInterpolator,
      NormalInterpolator,
      OrientationInterpolator,
      PositionInterpolator,
      ScalarInterpolator,
      Script,
      TouchSensor,
      PlaneSensor,
      SphereSensor,
      CylinderSensor,
      ProximitySensor,
      VisibilitySensor,
      Anchor,
      Bindable,  // Viewpoint, NavigationInfo, Background, Fog: a binding stack each (4.6.10)
    };
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;  // the PROTO body expansion it is in, if any
    Kind kind = Kind::Generic;
    std::vector<vrml::Value> fields;  // per type->fields index: the current value
    // TimeSensor: running, the start of the cycle it is in, and stopped and started again in
    // this timestamp (clause 4.6.9's restart, carried out by the tick).
    bool active = false;  // also: a Proximity- or VisibilitySensor's isActive
    double cycle_start = 0;
    bool restart = false;
    bool warned = false;       // Script: ScriptNotRun given; interpolator: InterpolatorKeys
    int script = -1;           // Script: index into scripts_, -1 when it does not run
    std::int32_t parent = -1;  // the node whose field first reached this one (-1: a root)
    const vrml::Scene* world = nullptr;  // the Inline's world the node is in; null: the scene's
  };

  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

 private:
  struct Target {
    std::uint32_t node;
    std::uint16_t field;
  };
  struct Event {
    std::uint32_t node;
    std::uint16_t field;
    vrml::Value value;
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;
  static constexpr int kMaxProtoNesting = 64;  // PROTO bodies within bodies, per chain
  // `frame` may be of another registry (a renderer's World): matched by the expansion it names.
  std::uint32_t find_state(const vrml::Node* n, const vrml::InstanceFrame* frame) const;
  // The runtime's own frame for the expansion `frame` (of any registry) names; null when none.
  const vrml::InstanceFrame* own_frame(const vrml::InstanceFrame* frame) const;
  void collect(const vrml::Node* n, const vrml::InstanceFrame* frame, int depth,
               std::int32_t parent = -1);
  void add_route(const vrml::Route& r, const vrml::InstanceFrame* frame);
  void connect_is(std::uint32_t first = 0);  // for the nodes from `first` on
  void begin_step(double now);
  void drain();
  void process_pointer(const PointerInput& in);
  // The sensors the pointer over `shape` is over, and the group they are in (-1: none).
  std::int32_t sensors_over(const vrml::Node* shape, std::vector<std::uint32_t>& out) const;
  void process_viewer();
  void node_to_world(std::int32_t id, float (&out)[16]) const;  // the product down to `id`
  void grow();  // routes_ and the stamps for the nodes collected since the last call
  bool add_route(std::uint32_t from, std::uint16_t out, std::uint32_t to, std::uint16_t in);
  // `n`'s state in `from` (a Script's own expansion) or the nearest frame around it, the top
  // level last: a Script in a PROTO body reaches the nodes of its own instance.
  bool find_member(const vrml::Node* n, std::string_view member, bool write, std::uint32_t& id,
                   std::uint16_t& field, const vrml::InstanceFrame* from = nullptr) const;
  void receive(std::uint32_t node, std::uint16_t field, const vrml::Value& v);
  void send(std::uint32_t node, std::uint16_t field, const vrml::Value& v);
  void set_field(std::uint32_t node, std::uint16_t field, const vrml::Value& v);
  void time_sensor_tick(std::uint32_t node, bool load);
  void diagnose(RuntimeCode code, const vrml::Node* node, std::string detail);
  void request_url(std::vector<std::string> urls, std::vector<std::string> parameters,
                   const vrml::Node* from);
  static int bindable_type(const vrml::Node* n);  // index into bind_stacks_, -1: not bindable
  void bind(std::uint32_t node, bool on);         // set_bind (clause 4.6.10)
  void bind_at_load();
  class Slot;
  friend class Slot;
  void load_scripts();
  void script_failed(Slot& slot, const ScriptFailure& failure);
  void script_events_processed();

  const vrml::Scene& scene_;
  RuntimeOptions options_;
  std::vector<NodeState> nodes_;
  std::unordered_map<const vrml::Node*, std::uint32_t> index_;  // top-level nodes
  struct BodyKeyHash {  // a PROTO body node in one expansion
    std::size_t operator()(
        const std::pair<const vrml::Node*, const vrml::InstanceFrame*>& k) const {
      const std::size_t a = std::hash<const void*>()(k.first);
      return a ^ (std::hash<const void*>()(k.second) + 0x9e3779b97f4a7c15ull + (a << 6) + (a >> 2));
    }
  };
  std::unordered_map<std::pair<const vrml::Node*, const vrml::InstanceFrame*>, std::uint32_t,
                     BodyKeyHash>
      body_index_;  // looked up per body field read by the renderer, every frame
  vrml::InstanceFrames frames_;
  std::vector<const vrml::InstanceFrame*> expanded_;  // each PROTO body expansion, once
  // Per node, per field index: the routes from that eventOut.
  std::vector<std::vector<std::vector<Target>>> routes_;
  // Per node, per field index: IS connections, into the body (on an instance's member) and out
  // of it (on a body node's member, to the instance's).
  std::vector<std::vector<std::vector<Target>>> is_in_, is_out_;
  std::size_t route_count_ = 0;
  std::vector<std::uint32_t> time_sensors_;
  std::vector<Event> posted_, posted_after_, queue_;
  std::vector<const vrml::Node*> changed_;
  std::vector<BodyNode> changed_in_bodies_;
  std::vector<std::uint64_t> sent_stamp_;     // per (node, field) slot: the step it last sent in
  std::vector<std::uint32_t> slot_base_;      // per node: its first slot in sent_stamp_
  std::vector<std::uint64_t> changed_stamp_;  // per node
  std::uint64_t step_ = 0;
  double now_ = 0;
  bool started_ = false;
  StepStats stats_;
  std::vector<RuntimeDiagnostic> diagnostics_;
  std::vector<std::unique_ptr<Slot>> scripts_;
  const vrml::Scene* collecting_world_ = nullptr;  // collect(): the Inline world being taken
  std::vector<const vrml::Scene*> inline_worlds_;  // each Inline's world held, for its ROUTEs
  std::uint32_t held_at_load_ = 0;       // nodes_ below it are the scene's (the rest were made)
  std::uint32_t scripts_loaded_to_ = 0;  // nodes_ below it were looked at by load_scripts()
  bool loaded_ = false;                  // the load's Scripts were loaded
  std::vector<std::uint32_t> script_touched_;  // Scripts that got events this step
  std::vector<std::string> log_;
  std::string description_;
  std::vector<UrlRequest> url_requests_;
  std::vector<std::unique_ptr<vrml::Scene>> created_;  // createVrmlFromString's scenes
  // The pointer: inputs waiting, the sensors over which it is and those a press activated.
  struct Drag {  // an active sensor's state from its press (sensors.cpp)
    float to_local[16] = {}, to_world[16] = {};  // its group's matrices at the press
    vrml::Vec3f start;                           // the hit point at the press, local
    float radius = 0;                            // SphereSensor, CylinderSensor
    bool disk = false;                           // CylinderSensor: the disk behaviour
    float start_angle = 0;                       // CylinderSensor
    bool moved = false;                          // a value was sent, so autoOffset has one to keep
    vrml::Value last;                            // the translation or rotation last sent
  };
  std::vector<PointerInput> pointer_queue_;
  std::vector<std::uint32_t> over_, active_;
  std::vector<Drag> drags_;  // per active_ entry
  bool pressed_ = false;
  std::string anchor_description_;
  ViewerInput viewer_;
  bool has_viewer_ = false;
  std::vector<std::uint32_t> environment_sensors_;  // Proximity- and VisibilitySensors
  std::uint64_t epoch_ = 0;                         // advance() count, for changed()
  std::vector<std::uint32_t> bind_stacks_[4];       // bottom first, per bindable_type()
  std::uint64_t binds_ = 0;
  std::size_t budget_ = 0;
  bool cut_ = false;
};

}  // namespace hanim::runtime
