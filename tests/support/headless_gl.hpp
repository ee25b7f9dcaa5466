// The process's one headless GL context and renderer, for tests, tools and benchmarks that draw
// (no test framework here: a benchmark includes it too).
#pragma once

#include <memory>

#include "hanim/render/osmesa_context.hpp"
#include "hanim/render/renderer.hpp"

namespace hanim::render::test {

// Made on first use and kept for the process; `renderer` is null when no context could be made,
// and `status` says why.
struct Gl {
  std::unique_ptr<OsMesaContext> context;
  std::unique_ptr<Renderer> renderer;
  Status status;
};

inline Gl& gl() {
  static Gl g = [] {
    Gl x;
    x.context = OsMesaContext::create(x.status);
    if (x.context) x.renderer = Renderer::create(x.context->resolver(), x.status);
    return x;
  }();
  return g;
}

}  // namespace hanim::render::test
