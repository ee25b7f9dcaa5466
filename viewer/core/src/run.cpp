// The viewers' running world (run.hpp).
#include "hanim/viewer/run.hpp"

#include <utility>
#include <vector>

namespace hanim::viewer {

void RunningWorld::start_runtime(const vrml::Scene& scene, const render::World& world,
                                 double frame_rate, vrml::Resolver resolver,
                                 const render::WorldOptions& options) {
  end();
  scripts = make_engine ? make_engine() : runtime::make_duktape_engine();
  runtime::RuntimeOptions ro;
  ro.scripts = scripts.get();
  ro.frame_rate = frame_rate;
  ro.resolver = std::move(resolver);
  runtime = std::make_unique<runtime::Runtime>(scene, ro);
  updater = std::make_unique<render::WorldUpdater>(world, options);
  binds_seen = 0;
  viewpoint_seen = nullptr;
  environment_binds = 0;
  viewpoint_moved = false;
}

void RunningWorld::end() {
  joint_events.reset();
  runtime.reset();
  updater.reset();
  scripts.reset();
  binds_seen = 0;
  viewpoint_seen = nullptr;
  environment_binds = 0;
  viewpoint_moved = false;
}

std::size_t RunningWorld::drive(const Skeleton& skeleton) {
  joint_events.reset();
  if (!runtime || skeleton.joint_count() == 0) return 0;
  joint_events = std::make_unique<runtime::JointEvents>(*runtime, skeleton);
  return joint_events->missing();
}

RunningWorld::Change RunningWorld::apply_changes(render::World& world) {
  if (!runtime || !updater) return Change::None;
  if (runtime->changed().empty() && runtime->changed_in_bodies().empty() &&
      runtime->binds() == environment_binds)
    return Change::None;
  environment_binds = runtime->binds();
  std::vector<render::WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : runtime->changed_in_bodies())
    bodies.push_back({b.node, b.frame});
  render::WorldUpdateStats st =
      updater->apply_all(world, runtime->changed(), bodies, top_lookup(), body_lookup());
  st += updater->apply_bindings(world, bindings(), runtime->changed(), bodies, body_lookup());
  if (st.viewpoint > 0) viewpoint_moved = true;
  if (st.structure > 0) return Change::Structure;
  return st.any() ? Change::Drawn : Change::None;
}

render::Status RunningWorld::rebuild(const LoadedWorld& loaded, render::World& next) const {
  std::vector<const vrml::Node*> top;
  std::vector<runtime::Runtime::BodyNode> body_nodes;
  runtime->changed_since_load(top, body_nodes);
  std::vector<render::WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : body_nodes) bodies.push_back({b.node, b.frame});
  // The meshes loaded.world has that the change left as they were are taken, not built again
  // (and a renderer that has loaded.world uploaded keeps their GPU copies).
  return render::rebuild_world(*loaded.parsed.scene, loaded.world_options, top, bodies, bindings(),
                               top_lookup(), body_lookup(), loaded.world, next);
}

void RunningWorld::rebuilt(const LoadedWorld& loaded) {
  updater = std::make_unique<render::WorldUpdater>(loaded.world, loaded.world_options);
}

render::FieldLookup RunningWorld::top_lookup() const {
  return [this](const vrml::Node* n, std::string_view member) { return runtime->value(n, member); };
}

render::WorldUpdater::BodyLookup RunningWorld::body_lookup() const {
  return [this](const vrml::Node* n, const vrml::InstanceFrame* f, std::string_view member) {
    return runtime->value(n, f, member);
  };
}

render::WorldUpdater::Bindings RunningWorld::bindings() const {
  const auto bound = [this](std::string_view type) {
    const runtime::Runtime::BoundNode b = runtime->bound(type);
    return render::WorldUpdater::Bound{b.node, b.frame};
  };
  return {bound("Background"), bound("Fog"), bound("NavigationInfo"), bound("Viewpoint")};
}

void RunningWorld::loaded_at() {
  if (!runtime) return;
  binds_seen = runtime->binds();
  viewpoint_seen = runtime->bound("Viewpoint").node;
  viewpoint_moved = false;
}

bool RunningWorld::binds_changed() {
  if (!runtime || runtime->binds() == binds_seen) return false;
  binds_seen = runtime->binds();
  return true;
}

const render::ViewpointData* RunningWorld::bound_viewpoint(const render::World& world,
                                                           render::Camera& camera) {
  if (!runtime) return nullptr;
  const runtime::Runtime::BoundNode b = runtime->bound("Viewpoint");
  if (b.node == viewpoint_seen) return nullptr;
  viewpoint_seen = b.node;
  if (!b.node) return nullptr;
  for (const render::ViewpointData& vp : world.viewpoints)
    if (vp.source == b.node && vrml::same_expansion(vp.frame, b.frame)) {
      std::vector<Mat4> transforms;
      render::compute_transforms(world, nullptr, transforms);
      camera = render::viewpoint_camera(world, transforms, &vp);
      return &vp;
    }
  return nullptr;
}

bool RunningWorld::moved_viewpoint(const render::World& world, render::Camera& camera) {
  if (!viewpoint_moved) return false;
  viewpoint_moved = false;
  if (!world.viewpoint.present) return false;
  std::vector<Mat4> transforms;
  render::compute_transforms(world, nullptr, transforms);
  camera = render::viewpoint_camera(world, transforms, &world.viewpoint);
  return true;
}

}  // namespace hanim::viewer
