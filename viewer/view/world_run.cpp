// The running world of hanim-view: the VRML97 runtime on the loaded scene, advanced on the world
// clock, and what its cascades change carried into the drawn World (render/world_update.hpp).
#include <cstdio>

#include "view.hpp"

namespace hanim::view {

int WorldRun::start(const Options& opt, const Loaded& loaded) {
  runtime = std::make_unique<runtime::Runtime>(*loaded.parsed.scene);
  updater = std::make_unique<render::WorldUpdater>(loaded.world);
  quiet = opt.quiet;
  // --clip without a motion file starts that TimeSensor at load, as its startTime would: the
  // same event a TouchSensor's touchTime sends to it, so the world's ROUTEs play it.
  if (opt.motion.empty() && !opt.clip.empty()) {
    const vrml::Node* sensor = nullptr;
    for (const vrml::Node* n : loaded.parsed.scene->reachable_nodes())
      if (n->def_name == opt.clip && n->type && n->type->name == "TimeSensor") sensor = n;
    if (!sensor) {
      std::fprintf(stderr, "hanim-view: no TimeSensor '%s' in '%s'\n", opt.clip.c_str(),
                   opt.world.c_str());
      return 1;
    }
    // Started before the first cascade, so a looping walk is walking in the frame at time 0.
    runtime->post(sensor, "set_startTime", vrml::Value{0.0});
  }
  return 0;
}

bool WorldRun::advance(double seconds, Loaded& loaded, render::Renderer& renderer) {
  if (!runtime) return false;
  runtime->advance(seconds);
  for (; reported < runtime->diagnostics().size(); ++reported)
    if (!quiet) {
      const runtime::RuntimeDiagnostic& d = runtime->diagnostics()[reported];
      std::fprintf(stderr, "hanim-view: runtime: %s: %s\n",
                   std::string(runtime::message_text(d.code)).c_str(), d.detail.c_str());
    }
  if (runtime->changed().empty()) return false;
  const render::WorldUpdateStats st = updater->apply(
      loaded.world, runtime->changed(),
      [this](const vrml::Node* n, std::string_view member) { return runtime->value(n, member); });
  if (!st.any()) return false;
  if (render::Status s = renderer.update_state(loaded.world); !s) {
    if (!quiet) std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
    return false;
  }
  return true;
}

}  // namespace hanim::view
