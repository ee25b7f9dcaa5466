// The GLSL sources from shaders/, embedded at build time (render/cmake/embed_shaders.cmake).
#pragma once

#include <span>
#include <string_view>

namespace hanim::render::detail {

struct EmbeddedShader {
  std::string_view name;  // file name, e.g. "mesh.vert"
  std::string_view source;
};

std::span<const EmbeddedShader> embedded_shaders();

// The source of `name`, or empty when there is no such shader.
inline std::string_view shader_source(std::string_view name) {
  for (const EmbeddedShader& s : embedded_shaders())
    if (s.name == name) return s.source;
  return {};
}

}  // namespace hanim::render::detail
