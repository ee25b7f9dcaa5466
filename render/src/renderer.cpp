// OpenGL 3.3 core (or OpenGL ES 3.0 / WebGL 2) drawing of an uploaded World: one VAO per shared
// mesh, programs for lit surfaces (mesh.vert/frag, in variants: kMeshMacros), one for unlit lines
// and points (lines.vert/frag: instanced screen-space quads, so widths in pixels need neither
// glLineWidth nor gl_PointSize) and one for the Background (background.vert/frag). Each program
// is made at the first draw that needs it, except the plainest mesh variant, made by create: on a
// software GL (SwiftShader in a page, llvmpipe) every program costs compile time at its first
// draw, and most worlds need one or two of them.
#include "hanim/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <utility>

#include "gl_loader.hpp"
#include "shaders.hpp"

namespace hanim::render {

namespace {

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;  // indices; for lines and points, segments or points (instances)
  GLenum index_type = GL_UNSIGNED_INT;
  Primitive primitive = Primitive::Triangles;
  bool solid = true, has_colors = false, has_texcoords = false;
  bool skinned = false;    // has joint and weight attributes
  GLuint glyph_atlas = 0;  // MeshData::glyph_atlas uploaded, 0 none
};

struct GpuTexture {
  GLuint id = 0;
  int components = 4;
  bool has_alpha = false;
  TextureAlpha alpha = TextureAlpha::Auto;
};

struct MeshUniforms {
  GLint model_view, projection, normal_matrix, light_count, light_mask, light_type, light_color,
      light_intensity, light_ambient, light_position, light_direction, light_attenuation,
      light_radius, light_beam_width, light_cut_off, lit, diffuse, specular, emissive,
      ambient_intensity, shininess, alpha, vertex_colors, texture_mode, texture, alpha_mode,
      texture_matrix, light_distance_scale, fog_type, fog_color, fog_range;
};

// The mesh program's variants: bit i set defines kMeshMacros[i] as 1 in mesh.vert/frag, clear as
// 0, so that a shape's program holds only the code its skin, lights, Fog and texture need.
constexpr unsigned kSkinned = 1, kPointLights = 2, kFog = 4, kTextured = 8;
constexpr unsigned kMeshVariants = 16;
constexpr const char* kMeshMacros[] = {"HANIM_SKINNED", "HANIM_POINT_LIGHTS", "HANIM_FOG",
                                       "HANIM_TEXTURE"};

struct MeshProgram {
  GLuint id = 0;
  MeshUniforms u{};
  std::uint64_t frame = 0;  // the frame whose per-frame uniforms it holds; 0 none
};

// What set_lights and set_fog compute once a frame, for each mesh program the frame uses.
struct FrameUniforms {
  int light_count = 0;
  int type[kMaxLights] = {};
  float color[kMaxLights * 3] = {}, intensity[kMaxLights] = {}, ambient[kMaxLights] = {};
  float position[kMaxLights * 3] = {}, direction[kMaxLights * 3] = {};
  float attenuation[kMaxLights * 3] = {}, radius[kMaxLights] = {};
  float beam[kMaxLights] = {}, cut[kMaxLights] = {}, distance_scale[kMaxLights] = {};
  std::uint32_t point_lights = 0;  // bits of the PointLights and SpotLights
  int fog_type = 0;                // 0 none, 1 LINEAR, 2 EXPONENTIAL
  Vec3 fog_color{};
  float fog_range = 0;
  Mat4 projection{};
};

struct LineUniforms {
  GLint mvp, viewport, width, points, vertex_colors, color, alpha, model_view, fog_type, fog_color,
      fog_range;
};

// Floats per instance of lines.vert: a segment's two positions and two colours; a point's one of
// each (attributes 1 and 3 then read the same floats as 0 and 2).
constexpr int kSegmentFloats = 12, kPointFloats = 6;

// At least one pixel (VRML97 6.25, 6.36); NaN too.
float pixels(float width) {
  return width >= 1 ? width : 1;
}

struct BackgroundUniforms {
  GLint mode, matrix, sky_count, sky_color, sky_angle, ground_count, ground_color, ground_angle,
      texture;
};

std::string gl_string(const detail::Gl& gl, GLenum name) {
  const GLubyte* s = gl.GetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

// Normal matrix: the inverse transpose of the upper 3x3, column-major.
void normal_matrix(const Mat4& model_view, float out[9]) {
  const Mat4 inv = inverse_affine(model_view);
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) out[col * 3 + row] = inv[row][col];
}

Vec3 transform_direction(const Mat4& m, Vec3 d) {
  return {m[0][0] * d.x + m[1][0] * d.y + m[2][0] * d.z,
          m[0][1] * d.x + m[1][1] * d.y + m[2][1] * d.z,
          m[0][2] * d.x + m[1][2] * d.y + m[2][2] * d.z};
}

// How much `m` scales lengths, on average over its axes (exact for a uniform scale).
float mean_scale(const Mat4& m) {
  return (length(transform_direction(m, {1, 0, 0})) + length(transform_direction(m, {0, 1, 0})) +
          length(transform_direction(m, {0, 0, 1}))) /
         3;
}

}  // namespace

struct Renderer::Impl {
  detail::Gl gl;
  RendererInfo info;
  MeshProgram mesh_programs[kMeshVariants];
  const MeshProgram* bound_mesh = nullptr;  // in use since the frame's last UseProgram of a mesh
  FrameUniforms frame;
  std::uint64_t frame_serial = 0;
  GLuint line_program = 0;
  LineUniforms lu{};
  GLuint background_program = 0, background_vao = 0, background_vbo = 0;
  BackgroundUniforms bu{};
  GLint max_samples = 1;

  bool uploaded = false;
  World meta;  // the uploaded world without vertex data (meshes keep bounds and kind)
  std::vector<GpuMesh> meshes;
  std::vector<std::uint32_t> mesh_revisions;  // per mesh: the World::mesh_revisions uploaded
  std::vector<std::uint64_t> mesh_ids;        // per mesh: the World::mesh_ids uploaded (0 none)
  UploadStats upload_stats;
  std::vector<GpuTexture> textures;
  std::vector<Mat4> transforms;               // scratch, per frame
  std::vector<int> lod_levels;                // scratch, per frame: choose_lod_levels
  GLuint joint_ubo = 0;                       // the Joints uniform block of mesh.vert
  std::vector<std::vector<Mat4>> skin_frame;  // scratch, per frame: skin_matrices of each skin
  std::vector<Mat4> joint_scratch;

  GLuint overlay_vao = 0, overlay_vbo = 0;
  std::vector<float> overlay_vertices;

  GLuint fbo = 0, color_rb = 0, depth_rb = 0, resolve_fbo = 0, resolve_rb = 0;
  int fb_width = 0, fb_height = 0, fb_samples = -1;

  ~Impl() {
    free_world();
    free_framebuffer();
    if (overlay_vbo) gl.DeleteBuffers(1, &overlay_vbo);
    if (overlay_vao) gl.DeleteVertexArrays(1, &overlay_vao);
    if (joint_ubo) gl.DeleteBuffers(1, &joint_ubo);
    if (background_vbo) gl.DeleteBuffers(1, &background_vbo);
    if (background_vao) gl.DeleteVertexArrays(1, &background_vao);
    if (background_program) gl.DeleteProgram(background_program);
    for (MeshProgram& m : mesh_programs)
      if (m.id) gl.DeleteProgram(m.id);
    if (line_program) gl.DeleteProgram(line_program);
  }

  void free_mesh(GpuMesh& m) {
    if (m.vao) gl.DeleteVertexArrays(1, &m.vao);
    if (m.vbo) gl.DeleteBuffers(1, &m.vbo);
    if (m.ibo) gl.DeleteBuffers(1, &m.ibo);
    if (m.glyph_atlas) gl.DeleteTextures(1, &m.glyph_atlas);
    m = GpuMesh{};
  }

  void free_world() {
    for (GpuMesh& m : meshes) free_mesh(m);
    for (GpuTexture& t : textures) gl.DeleteTextures(1, &t.id);
    meshes.clear();
    textures.clear();
    uploaded = false;
  }

  void free_framebuffer() {
    if (fbo) gl.DeleteFramebuffers(1, &fbo);
    if (resolve_fbo) gl.DeleteFramebuffers(1, &resolve_fbo);
    if (color_rb) gl.DeleteRenderbuffers(1, &color_rb);
    if (depth_rb) gl.DeleteRenderbuffers(1, &depth_rb);
    if (resolve_rb) gl.DeleteRenderbuffers(1, &resolve_rb);
    fbo = resolve_fbo = color_rb = depth_rb = resolve_rb = 0;
    fb_width = fb_height = 0;
    fb_samples = -1;
  }

  // `defines` ("#define NAME VALUE" lines) go after the #version line, which must come first.
  Status compile(GLenum stage, std::string_view name, std::string_view defines, GLuint& out) {
    const std::string_view src = detail::shader_source(
        name, info.es ? detail::ShaderDialect::Es : detail::ShaderDialect::Desktop);
    if (src.empty()) return error(ErrorCode::ShaderCompile, std::string(name) + " is not embedded");
    const std::size_t eol = src.find('\n');
    const std::string_view version = src.substr(0, eol == src.npos ? src.size() : eol + 1);
    const std::string_view body = src.substr(version.size());
    // The desktop file's own line numbers in compiler messages (the ES text has its own #line).
    const std::string middle = defines.empty() ? std::string() : std::string(defines) + "#line 2\n";
    const GLchar* texts[3] = {version.data(), middle.data(), body.data()};
    const GLint lengths[3] = {static_cast<GLint>(version.size()), static_cast<GLint>(middle.size()),
                              static_cast<GLint>(body.size())};
    const GLuint s = gl.CreateShader(stage);
    gl.ShaderSource(s, 3, texts, lengths);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      gl.DeleteShader(s);
      return error(ErrorCode::ShaderCompile, std::string(name) + ": " + log);
    }
    out = s;
    return {};
  }

  Status program(std::string_view vert, std::string_view frag, std::string_view defines,
                 GLuint& out) {
    GLuint vs = 0, fs = 0;
    if (Status s = compile(GL_VERTEX_SHADER, vert, defines, vs); !s) return s;
    if (Status s = compile(GL_FRAGMENT_SHADER, frag, defines, fs); !s) {
      gl.DeleteShader(vs);
      return s;
    }
    const GLuint p = gl.CreateProgram();
    gl.AttachShader(p, vs);
    gl.AttachShader(p, fs);
    gl.LinkProgram(p);
    gl.DeleteShader(vs);  // flagged; freed with the program
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
      gl.DeleteProgram(p);
      return error(ErrorCode::ShaderLink,
                   std::string(vert) + " + " + std::string(frag) + ": " + log);
    }
    out = p;
    return {};
  }

  Status init() {
    info.version = gl_string(gl, GL_VERSION);
    info.renderer = gl_string(gl, GL_RENDERER);
    gl.GetIntegerv(GL_MAJOR_VERSION, &info.major);
    gl.GetIntegerv(GL_MINOR_VERSION, &info.minor);
    gl.GetError();  // GL_MAJOR_VERSION is unknown before 3.0: that context fails the check below
    // ES spells its version "OpenGL ES N.M ..." (emscripten's WebGL 2: "OpenGL ES 3.0 (WebGL
    // 2.0 ...)"); ES 3.0 has everything this file calls, with GLSL ES 3.00 shaders.
    info.es = info.version.starts_with("OpenGL ES");
    const int needed = info.es ? 30 : 33;
    if (info.major * 10 + info.minor < needed)
      return error(ErrorCode::GlVersionTooOld,
                   std::string(info.es ? "OpenGL ES 3.0" : "OpenGL 3.3") +
                       " needed, the context has '" + info.version + "'");
    constexpr GLint kBlockBytes = kMaxSkinJoints * 16 * sizeof(float);
    gl.GenBuffers(1, &joint_ubo);
    gl.BindBuffer(GL_UNIFORM_BUFFER, joint_ubo);
    gl.BufferData(GL_UNIFORM_BUFFER, kBlockBytes, nullptr, GL_DYNAMIC_DRAW);
    gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, joint_ubo);
    // The plainest mesh variant now, so that a shader that does not build fails create; the
    // others at their first draw (tests/render builds every one).
    const MeshProgram* plain = nullptr;
    if (Status s = mesh_program(0, plain); !s) return s;
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    gl.GenVertexArrays(1, &overlay_vao);
    gl.GenBuffers(1, &overlay_vbo);
    if (Status s = init_environment(); !s) return s;
    if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
      return error(ErrorCode::GlError, "GL error " + std::to_string(e) + " while setting up");
    return {};
  }

  // Mesh variant `v` (bits kSkinned ... kTextured), made at its first use.
  Status mesh_program(unsigned v, const MeshProgram*& out) {
    MeshProgram& mp = mesh_programs[v];
    if (mp.id) {
      out = &mp;
      return {};
    }
    std::string defines, name;
    for (unsigned b = 0; b < std::size(kMeshMacros); ++b) {
      const char* value = (v >> b) & 1 ? " 1" : " 0";
      defines += std::string("#define ") + kMeshMacros[b] + value + "\n";
      name += std::string(name.empty() ? "" : " ") + kMeshMacros[b] + "=" + (value + 1);
    }
    GLuint m = 0;
    if (Status s = program("mesh.vert", "mesh.frag", defines, m); !s) {
      s.message += " (mesh variant " + name + ")";
      return s;
    }
    auto u = [&](const char* uniform) { return gl.GetUniformLocation(m, uniform); };
    mp.u = {u("u_model_view"),      u("u_projection"),
            u("u_normal_matrix"),   u("u_light_count"),
            u("u_light_mask"),      u("u_light_type"),
            u("u_light_color"),     u("u_light_intensity"),
            u("u_light_ambient"),   u("u_light_position"),
            u("u_light_direction"), u("u_light_attenuation"),
            u("u_light_radius"),    u("u_light_beam_width"),
            u("u_light_cut_off"),   u("u_lit"),
            u("u_diffuse"),         u("u_specular"),
            u("u_emissive"),        u("u_ambient_intensity"),
            u("u_shininess"),       u("u_alpha"),
            u("u_vertex_colors"),   u("u_texture_mode"),
            u("u_texture"),         u("u_alpha_mode"),
            u("u_texture_matrix"),  u("u_light_distance_scale"),
            u("u_fog_type"),        u("u_fog_color"),
            u("u_fog_range")};
    if (v & kSkinned) {
      // The joint matrices live in a uniform buffer at binding 0 (bound at each draw): a buffer
      // holds far more matrices than plain uniforms are guaranteed to.
      const GLuint block = gl.GetUniformBlockIndex(m, "Joints");
      GLint block_size = 0;
      if (block != GL_INVALID_INDEX)
        gl.GetActiveUniformBlockiv(m, block, GL_UNIFORM_BLOCK_DATA_SIZE, &block_size);
      constexpr GLint kBlockBytes = kMaxSkinJoints * 16 * sizeof(float);
      if (block == GL_INVALID_INDEX || block_size != kBlockBytes) {
        gl.DeleteProgram(m);
        return error(ErrorCode::ShaderLink, "mesh.vert: the Joints block has " +
                                                std::to_string(block_size) + " bytes, not " +
                                                std::to_string(kBlockBytes) + " (kMaxSkinJoints)");
      }
      gl.UniformBlockBinding(m, block, 0);
    }
    mp.id = m;
    mp.frame = 0;
    out = &mp;
    return {};
  }

  // The mesh program for variant `v`, in use with this frame's projection, lights and Fog.
  Status use_mesh_program(unsigned v, const MeshProgram*& out) {
    if (Status s = mesh_program(v, out); !s) return s;
    MeshProgram& mp = mesh_programs[v];
    if (bound_mesh != &mp) {
      gl.UseProgram(mp.id);
      bound_mesh = &mp;
    }
    if (mp.frame == frame_serial) return {};
    mp.frame = frame_serial;
    const MeshUniforms& mu = mp.u;
    const FrameUniforms& f = frame;
    gl.UniformMatrix4fv(mu.projection, 1, GL_FALSE, glm::value_ptr(f.projection));
    gl.Uniform1i(mu.texture, 0);
    gl.Uniform1i(mu.light_count, f.light_count);
    gl.Uniform1iv(mu.light_type, kMaxLights, f.type);
    gl.Uniform3fv(mu.light_color, kMaxLights, f.color);
    gl.Uniform1fv(mu.light_intensity, kMaxLights, f.intensity);
    gl.Uniform1fv(mu.light_ambient, kMaxLights, f.ambient);
    gl.Uniform3fv(mu.light_position, kMaxLights, f.position);
    gl.Uniform3fv(mu.light_direction, kMaxLights, f.direction);
    gl.Uniform3fv(mu.light_attenuation, kMaxLights, f.attenuation);
    gl.Uniform1fv(mu.light_radius, kMaxLights, f.radius);
    gl.Uniform1fv(mu.light_beam_width, kMaxLights, f.beam);
    gl.Uniform1fv(mu.light_cut_off, kMaxLights, f.cut);
    gl.Uniform1fv(mu.light_distance_scale, kMaxLights, f.distance_scale);
    gl.Uniform1i(mu.fog_type, f.fog_type);
    gl.Uniform3f(mu.fog_color, f.fog_color.x, f.fog_color.y, f.fog_color.z);
    gl.Uniform1f(mu.fog_range, f.fog_range);
    return {};
  }

  // The unlit lines and points program, made at its first use.
  Status use_line_program() {
    if (Status s = line_program_built(); !s) return s;
    gl.UseProgram(line_program);
    bound_mesh = nullptr;
    return {};
  }

  Status line_program_built() {
    if (!line_program) {
      if (Status s = program("lines.vert", "lines.frag", {}, line_program); !s) return s;
      auto u = [&](const char* name) { return gl.GetUniformLocation(line_program, name); };
      lu = {u("u_mvp"),           u("u_viewport"),  u("u_width"),    u("u_points"),
            u("u_vertex_colors"), u("u_color"),     u("u_alpha"),    u("u_model_view"),
            u("u_fog_type"),      u("u_fog_color"), u("u_fog_range")};
    }
    return {};
  }

  Status background_program_built() {
    if (background_program) return {};
    if (Status s = program("background.vert", "background.frag", {}, background_program); !s)
      return s;
    auto u = [&](const char* name) { return gl.GetUniformLocation(background_program, name); };
    bu = {u("u_mode"),         u("u_matrix"),       u("u_sky_count"),
          u("u_sky_color"),    u("u_sky_angle"),    u("u_ground_count"),
          u("u_ground_color"), u("u_ground_angle"), u("u_texture")};
    return {};
  }

  // The Background's geometry: a triangle covering the viewport (clip space), then the panorama
  // cube's six faces, two triangles each (Background space, the spec's orientation of each
  // image: clause 6.5). Its program is made at the first Background drawn.
  Status init_environment() {
    std::vector<float> v = {-1, -1, 0, 0, 0, 3, -1, 0, 0, 0, -1, 3, 0, 0, 0};  // x y z s t
    // Per face: the direction it faces, and the image's right and up seen from the centre.
    const Vec3 faces[6][3] = {
        {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}},   // front
        {{0, 0, 1}, {-1, 0, 0}, {0, 1, 0}},   // back
        {{-1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  // left
        {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},    // right
        {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},    // top: +Z up in the image
        {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}},  // bottom: -Z up in the image
    };
    for (const auto& [forward, right, up] : faces) {
      const float corners[6][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, -1}, {1, 1}, {-1, 1}};
      for (const auto& [x, y] : corners) {
        const Vec3 p = forward + x * right + y * up;
        v.insert(v.end(), {p.x, p.y, p.z, (x + 1) / 2, (y + 1) / 2});
      }
    }
    gl.GenVertexArrays(1, &background_vao);
    gl.GenBuffers(1, &background_vbo);
    gl.BindVertexArray(background_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, background_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float),
                           reinterpret_cast<const void*>(3 * sizeof(float)));
    gl.BindVertexArray(0);
    return {};
  }

  // The bound Background behind everything (clause 6.5): centred on the viewer, turned by the
  // view and by the Background's transform's rotation only. Nothing to do when clearing to
  // skyColor[0] already shows it.
  Status draw_background(const Camera& camera, float aspect) {
    const BackgroundData& b = meta.backdrop;
    if (!b.needs_drawing()) return {};
    if (Status s = background_program_built(); !s) return s;
    Mat4 rotation = view_matrix(camera);
    rotation[3] = {0, 0, 0, 1};
    if (b.node >= 0) {
      Mat4 m = transforms[b.node];
      m[3] = {0, 0, 0, 1};
      for (int c = 0; c < 3; ++c) {
        const float len = length(Vec3(m[c]));
        if (len > 0) m[c] /= len;
      }
      rotation = rotation * m;
    }
    // Planes around the unit cube seen from its centre, whatever the world's depth range.
    const Mat4 to_clip = projection_matrix(camera, aspect, 0.05f, 10.0f) * rotation;
    gl.UseProgram(background_program);
    bound_mesh = nullptr;
    gl.Disable(GL_DEPTH_TEST);
    gl.DepthMask(GL_FALSE);
    gl.Disable(GL_CULL_FACE);
    gl.BindVertexArray(background_vao);
    float colors[2][kMaxBackgroundColors * 3] = {}, angles[2][kMaxBackgroundColors] = {};
    const std::vector<Vec3>* bands[2] = {&b.sky_color, &b.ground_color};
    const std::vector<float>* band_angles[2] = {&b.sky_angle, &b.ground_angle};
    int counts[2] = {};
    for (int k = 0; k < 2; ++k) {
      counts[k] = static_cast<int>(std::min<std::size_t>(
          {bands[k]->size(), band_angles[k]->size() + 1, std::size_t(kMaxBackgroundColors)}));
      for (int i = 0; i < counts[k]; ++i) {
        const Vec3 c = (*bands[k])[i];
        colors[k][i * 3] = c.x, colors[k][i * 3 + 1] = c.y, colors[k][i * 3 + 2] = c.z;
        angles[k][i] = i > 0 ? (*band_angles[k])[i - 1] : 0;
      }
    }
    counts[0] = std::max(counts[0], 1);
    const Mat4 from_clip = glm::inverse(to_clip);
    gl.Uniform1i(bu.mode, 0);
    gl.UniformMatrix4fv(bu.matrix, 1, GL_FALSE, glm::value_ptr(from_clip));
    gl.Uniform1i(bu.sky_count, counts[0]);
    gl.Uniform3fv(bu.sky_color, kMaxBackgroundColors, colors[0]);
    gl.Uniform1fv(bu.sky_angle, kMaxBackgroundColors, angles[0]);
    gl.Uniform1i(bu.ground_count, counts[1]);
    gl.Uniform3fv(bu.ground_color, kMaxBackgroundColors, colors[1]);
    gl.Uniform1fv(bu.ground_angle, kMaxBackgroundColors, angles[1]);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    // The panorama in front of sky and ground; images with alpha let them show through.
    gl.Uniform1i(bu.mode, 1);
    gl.UniformMatrix4fv(bu.matrix, 1, GL_FALSE, glm::value_ptr(to_clip));
    gl.Uniform1i(bu.texture, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied (upload_texture)
    for (int face = 0; face < 6; ++face) {
      const int t = b.panorama[face];
      if (t < 0 || static_cast<std::size_t>(t) >= textures.size()) continue;
      gl.BindTexture(GL_TEXTURE_2D, textures[t].id);
      gl.DrawArrays(GL_TRIANGLES, 3 + face * 6, 6);
    }
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.Disable(GL_BLEND);
    gl.DepthMask(GL_TRUE);
    gl.Enable(GL_DEPTH_TEST);
    return {};
  }

  // The bound Fog (clause 6.19) for the frame: visibilityRange is in the Fog's coordinate
  // system, so it is scaled into eye units (the view is rigid). No range, no fog.
  void set_fog() {
    const FogData& f = meta.fog;
    const float range = f.visibility_range * (f.node >= 0 ? mean_scale(transforms[f.node]) : 1.0f);
    frame.fog_type = !(range > 0) ? 0 : f.type == FogData::Type::Linear ? 1 : 2;
    frame.fog_color = f.color;
    frame.fog_range = range;
  }

  // Points lines.vert reads per instance, from `offset` bytes into the bound array buffer: four
  // attributes for segments, two read twice for points.
  void instance_attributes(bool points, std::size_t offset) {
    const int stride = (points ? kPointFloats : kSegmentFloats) * sizeof(float);
    const int firsts[4] = {0, points ? 0 : 3, points ? 3 : 6, points ? 3 : 9};
    for (GLuint a = 0; a < 4; ++a) {
      gl.EnableVertexAttribArray(a);
      gl.VertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(offset + firsts[a] * sizeof(float)));
      gl.VertexAttribDivisor(a, 1);
    }
  }

  // A line set's segments (index pairs) or a point set's points, as lines.vert's instances.
  GpuMesh upload_unlit(const MeshData& m) {
    GpuMesh g;
    g.primitive = m.primitive;
    g.solid = false;
    const std::size_t n = m.positions.size();
    g.has_colors = m.colors.size() == n && n > 0;
    const bool points = m.primitive == Primitive::Points;
    std::vector<float> v;
    auto put = [&](std::uint32_t i) {
      const Vec3 p = i < n ? m.positions[i] : Vec3{};
      const vrml::Color c = g.has_colors && i < n ? m.colors[i] : vrml::Color{};
      v.insert(v.end(), {p.x, p.y, p.z});
      return c;
    };
    if (points) {
      v.reserve(m.indices.size() * kPointFloats);
      for (std::uint32_t i : m.indices) {
        const vrml::Color c = put(i);
        v.insert(v.end(), {c.r, c.g, c.b});
      }
    } else {
      v.reserve(m.indices.size() / 2 * kSegmentFloats);
      for (std::size_t k = 0; k + 1 < m.indices.size(); k += 2) {
        const vrml::Color c0 = put(m.indices[k]), c1 = put(m.indices[k + 1]);
        v.insert(v.end(), {c0.r, c0.g, c0.b, c1.r, c1.g, c1.b});
      }
    }
    g.count = static_cast<GLsizei>(v.size() / (points ? kPointFloats : kSegmentFloats));
    gl.GenVertexArrays(1, &g.vao);
    gl.BindVertexArray(g.vao);
    gl.GenBuffers(1, &g.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
                  GL_STATIC_DRAW);
    instance_attributes(points, 0);
    gl.BindVertexArray(0);
    return g;
  }

  // `skin`: the skin a skinned shape of this mesh follows (null: rigid).
  GpuMesh upload_mesh(const MeshData& m, const SkinData* skin) {
    if (m.primitive != Primitive::Triangles) return upload_unlit(m);
    GpuMesh g;
    g.primitive = m.primitive;
    g.solid = m.solid;
    g.count = static_cast<GLsizei>(m.indices.size());
    const std::size_t n = m.positions.size();
    g.has_colors = m.colors.size() == n && n > 0;
    g.has_texcoords = m.texcoords.size() == n && n > 0;
    if (m.glyph_atlas && g.has_texcoords && !m.glyph_atlas->empty()) {
      TextureData t;
      t.image = *m.glyph_atlas;
      t.components = 2;
      t.repeat_s = t.repeat_t = false;
      t.has_alpha = true;
      t.alpha = TextureAlpha::Blending;
      g.glyph_atlas = upload_texture(t).id;
    }
    const bool has_normals = m.normals.size() == n && n > 0;
    // One buffer, attribute arrays one after another.
    const std::size_t pos_bytes = n * sizeof(Vec3);
    const std::size_t nrm_bytes = has_normals ? n * sizeof(Vec3) : 0;
    const std::size_t col_bytes = g.has_colors ? n * sizeof(vrml::Color) : 0;
    const std::size_t tex_bytes = g.has_texcoords ? n * sizeof(vrml::Vec2f) : 0;
    // Skinned: each vertex takes the joints and weights of the skin point it was made from.
    std::vector<std::uint16_t> joints;
    std::vector<float> weights;
    g.skinned = skin && m.points.size() == n && n > 0;
    if (g.skinned) {
      joints.resize(n * kSkinInfluences);
      weights.resize(n * kSkinInfluences);
      const std::size_t points = skin->weights.size() / kSkinInfluences;
      for (std::size_t v = 0; v < n; ++v) {
        const std::size_t p = m.points[v];
        // hanim::build_skin covers every skinCoord point; one it lacked would follow the root,
        // as build_skin binds a point without weights.
        for (int i = 0; i < kSkinInfluences; ++i) {
          joints[v * kSkinInfluences + i] = p < points ? skin->joints[p * kSkinInfluences + i] : 0;
          weights[v * kSkinInfluences + i] =
              p < points ? skin->weights[p * kSkinInfluences + i] : (i == 0 ? 1.0f : 0.0f);
        }
      }
    }
    const std::size_t joint_bytes = joints.size() * sizeof(std::uint16_t);
    const std::size_t weight_bytes = weights.size() * sizeof(float);
    gl.GenVertexArrays(1, &g.vao);
    gl.BindVertexArray(g.vao);
    gl.GenBuffers(1, &g.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(pos_bytes + nrm_bytes + col_bytes + tex_bytes +
                                          joint_bytes + weight_bytes),
                  nullptr, GL_STATIC_DRAW);
    std::size_t offset = 0;
    auto attribute = [&](GLuint location, int size, const void* data, std::size_t bytes) {
      if (!bytes) {
        gl.DisableVertexAttribArray(location);
        return;
      }
      gl.BufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(offset),
                       static_cast<GLsizeiptr>(bytes), data);
      gl.EnableVertexAttribArray(location);
      gl.VertexAttribPointer(location, size, GL_FLOAT, GL_FALSE, 0,
                             reinterpret_cast<const void*>(offset));
      offset += bytes;
    };
    attribute(0, 3, m.positions.data(), pos_bytes);
    attribute(1, 3, m.normals.data(), nrm_bytes);
    attribute(2, 3, m.colors.data(), col_bytes);
    attribute(3, 2, m.texcoords.data(), tex_bytes);
    attribute(5, 4, weights.data(), weight_bytes);
    if (joint_bytes) {
      gl.BufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(offset),
                       static_cast<GLsizeiptr>(joint_bytes), joints.data());
      gl.EnableVertexAttribArray(4);
      gl.VertexAttribIPointer(4, 4, GL_UNSIGNED_SHORT, 0, reinterpret_cast<const void*>(offset));
      offset += joint_bytes;
    } else {
      gl.DisableVertexAttribArray(4);
    }
    gl.GenBuffers(1, &g.ibo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    if (n <= 65536) {
      // Half the index bytes to copy and fetch, for the common small mesh.
      std::vector<std::uint16_t> small(m.indices.begin(), m.indices.end());
      g.index_type = GL_UNSIGNED_SHORT;
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                    static_cast<GLsizeiptr>(small.size() * sizeof(std::uint16_t)), small.data(),
                    GL_STATIC_DRAW);
    } else {
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                    static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
                    m.indices.data(), GL_STATIC_DRAW);
    }
    gl.BindVertexArray(0);
    return g;
  }

  // `premultiply`: store colour times alpha (the panorama's faces, blended as such), so that
  // filtering next to clear texels does not darken or tint the edge.
  GpuTexture upload_texture(const TextureData& t, bool premultiply = false) {
    GpuTexture g;
    g.components = t.components;
    g.has_alpha = t.has_alpha;
    g.alpha = t.alpha;
    gl.GenTextures(1, &g.id);
    gl.BindTexture(GL_TEXTURE_2D, g.id);
    // GL's first row is t = 0, the bottom of the picture; Image rows run top to bottom.
    const int w = t.image.width, h = t.image.height;
    std::vector<std::uint8_t> flipped(t.image.rgba.size());
    for (int y = 0; y < h; ++y)
      std::memcpy(flipped.data() + static_cast<std::size_t>(y) * w * 4, t.image.pixel(0, h - 1 - y),
                  static_cast<std::size_t>(w) * 4);
    if (premultiply && t.has_alpha)
      for (std::size_t i = 0; i < flipped.size(); i += 4)
        for (int c = 0; c < 3; ++c)
          flipped[i + c] = static_cast<std::uint8_t>((flipped[i + c] * flipped[i + 3] + 127) / 255);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
    // The mipmap chain is made here rather than by glGenerateMipmap: llvmpipe implements that
    // with a blit shader it compiles on first use, about 100 ms of a small world's first frame.
    int lw = w, lh = h;
    std::vector<std::uint8_t> level = std::move(flipped), next;
    for (int l = 1; lw > 1 || lh > 1; ++l) {
      const int nw = std::max(1, lw / 2), nh = std::max(1, lh / 2);
      next.assign(static_cast<std::size_t>(nw) * nh * 4, 0);
      // Box filter over the 2x2 (or 2x1, 1x2) texels each new one covers; an odd last row or
      // column folds into its neighbour's (GL's floor sizes leave it without a texel of its own).
      for (int y = 0; y < nh; ++y)
        for (int x = 0; x < nw; ++x) {
          const int x0 = std::min(2 * x, lw - 1), x1 = std::min(2 * x + 1, lw - 1);
          const int y0 = std::min(2 * y, lh - 1), y1 = std::min(2 * y + 1, lh - 1);
          for (int c = 0; c < 4; ++c) {
            auto at = [&](int xx, int yy) {
              return int(level[(static_cast<std::size_t>(yy) * lw + xx) * 4 + c]);
            };
            next[(static_cast<std::size_t>(y) * nw + x) * 4 + c] = static_cast<std::uint8_t>(
                (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1) + 2) / 4);
          }
        }
      gl.TexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, nw, nh, 0, GL_RGBA, GL_UNSIGNED_BYTE, next.data());
      std::swap(level, next);
      lw = nw;
      lh = nh;
    }
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, t.repeat_s ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, t.repeat_t ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    return g;
  }

  static void mark_panorama(const BackgroundData& b, std::vector<bool>& panorama) {
    for (int t : b.panorama)
      if (t >= 0 && static_cast<std::size_t>(t) < panorama.size()) panorama[t] = true;
  }

  Status upload(const World& world) {
    // Meshes of the upload before whose identity (World::mesh_ids) the new world has: kept.
    std::vector<GpuMesh> before;
    std::vector<MeshData> before_meta;
    std::unordered_map<std::uint64_t, std::size_t> by_id;
    std::swap(before, meshes);
    before_meta.reserve(before.size());
    for (std::size_t i = 0; i < before.size(); ++i) {
      before_meta.push_back({});
      before_meta.back().primitive =
          i < meta.meshes.size() ? meta.meshes[i].primitive : Primitive::Triangles;
      before_meta.back().bounds = i < meta.meshes.size() ? meta.meshes[i].bounds : Bounds{};
      if (i < mesh_ids.size() && mesh_ids[i] != 0 && !before[i].skinned)
        by_id.emplace(mesh_ids[i], i);
    }
    // The rest freed first, as a full upload frees everything before it uploads.
    {
      std::unordered_map<std::uint64_t, std::size_t> wanted;
      for (const std::uint64_t id : world.mesh_ids)
        if (const auto it = by_id.find(id); it != by_id.end()) wanted.insert(*it);
      for (std::size_t i = 0; i < before.size(); ++i)
        if (const auto w = i < mesh_ids.size() ? wanted.find(mesh_ids[i]) : wanted.end();
            w == wanted.end() || w->second != i)
          free_mesh(before[i]);
      by_id = std::move(wanted);
    }
    free_world();
    meta = World();
    meta.nodes = world.nodes;
    meta.shapes = world.shapes;
    meta.lights = world.lights;
    meta.viewpoint = world.viewpoint;
    meta.headlight = world.headlight;
    meta.avatar_size = world.avatar_size;
    meta.visibility_limit = world.visibility_limit;
    meta.background = world.background;
    meta.backdrop = world.backdrop;
    meta.fog = world.fog;
    meta.skins = world.skins;
    meta.lods = world.lods;
    meta.billboards = world.billboards;
    meta.meshes.resize(world.meshes.size());
    meshes.reserve(world.meshes.size());
    // The skin each mesh follows (a mesh on a skinCoord belongs to that one skin).
    std::vector<const SkinData*> mesh_skin(world.meshes.size(), nullptr);
    for (const ShapeData& s : world.shapes)
      if (s.skin >= 0) mesh_skin[s.mesh] = &world.skins[s.skin];
    mesh_ids.assign(world.meshes.size(), 0);
    upload_stats = {};
    for (std::size_t i = 0; i < world.meshes.size(); ++i) {
      const std::uint64_t id = i < world.mesh_ids.size() ? world.mesh_ids[i] : 0;
      mesh_ids[i] = id;
      if (const auto it = id && !mesh_skin[i] ? by_id.find(id) : by_id.end(); it != by_id.end()) {
        meta.meshes[i] = std::move(before_meta[it->second]);
        meshes.push_back(std::exchange(before[it->second], GpuMesh{}));
        by_id.erase(it);
        ++upload_stats.meshes_kept;
        continue;
      }
      meta.meshes[i].primitive = world.meshes[i].primitive;
      meta.meshes[i].bounds = world.meshes[i].bounds;
      meshes.push_back(upload_mesh(world.meshes[i], mesh_skin[i]));
      ++upload_stats.meshes_uploaded;
    }
    for (GpuMesh& g : before) free_mesh(g);
    mesh_revisions.assign(world.meshes.size(), 0);
    for (std::size_t i = 0; i < world.meshes.size() && i < world.mesh_revisions.size(); ++i)
      mesh_revisions[i] = world.mesh_revisions[i];
    std::vector<bool> panorama(world.textures.size(), false);
    for (const BackgroundData* b : {&world.backdrop}) mark_panorama(*b, panorama);
    for (const BackgroundData& b : world.backgrounds) mark_panorama(b, panorama);
    for (std::size_t i = 0; i < world.textures.size(); ++i)
      textures.push_back(upload_texture(world.textures[i], panorama[i]));
    uploaded = true;
    if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
      return error(ErrorCode::GlError, "GL error " + std::to_string(e) + " while uploading");
    return {};
  }

  // Mesh `i` replaced by `m` (its GL objects made again: the vertex and index counts may be
  // others), skinned as the shapes of the mesh are.
  Status replace_mesh(std::size_t i, const MeshData& m) {
    const SkinData* skin = nullptr;
    for (const ShapeData& s : meta.shapes)
      if (s.mesh == static_cast<int>(i) && s.skin >= 0) skin = &meta.skins[s.skin];
    GpuMesh& g = meshes[i];
    free_mesh(g);
    g = upload_mesh(m, skin);
    if (i < mesh_ids.size()) mesh_ids[i] = 0;  // whose data: update_state says
    meta.meshes[i].primitive = m.primitive;
    meta.meshes[i].bounds = m.bounds;
    if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
      return error(ErrorCode::GlError, "GL error " + std::to_string(e) + " while uploading a mesh");
    return {};
  }

  // Drawn in the blended pass, last (TextureAlpha: an alpha-tested texture is drawn opaque).
  bool transparent(const ShapeData& s) const {
    if (s.mesh >= 0 && meshes[s.mesh].glyph_atlas) return true;  // a texture font: blended
    const GpuTexture* t = s.texture >= 0 ? &textures[s.texture] : nullptr;
    if (t && t->alpha == TextureAlpha::Test) return false;
    return s.material.transparency > 0 || (t && (t->alpha == TextureAlpha::Blending ||
                                                 (t->alpha == TextureAlpha::Auto && t->has_alpha)));
  }

  void set_lights(const Mat4& view, std::uint32_t& global_mask, std::uint32_t& headlight_bit) {
    FrameUniforms& f = frame;  // reset by draw
    int count = 0;
    global_mask = 0;
    headlight_bit = 0;
    auto put3 = [](float* a, int i, Vec3 v) {
      a[i * 3] = v.x;
      a[i * 3 + 1] = v.y;
      a[i * 3 + 2] = v.z;
    };
    for (const LightData& l : meta.lights) {
      if (count >= kMaxLights - 1) break;
      const Mat4 model = l.node >= 0 ? transforms[l.node] : Mat4{};
      const Mat4 mv = view * model;
      f.type[count] = static_cast<int>(l.type);
      if (l.type != LightData::Type::Directional) f.point_lights |= 1u << count;
      put3(f.color, count, l.color);
      // A light that is off keeps its slot (a scoped one's bit) and adds nothing.
      f.intensity[count] = l.on ? l.intensity : 0;
      f.ambient[count] = l.on ? l.ambient_intensity : 0;
      put3(f.position, count, transform_point(mv, l.location));
      put3(f.direction, count, normalize(transform_direction(mv, l.direction)));
      put3(f.attenuation, count, l.attenuation);
      // Radius and attenuation measure distance in the light's own units (clause 4.14.4).
      const float scale = mean_scale(model);
      f.radius[count] = l.radius;
      f.distance_scale[count] = scale > 0 ? 1 / scale : 1;
      f.beam[count] = l.beam_width;
      f.cut[count] = l.cut_off_angle;
      if (!l.scoped) global_mask |= 1u << count;
      ++count;
    }
    if (meta.headlight) {
      // The headlight: white, intensity 1, along the view direction (clause 6.29).
      f.type[count] = 0;
      put3(f.color, count, {1, 1, 1});
      f.intensity[count] = 1;
      put3(f.direction, count, {0, 0, -1});
      put3(f.attenuation, count, {1, 0, 0});
      headlight_bit = 1u << count;
      ++count;
    }
    f.light_count = count;
  }

  Status draw_surface(const ShapeData& s, const Mat4& view, std::uint32_t mask) {
    const GpuMesh& g = meshes[s.mesh];
    const bool skinned = g.skinned && s.skin >= 0;
    int mode = 0, alpha_mode = 0;
    static const glm::mat3 kIdentity(1.0f);
    const glm::mat3* texture_matrix = &s.texture_matrix;
    GLuint texture = 0;
    if (g.glyph_atlas) {
      // A texture font's coverage modulates the material colour (the Appearance has no texture).
      mode = 1;
      alpha_mode = static_cast<int>(TextureAlpha::Blending);
      texture_matrix = &kIdentity;
      texture = g.glyph_atlas;
    } else if (s.texture >= 0 && g.has_texcoords) {
      const GpuTexture& t = textures[s.texture];
      mode = t.components <= 2 ? 1 : 2;
      alpha_mode = static_cast<int>(t.alpha);
      texture = t.id;
    }
    const std::uint32_t lights = s.light_mask | mask;
    const unsigned variant = (skinned ? kSkinned : 0) |
                             (lights & frame.point_lights ? kPointLights : 0) |
                             (frame.fog_type ? kFog : 0) | (mode ? kTextured : 0);
    const MeshProgram* program = nullptr;
    if (Status st = use_mesh_program(variant, program); !st) return st;
    const MeshUniforms& mu = program->u;
    if (skinned) {
      // The skin's matrices of this frame with the shape's rest transform folded in.
      const std::vector<Mat4>& joints = skin_frame[s.skin];
      static_assert(sizeof(Mat4) == 16 * sizeof(float), "a Mat4 is a std140 mat4");
      joint_scratch.resize(std::min<std::size_t>(joints.size(), kMaxSkinJoints));
      for (std::size_t j = 0; j < joint_scratch.size(); ++j)
        joint_scratch[j] = mul_affine(joints[j], s.rest);
      gl.BufferSubData(GL_UNIFORM_BUFFER, 0,
                       static_cast<GLsizeiptr>(joint_scratch.size() * sizeof(Mat4)),
                       joint_scratch.data());
    }
    const Mat4 mv = skinned ? view : view * (s.node >= 0 ? transforms[s.node] : Mat4{});
    float nm[9];
    normal_matrix(mv, nm);
    gl.UniformMatrix4fv(mu.model_view, 1, GL_FALSE, glm::value_ptr(mv));
    gl.UniformMatrix3fv(mu.normal_matrix, 1, GL_FALSE, nm);
    gl.Uniform1i(mu.light_mask, static_cast<GLint>(lights));
    const MaterialData& m = s.material;
    gl.Uniform1i(mu.lit, m.lit ? 1 : 0);
    gl.Uniform3f(mu.diffuse, m.diffuse.x, m.diffuse.y, m.diffuse.z);
    gl.Uniform3f(mu.specular, m.specular.x, m.specular.y, m.specular.z);
    gl.Uniform3f(mu.emissive, m.emissive.x, m.emissive.y, m.emissive.z);
    gl.Uniform1f(mu.ambient_intensity, m.ambient_intensity);
    gl.Uniform1f(mu.shininess, m.shininess);
    gl.Uniform1f(mu.alpha, 1 - m.transparency);
    gl.Uniform1i(mu.vertex_colors, g.has_colors ? 1 : 0);
    if (texture) gl.BindTexture(GL_TEXTURE_2D, texture);
    gl.Uniform1i(mu.texture_mode, mode);
    gl.Uniform1i(mu.alpha_mode, alpha_mode);
    gl.UniformMatrix3fv(mu.texture_matrix, 1, GL_FALSE, glm::value_ptr(*texture_matrix));
    if (g.solid)
      gl.Enable(GL_CULL_FACE);
    else
      gl.Disable(GL_CULL_FACE);
    gl.BindVertexArray(g.vao);
    gl.DrawElements(GL_TRIANGLES, g.count, g.index_type, nullptr);
    return {};
  }

  void draw_unlit(const ShapeData& s, const Mat4& view, const Mat4& view_projection,
                  const DrawParams& p) {
    const GpuMesh& g = meshes[s.mesh];
    const Mat4 model = s.node >= 0 ? transforms[s.node] : Mat4{};
    const Mat4 mvp = view_projection * model, mv = view * model;
    gl.UniformMatrix4fv(lu.mvp, 1, GL_FALSE, glm::value_ptr(mvp));
    gl.UniformMatrix4fv(lu.model_view, 1, GL_FALSE, glm::value_ptr(mv));
    // Lines and points are not lit: their colour is emissiveColor (white without a Material).
    const Vec3 c = s.material.lit ? s.material.emissive : Vec3{1, 1, 1};
    gl.Uniform3f(lu.color, c.x, c.y, c.z);
    gl.Uniform1f(lu.alpha, 1 - s.material.transparency);
    gl.Uniform1i(lu.vertex_colors, g.has_colors ? 1 : 0);
    const bool points = g.primitive == Primitive::Points;
    gl.Uniform1i(lu.points, points ? 1 : 0);
    gl.Uniform1f(lu.width, pixels(points ? p.point_size : p.line_width));
    gl.BindVertexArray(g.vao);
    gl.DrawArraysInstanced(GL_TRIANGLES, 0, 6, g.count);
  }

  Status draw_overlay(const SkeletonOverlay& sk, const Mat4& view_projection, const DrawParams& p) {
    const std::size_t n = std::min(sk.positions.size(), sk.parents.size());
    if (n == 0) return {};
    if (Status s = use_line_program(); !s) return s;
    overlay_vertices.clear();
    auto put = [&](Vec3 p) { overlay_vertices.insert(overlay_vertices.end(), {p.x, p.y, p.z}); };
    const Vec3 lc = sk.line_color, pc = sk.point_color;
    for (std::size_t i = 0; i < n; ++i) {
      const int parent = sk.parents[i];
      if (parent < 0 || static_cast<std::size_t>(parent) >= n) continue;
      put(sk.positions[parent]);
      put(sk.positions[i]);
      overlay_vertices.insert(overlay_vertices.end(), {lc.x, lc.y, lc.z, lc.x, lc.y, lc.z});
    }
    const std::size_t segment_floats = overlay_vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      put(sk.positions[i]);
      overlay_vertices.insert(overlay_vertices.end(), {pc.x, pc.y, pc.z});
    }
    gl.BindVertexArray(overlay_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, overlay_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(overlay_vertices.size() * sizeof(float)),
                  overlay_vertices.data(), GL_STREAM_DRAW);
    gl.Uniform2f(lu.viewport, float(p.width), float(p.height));
    gl.UniformMatrix4fv(lu.mvp, 1, GL_FALSE, glm::value_ptr(view_projection));
    gl.Uniform1i(lu.fog_type, 0);  // the overlay is not part of the world
    gl.Uniform1i(lu.vertex_colors, 1);
    gl.Uniform1f(lu.alpha, 1);
    if (sk.on_top) gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    if (segment_floats) {
      instance_attributes(false, 0);
      gl.Uniform1i(lu.points, 0);
      gl.Uniform1f(lu.width, pixels(sk.line_width));
      gl.DrawArraysInstanced(GL_TRIANGLES, 0, 6,
                             static_cast<GLsizei>(segment_floats / kSegmentFloats));
    }
    instance_attributes(true, segment_floats * sizeof(float));
    gl.Uniform1i(lu.points, 1);
    gl.Uniform1f(lu.width, pixels(sk.point_size));
    gl.DrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(n));
    gl.Enable(GL_DEPTH_TEST);
    return {};
  }

  Status draw(const DrawParams& p) {
    if (!uploaded) return error(ErrorCode::NotUploaded, "draw before upload");
    if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
      return error(ErrorCode::BadSize, std::to_string(p.width) + "x" + std::to_string(p.height));
    // Billboards and LOD levels follow the camera (world.hpp).
    const Viewer viewer{p.camera.position, p.camera.orientation};
    compute_transforms(meta, p.overrides, &viewer, transforms);
    choose_lod_levels(meta, transforms, p.camera.position, lod_levels);
    skin_frame.resize(meta.skins.size());
    for (std::size_t k = 0; k < meta.skins.size(); ++k)
      skin_matrices(meta.skins[k], transforms, skin_frame[k]);
    Bounds bounds = world_bounds(meta, transforms);
    if (p.skeleton)
      for (const Vec3& v : p.skeleton->positions) bounds.add(v);
    float n = 0, f = 0;
    fit_depth_range(p.camera, bounds, n, f);
    const float aspect = float(p.width) / float(p.height);
    const Mat4 view = view_matrix(p.camera);
    const Mat4 proj = projection_matrix(p.camera, aspect, n, f);
    const Mat4 view_projection = proj * view;

    gl.Viewport(0, 0, p.width, p.height);
    gl.ClearColor(meta.background.x, meta.background.y, meta.background.z, 1);
    gl.DepthMask(GL_TRUE);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_BLEND);
    gl.FrontFace(GL_CCW);
    gl.CullFace(GL_BACK);
    Status st = draw_background(p.camera, aspect);
    if (st && p.draw_scene) st = draw_scene(view, proj, view_projection, p);
    if (st && p.skeleton) st = draw_overlay(*p.skeleton, view_projection, p);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    bound_mesh = nullptr;
    if (!st) return st;
    if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
      return error(ErrorCode::GlError, "GL error " + std::to_string(e) + " while drawing");
    return {};
  }

  Status draw_scene(const Mat4& view, const Mat4& proj, const Mat4& view_projection,
                    const DrawParams& p) {
    ++frame_serial;  // every mesh program's per-frame uniforms are stale
    frame = FrameUniforms{};
    frame.projection = proj;
    set_fog();
    std::uint32_t global_mask = 0, headlight_bit = 0;
    set_lights(view, global_mask, headlight_bit);
    const std::uint32_t mask = global_mask | headlight_bit;
    // Binding points belong to the context, which other renderers may share: bind ours here.
    gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, joint_ubo);
    gl.ActiveTexture(GL_TEXTURE0);
    // Rigid meshes leave a_joints (uvec4) disabled: its current value must then be an integer
    // one, or WebGL 2 refuses the draw (a float/int type mismatch; desktop GL only leaves the
    // value undefined, and mesh.vert reads it for skinned meshes alone). It is context state,
    // not VAO state, so it is set per frame.
    gl.VertexAttribI4ui(4, 0, 0, 0, 0);
    std::vector<std::pair<float, const ShapeData*>> later;
    for (const ShapeData& s : meta.shapes) {
      if (meshes[s.mesh].primitive != Primitive::Triangles || !lod_drawn(s, lod_levels)) continue;
      if (transparent(s)) {
        const Vec3 c = meta.meshes[s.mesh].bounds.center();
        const Vec3 e = transform_point(view * (s.node >= 0 ? transforms[s.node] : Mat4{}), c);
        later.emplace_back(e.z, &s);
        continue;
      }
      if (Status st = draw_surface(s, view, mask); !st) return st;
    }
    // Transparent surfaces last, far to near, without writing depth.
    if (!later.empty()) {
      std::sort(later.begin(), later.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      gl.Enable(GL_BLEND);
      gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      gl.DepthMask(GL_FALSE);
      Status st;
      for (const auto& [depth, s] : later)
        if (st = draw_surface(*s, view, mask); !st) break;
      gl.DepthMask(GL_TRUE);
      gl.Disable(GL_BLEND);
      if (!st) return st;
    }
    gl.BindTexture(GL_TEXTURE_2D, 0);
    bool unlit = false;
    for (const ShapeData& s : meta.shapes)
      unlit =
          unlit || (meshes[s.mesh].primitive != Primitive::Triangles && lod_drawn(s, lod_levels));
    if (!unlit) return {};
    if (Status st = use_line_program(); !st) return st;
    gl.Uniform2f(lu.viewport, float(p.width), float(p.height));
    gl.Uniform1i(lu.fog_type, frame.fog_type);
    gl.Uniform3f(lu.fog_color, frame.fog_color.x, frame.fog_color.y, frame.fog_color.z);
    gl.Uniform1f(lu.fog_range, frame.fog_range);
    gl.Disable(GL_CULL_FACE);
    for (const ShapeData& s : meta.shapes)
      if (meshes[s.mesh].primitive != Primitive::Triangles && lod_drawn(s, lod_levels))
        draw_unlit(s, view, view_projection, p);
    return {};
  }

  Status ensure_framebuffer(int w, int h, int samples) {
    samples = samples > 1 ? std::min(samples, static_cast<int>(max_samples)) : 0;
    if (fbo && w == fb_width && h == fb_height && samples == fb_samples) return {};
    free_framebuffer();
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.GenRenderbuffers(1, &color_rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, color_rb);
    if (samples)
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    else
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    gl.GenRenderbuffers(1, &depth_rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    if (samples)
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    else
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status == GL_FRAMEBUFFER_COMPLETE && samples) {
      // Multisampled pixels cannot be read directly: they are resolved into this one.
      gl.GenFramebuffers(1, &resolve_fbo);
      gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
      gl.GenRenderbuffers(1, &resolve_rb);
      gl.BindRenderbuffer(GL_RENDERBUFFER, resolve_rb);
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_rb);
      status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    }
    gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      free_framebuffer();
      gl.GetError();
      return error(ErrorCode::FramebufferIncomplete,
                   std::to_string(w) + "x" + std::to_string(h) + " with " +
                       std::to_string(samples) + " samples: status " + std::to_string(status));
    }
    fb_width = w;
    fb_height = h;
    fb_samples = samples;
    return {};
  }

  Status read_pixels(int w, int h, Image& out) {
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
      return error(ErrorCode::BadSize, std::to_string(w) + "x" + std::to_string(h));
    out = Image(w, h);
    std::vector<std::uint8_t> rows(out.rgba.size());
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    // GL rows run bottom to top; the picture is opaque whatever blending left in alpha.
    const std::size_t stride = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < h; ++y) {
      std::uint8_t* dst = out.rgba.data() + static_cast<std::size_t>(y) * stride;
      std::memcpy(dst, rows.data() + static_cast<std::size_t>(h - 1 - y) * stride, stride);
      for (int x = 0; x < w; ++x) dst[x * 4 + 3] = 255;
    }
    if (GLenum e = gl.GetError(); e != GL_NO_ERROR)
      return error(ErrorCode::GlError, "GL error " + std::to_string(e) + " while reading pixels");
    return {};
  }

  Status render_image(const DrawParams& p, Image& out, int samples) {
    if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
      return error(ErrorCode::BadSize, std::to_string(p.width) + "x" + std::to_string(p.height));
    if (Status s = ensure_framebuffer(p.width, p.height, samples); !s) return s;
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    Status s = draw(p);
    if (s) {
      if (fb_samples) {
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
        gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
        gl.BlitFramebuffer(0, 0, p.width, p.height, 0, 0, p.width, p.height, GL_COLOR_BUFFER_BIT,
                           GL_NEAREST);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo);
      } else {
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
      }
      gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
      s = read_pixels(p.width, p.height, out);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    return s;
  }
};

Status Renderer::prepare(int samples, int width, int height) {
  Impl& r = *impl_;
  // A lit triangle in front of a default camera: the program and state of most frames. (Lines
  // and points compile variants of their own, which most humanoid worlds never need.)
  World tiny;
  MeshData tri;
  tri.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  tri.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  tri.indices = {0, 1, 2};
  for (const Vec3& p : tri.positions) tri.bounds.add(p);
  tiny.meshes = {tri};
  ShapeData s;
  s.mesh = 0;
  tiny.shapes.push_back(s);
  World saved_meta;
  std::vector<GpuMesh> saved_meshes;
  std::vector<GpuTexture> saved_textures;
  const bool saved_uploaded = r.uploaded;
  std::swap(saved_meta, r.meta);
  std::swap(saved_meshes, r.meshes);
  std::swap(saved_textures, r.textures);
  std::vector<std::uint32_t> saved_revisions;
  std::vector<std::uint64_t> saved_ids;
  std::swap(saved_revisions, r.mesh_revisions);
  std::swap(saved_ids, r.mesh_ids);
  const UploadStats saved_stats = r.upload_stats;
  Status st = r.upload(tiny);
  if (st) {
    DrawParams p;
    p.width = width;
    p.height = height;
    p.camera.position = {0, 0, 5};
    Image ignored;
    st = r.render_image(p, ignored, samples);
  }
  r.free_world();
  std::swap(saved_meta, r.meta);
  std::swap(saved_meshes, r.meshes);
  std::swap(saved_textures, r.textures);
  std::swap(saved_revisions, r.mesh_revisions);
  std::swap(saved_ids, r.mesh_ids);
  r.upload_stats = saved_stats;
  r.uploaded = saved_uploaded;
  return st;
}

Status Renderer::build_programs() {
  Impl& r = *impl_;
  for (unsigned v = 0; v < kMeshVariants; ++v) {
    const MeshProgram* built = nullptr;
    if (Status s = r.mesh_program(v, built); !s) return s;
  }
  if (Status s = r.line_program_built(); !s) return s;
  return r.background_program_built();
}

int Renderer::programs_built() const {
  const Impl& r = *impl_;
  int n = (r.line_program ? 1 : 0) + (r.background_program ? 1 : 0);
  for (const MeshProgram& m : r.mesh_programs) n += m.id ? 1 : 0;
  return n;
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

std::unique_ptr<Renderer> Renderer::create(const ProcResolver& resolver, Status& status) {
  auto impl = std::make_unique<Impl>();
  std::string missing;
  if (!detail::load_gl(impl->gl, resolver, missing)) {
    // Nothing was made, so ~Impl makes no GL call through the incomplete table.
    status = error(ErrorCode::GlFunctionMissing, missing + " could not be resolved");
    return nullptr;
  }
  status = impl->init();
  if (!status) return nullptr;
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

const RendererInfo& Renderer::info() const {
  return impl_->info;
}
Status Renderer::upload(const World& world) {
  return impl_->upload(world);
}
UploadStats Renderer::upload_stats() const {
  return impl_->upload_stats;
}
Status Renderer::update_state(const World& world) {
  Impl& i = *impl_;
  if (!i.uploaded) return error(ErrorCode::NotUploaded, "update_state before upload");
  if (world.nodes.size() != i.meta.nodes.size() || world.shapes.size() != i.meta.shapes.size() ||
      world.lods.size() != i.meta.lods.size())
    return error(ErrorCode::SizeMismatch, "update_state with another world than the uploaded one");
  for (std::size_t n = 0; n < world.lods.size(); ++n) i.meta.lods[n].which = world.lods[n].which;
  for (std::size_t n = 0; n < world.nodes.size(); ++n) i.meta.nodes[n].local = world.nodes[n].local;
  for (std::size_t n = 0; n < world.shapes.size(); ++n) {
    i.meta.shapes[n].material = world.shapes[n].material;
    i.meta.shapes[n].texture_matrix = world.shapes[n].texture_matrix;
  }
  // Lights' fields and the bound Viewpoint (the camera a caller asks default_camera for).
  if (world.lights.size() == i.meta.lights.size()) i.meta.lights = world.lights;
  i.meta.viewpoint = world.viewpoint;
  // The bound Background, Fog and NavigationInfo (WorldUpdater::apply_bindings); the panorama
  // textures of every Background were uploaded.
  i.meta.headlight = world.headlight;
  i.meta.avatar_size = world.avatar_size;
  i.meta.visibility_limit = world.visibility_limit;
  i.meta.background = world.background;
  i.meta.backdrop = world.backdrop;
  for (int& t : i.meta.backdrop.panorama)
    if (t >= static_cast<int>(i.textures.size())) t = -1;
  i.meta.fog = world.fog;
  // Meshes a WorldUpdater rebuilt: uploaded again (their vertex data is in `world` then).
  const std::size_t count =
      std::min({world.mesh_revisions.size(), world.meshes.size(), i.mesh_revisions.size()});
  for (std::size_t m = 0; m < count; ++m)
    if (world.mesh_revisions[m] != i.mesh_revisions[m]) {
      if (Status s = i.replace_mesh(m, world.meshes[m]); !s) return s;
      i.mesh_revisions[m] = world.mesh_revisions[m];
      if (m < world.mesh_ids.size() && m < i.mesh_ids.size()) i.mesh_ids[m] = world.mesh_ids[m];
    }
  return {};
}

Status Renderer::replace_mesh(int index, const MeshData& mesh) {
  Impl& i = *impl_;
  if (!i.uploaded) return error(ErrorCode::NotUploaded, "replace_mesh before upload");
  if (index < 0 || static_cast<std::size_t>(index) >= i.meshes.size())
    return error(ErrorCode::SizeMismatch, "replace_mesh of mesh " + std::to_string(index) + " of " +
                                              std::to_string(i.meshes.size()));
  return i.replace_mesh(static_cast<std::size_t>(index), mesh);
}

Status Renderer::draw(const DrawParams& params) {
  return impl_->draw(params);
}
Status Renderer::render_image(const DrawParams& params, Image& out, int samples) {
  return impl_->render_image(params, out, samples);
}
Status Renderer::read_pixels(int width, int height, Image& out) {
  return impl_->read_pixels(width, height, out);
}

Camera Renderer::default_camera(float aspect) const {
  compute_transforms(impl_->meta, nullptr, impl_->transforms);
  return render::default_camera(impl_->meta, impl_->transforms, aspect);
}

Bounds Renderer::bounds(const TransformOverrides* overrides) const {
  compute_transforms(impl_->meta, overrides, impl_->transforms);
  return world_bounds(impl_->meta, impl_->transforms);
}

Bounds Renderer::subtree_bounds(const vrml::Node* source,
                                const TransformOverrides* overrides) const {
  compute_transforms(impl_->meta, overrides, impl_->transforms);
  return render::subtree_bounds(impl_->meta, impl_->transforms, source);
}

}  // namespace hanim::render
