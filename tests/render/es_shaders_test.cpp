// The GLSL ES 3.00 shaders (WebGL 2, OpenGL ES 3.0): generated at build time from shaders/ by
// render/cmake/es_shader.cmake, embedded beside the desktop ones, and valid for glslang.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "render_test_util.hpp"
#include "shaders.hpp"

namespace hanim::render {
namespace {

using detail::embedded_shaders;
using detail::ShaderDialect;

constexpr std::string_view kDesktopVersion = "#version 330 core\n";
// What es_shader.cmake puts in place of the desktop version line, and nothing else.
constexpr std::string_view kEsHeader =
    "#version 300 es\nprecision highp float;\nprecision highp int;\n"
    "precision highp sampler2D;\n#line 2\n";

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::filesystem::path shader_dir() {
  return std::filesystem::path(HANIM_SOURCE_DIR) / "shaders";
}

// glslangValidator's exit status for `files` (linked as one program when there are two).
int glslang(const std::vector<std::filesystem::path>& files) {
  std::string cmd = std::string(HANIM_GLSLANG_VALIDATOR) + (files.size() > 1 ? " -l" : "");
  for (const auto& f : files) cmd += " '" + f.string() + "'";
  cmd += " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

std::filesystem::path write_temp(const std::string& name, std::string_view text) {
  const std::filesystem::path dir = test::output_dir() / "es_shaders";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(EsShaders, EveryShaderFileIsEmbeddedInBothDialects) {
  std::set<std::string> files, embedded;
  for (const auto& e : std::filesystem::directory_iterator(shader_dir()))
    files.insert(e.path().filename().string());
  for (const detail::EmbeddedShader& s : embedded_shaders()) {
    embedded.insert(std::string(s.name));
    EXPECT_EQ(s.source, read_text(shader_dir() / s.name)) << s.name << ": not the file's text";
    EXPECT_FALSE(s.es_source.empty()) << s.name;
    EXPECT_EQ(detail::shader_source(s.name, ShaderDialect::Es), s.es_source);
    EXPECT_EQ(detail::shader_source(s.name), s.source);
  }
  EXPECT_EQ(files, embedded);
}

TEST(EsShaders, DifferFromTheDesktopOnlyInTheirHeader) {
  for (const detail::EmbeddedShader& s : embedded_shaders()) {
    ASSERT_TRUE(s.source.starts_with(kDesktopVersion)) << s.name;
    ASSERT_TRUE(s.es_source.starts_with(kEsHeader)) << s.name;
    EXPECT_EQ(s.es_source.substr(kEsHeader.size()), s.source.substr(kDesktopVersion.size()))
        << s.name;
  }
}

// What the build step checked, checked again on the embedded text (the build could not have
// embedded a shader it failed, but a wrong ES_DIR could embed stale files).
TEST(EsShaders, GlslangAcceptsEachProgramAndRejectsOneWithoutPrecision) {
  for (const char* program : {"mesh", "lines", "background"}) {
    const std::string vert = std::string(program) + ".vert", frag = std::string(program) + ".frag";
    const auto v = write_temp(vert, detail::shader_source(vert, ShaderDialect::Es));
    const auto f = write_temp(frag, detail::shader_source(frag, ShaderDialect::Es));
    EXPECT_EQ(glslang({v, f}), 0) << program << ": glslangValidator -l " << v << " " << f;
  }
  // The control: the desktop body under an ES version line alone fails (a fragment shader has
  // no default float precision in ES), so the check above can fail.
  const std::string_view desktop = detail::shader_source("mesh.frag");
  const auto bare = write_temp(
      "bare.frag", "#version 300 es\n" + std::string(desktop.substr(kDesktopVersion.size())));
  EXPECT_NE(glslang({bare}), 0);
}

}  // namespace
}  // namespace hanim::render
