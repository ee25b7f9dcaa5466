// The one file that talks to libOSMesa. It includes GL/osmesa.h (which pulls in GL/gl.h) but
// makes no gl* call: the renderer resolves its entry points through OSMesaGetProcAddress.
#include "hanim/render/osmesa_context.hpp"

#include <GL/osmesa.h>

namespace hanim::render {

std::unique_ptr<OsMesaContext> OsMesaContext::create(Status& status) {
  std::unique_ptr<OsMesaContext> c(new OsMesaContext());
  const int core[] = {OSMESA_FORMAT,
                      OSMESA_RGBA,
                      OSMESA_DEPTH_BITS,
                      0,  // drawing goes to framebuffer objects with their own depth
                      OSMESA_PROFILE,
                      OSMESA_CORE_PROFILE,
                      OSMESA_CONTEXT_MAJOR_VERSION,
                      3,
                      OSMESA_CONTEXT_MINOR_VERSION,
                      3,
                      0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(core, nullptr);
  if (!ctx) {
    status = error(ErrorCode::ContextCreation,
                   "OSMesaCreateContextAttribs refused an OpenGL 3.3 core profile context");
    return nullptr;
  }
  c->context_ = ctx;
  if (Status s = c->make_current(); !s) {
    status = s;
    return nullptr;
  }
  status = {};
  return c;
}

OsMesaContext::~OsMesaContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

Status OsMesaContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_, GL_UNSIGNED_BYTE, 1, 1))
    return error(ErrorCode::ContextCreation, "OSMesaMakeCurrent failed");
  return {};
}

Status OsMesaContext::release() {
  // All-null arguments unbind the calling thread's context (Mesa's osmesa.c).
  if (!OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0))
    return error(ErrorCode::ContextCreation, "OSMesaMakeCurrent(NULL) failed");
  return {};
}

ProcResolver OsMesaContext::resolver() const {
  return [](const char* name) -> GlFunction {
    return reinterpret_cast<GlFunction>(OSMesaGetProcAddress(name));
  };
}

}  // namespace hanim::render
