// The renderer's GL entry points on the web: a ProcResolver over emscripten's WebGL 2 bindings of
// the OpenGL ES 3.0 functions, for Renderer::create. Declared in emscripten builds only.
#pragma once

#include "hanim/render/renderer.hpp"

namespace hanim::render {

#ifdef __EMSCRIPTEN__
// Resolves the names Renderer::create asks for ("glDrawElements") to emscripten's functions of
// those names, which draw into the WebGL context current on the calling thread (made with
// emscripten_webgl_create_context, majorVersion = 2, and made current with
// emscripten_webgl_make_context_current before Renderer::create). Null for any other name. The
// table holds only the functions the renderer uses, so a link pulls in no more of emscripten's
// GL library than they need (emscripten_webgl_get_proc_address would bring all of it). Link with
// -sMAX_WEBGL_VERSION=2 (the ES 3.0 functions are in emscripten's WebGL 2 library only).
[[nodiscard]] ProcResolver webgl_proc_resolver();
#endif

}  // namespace hanim::render
