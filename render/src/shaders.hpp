// The GLSL sources from shaders/, embedded at build time (render/cmake/embed_shaders.cmake), each
// in two dialects: the file itself (GLSL 3.30 core, for desktop GL) and its GLSL ES 3.00 version
// for OpenGL ES 3.0 / WebGL 2 contexts, generated from it (render/cmake/es_shader.cmake).
#pragma once

#include <span>
#include <string_view>

namespace hanim::render::detail {

enum class ShaderDialect { Desktop, Es };

struct EmbeddedShader {
  std::string_view name;       // file name, e.g. "mesh.vert"
  std::string_view source;     // shaders/<name> as it is
  std::string_view es_source;  // its GLSL ES 3.00 version
};

std::span<const EmbeddedShader> embedded_shaders();

// The source of `name` in `dialect`, or empty when there is no such shader.
inline std::string_view shader_source(std::string_view name,
                                      ShaderDialect dialect = ShaderDialect::Desktop) {
  for (const EmbeddedShader& s : embedded_shaders())
    if (s.name == name) return dialect == ShaderDialect::Es ? s.es_source : s.source;
  return {};
}

}  // namespace hanim::render::detail
