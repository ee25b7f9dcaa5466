// The world as VRML97 runs it, for the viewers: the runtime on the loaded scene (Scripts in
// Duktape, or in the web page's engine), a motion's poses as events into the humanoid's Joints, and
// the fields its cascades change carried into the drawn World (render::WorldUpdater). GL-free and
// print-free: the caller advances the runtime, reports its diagnostics, and gives the World to its
// renderer (Renderer::update_state) when apply_changes() says something drawn changed.
#pragma once

#include <cstdint>
#include <memory>

#include "hanim/hanim/skeleton.hpp"
#include "hanim/render/camera.hpp"
#include "hanim/render/world.hpp"
#include "hanim/render/world_update.hpp"
#include "hanim/runtime/joint_events.hpp"
#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "hanim/viewer/world.hpp"
#include "hanim/vrml/resolver.hpp"

namespace hanim::viewer {

struct RunningWorld {
  std::unique_ptr<runtime::ScriptEngine> scripts;  // before runtime: it outlives it
  std::unique_ptr<runtime::Runtime> runtime;
  std::unique_ptr<render::WorldUpdater> updater;
  // The motion's events into the first humanoid's Joints (drive()); null without one.
  std::unique_ptr<runtime::JointEvents> joint_events;
  // The binding last seen (binds_changed, bound_viewpoint, loaded_at).
  std::uint64_t binds_seen = 0;
  const vrml::Node* viewpoint_seen = nullptr;
  std::uint64_t environment_binds = 0;  // runtime binds() the drawn Background and Fog follow
  // apply_changes() rewrote World::viewpoint (the bound one's fields changed, or another was
  // bound) since moved_viewpoint() or loaded_at().
  bool viewpoint_moved = false;
  // The engine each start_runtime() makes; null: Duktape (make_duktape_engine). The web player
  // sets it to the page-JS engine when its element asks for that (scripts="page").
  std::unique_ptr<runtime::ScriptEngine> (*make_engine)() = nullptr;

  // The runtime from the world's load, no event given yet: a new engine (make_engine's, by
  // default Duktape), a Runtime on `scene` (Browser.getCurrentFrameRate() says `frame_rate`;
  // Inlines, EXTERNPROTOs and Scripts' files through `resolver`, which carries the caller's
  // sandbox), and an updater for `world` (built with `options`). Both must outlive this run. The
  // previous runtime, joint events and binding are ended first.
  void start_runtime(const vrml::Scene& scene, const render::World& world, double frame_rate,
                     vrml::Resolver resolver, const render::WorldOptions& options = {});
  // Ends the runtime (its joint events, updater and Script engine after it): before the scene
  // or the World it runs on goes.
  void end();
  // After start_runtime(): resolves the Joint eventIns of `skeleton` (the motion's). Returns the
  // number of joints that take no set_rotation events (the caller may warn).
  std::size_t drive(const Skeleton& skeleton);
  // What the runtime's last advance changed, applied to `world` (the one start_runtime was
  // given): its fields, and the bound Background, Fog and NavigationInfo.
  enum class Change : std::uint8_t {
    None,
    Drawn,      // the caller gives `world` to its renderer (Renderer::update_state)
    Structure,  // a node-valued field holds other nodes: the caller builds it again (rebuild)
  };
  Change apply_changes(render::World& world);
  // After Change::Structure: `loaded`'s scene built again into `next` with the nodes the runtime
  // put into node-valued fields and every value it changed since the load, taking the meshes of
  // loaded.world (the World drawn now) that the change did not touch (render::rebuild_world with
  // the previous World). The caller uploads `next` to the renderer that draws loaded.world (which
  // then uploads only the meshes built anew), moves it into loaded.world and calls
  // rebuilt(loaded); on failure it keeps the old.
  [[nodiscard]] render::Status rebuild(const LoadedWorld& loaded, render::World& next) const;
  // A new updater for loaded.world after rebuild().
  void rebuilt(const LoadedWorld& loaded);
  // The runtime's current values, for render::WorldUpdater.
  [[nodiscard]] render::FieldLookup top_lookup() const;
  [[nodiscard]] render::WorldUpdater::BodyLookup body_lookup() const;
  // Its bound Background, Fog and NavigationInfo.
  [[nodiscard]] render::WorldUpdater::Bindings bindings() const;
  // After the load's first advance: the binding it made is the one seen (the camera chosen at
  // load stands).
  void loaded_at();
  // True when the runtime's bound nodes changed since the last call (or loaded_at()).
  bool binds_changed();
  // After binds_changed(): when the bound Viewpoint is another than the one seen, sets `camera`
  // to it where `world` draws it and returns its ViewpointData; null when it did not change, the
  // stack emptied (the view stays), or the drawing does not have it (inside an Inline or a hidden
  // choice).
  const render::ViewpointData* bound_viewpoint(const render::World& world, render::Camera& camera);
  // After apply_changes(): when it rewrote `world`'s bound Viewpoint (its position, orientation
  // or fieldOfView changed by a ROUTE or Script, or another one bound), sets `camera` to it (the
  // viewer jumps there, clause 6.53) and returns true; false otherwise.
  bool moved_viewpoint(const render::World& world, render::Camera& camera);
};

}  // namespace hanim::viewer
