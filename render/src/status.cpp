#include "hanim/render/status.hpp"

namespace hanim::render {

std::string_view code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::Ok:
      return "ok";
    case ErrorCode::ContextCreation:
      return "context-creation";
    case ErrorCode::GlFunctionMissing:
      return "gl-function-missing";
    case ErrorCode::GlVersionTooOld:
      return "gl-version-too-old";
    case ErrorCode::ShaderCompile:
      return "shader-compile";
    case ErrorCode::ShaderLink:
      return "shader-link";
    case ErrorCode::FramebufferIncomplete:
      return "framebuffer-incomplete";
    case ErrorCode::GlError:
      return "gl-error";
    case ErrorCode::NotUploaded:
      return "not-uploaded";
    case ErrorCode::BadSize:
      return "bad-size";
    case ErrorCode::ImageDecode:
      return "image-decode";
    case ErrorCode::ImageEncode:
      return "image-encode";
    case ErrorCode::FileRead:
      return "file-read";
    case ErrorCode::FileWrite:
      return "file-write";
    case ErrorCode::SizeMismatch:
      return "size-mismatch";
    case ErrorCode::TooManyNodes:
      return "too-many-nodes";
  }
  return "unknown";
}

std::string format(const Status& status) {
  if (status.ok()) return "ok";
  std::string out(code_name(status.code));
  if (!status.message.empty()) out += ": " + status.message;
  return out;
}

}  // namespace hanim::render
