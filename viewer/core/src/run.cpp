// The viewers' running world (run.hpp).
#include "hanim/viewer/run.hpp"

#include <utility>
#include <vector>

namespace hanim::viewer {

void RunningWorld::start_runtime(const vrml::Scene& scene, const render::World& world,
                                 double frame_rate, vrml::Resolver resolver) {
  end();
  scripts = runtime::make_duktape_engine();
  runtime::RuntimeOptions ro;
  ro.scripts = scripts.get();
  ro.frame_rate = frame_rate;
  ro.resolver = std::move(resolver);
  runtime = std::make_unique<runtime::Runtime>(scene, ro);
  updater = std::make_unique<render::WorldUpdater>(world);
  binds_seen = 0;
  viewpoint_seen = nullptr;
}

void RunningWorld::end() {
  joint_events.reset();
  runtime.reset();
  updater.reset();
  scripts.reset();
  binds_seen = 0;
  viewpoint_seen = nullptr;
}

std::size_t RunningWorld::drive(const Skeleton& skeleton) {
  joint_events.reset();
  if (!runtime || skeleton.joint_count() == 0) return 0;
  joint_events = std::make_unique<runtime::JointEvents>(*runtime, skeleton);
  return joint_events->missing();
}

bool RunningWorld::apply_changes(render::World& world) {
  if (!runtime || !updater) return false;
  if (runtime->changed().empty() && runtime->changed_in_bodies().empty()) return false;
  std::vector<render::WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : runtime->changed_in_bodies())
    bodies.push_back({b.node, b.frame});
  runtime::Runtime& r = *runtime;
  const render::WorldUpdateStats st = updater->apply_all(
      world, r.changed(), bodies,
      [&r](const vrml::Node* n, std::string_view member) { return r.value(n, member); },
      [&r](const vrml::Node* n, const vrml::InstanceFrame* f, std::string_view member) {
        return r.value(n, f, member);
      });
  return st.any();
}

void RunningWorld::loaded_at() {
  if (!runtime) return;
  binds_seen = runtime->binds();
  viewpoint_seen = runtime->bound("Viewpoint").node;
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

}  // namespace hanim::viewer
