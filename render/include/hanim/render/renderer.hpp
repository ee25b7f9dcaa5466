// Draws a World with OpenGL 3.3 core, or OpenGL ES 3.0 / WebGL 2 (GLSL ES 3.00 shaders generated
// from the same files), through function pointers resolved for the caller's current context
// (OSMesaGetProcAddress, glfwGetProcAddress, eglGetProcAddress, webgl_proc_resolver() of
// webgl.hpp, ...): the library never calls a linked gl* symbol and never makes a context or a
// window.
//
// Threading and lifetime: a Renderer belongs to the context that was current when it was made;
// every call, including the destructor (which frees its GL objects), needs that context current
// on the calling thread.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hanim/render/camera.hpp"
#include "hanim/render/image.hpp"
#include "hanim/render/status.hpp"
#include "hanim/render/world.hpp"

namespace hanim::render {

using GlFunction = void (*)();
// Returns the entry point called `name` ("glDrawElements") for the current context, or null.
using ProcResolver = std::function<GlFunction(const char* name)>;

// Lines from each joint to its parent and a point at each joint, drawn over the scene.
// Spans point into the caller's arrays for the draw call.
struct SkeletonOverlay {
  std::span<const Vec3> positions;  // model space
  std::span<const int> parents;     // same length; -1 for a root
  Vec3 line_color{1.0f, 0.85f, 0.1f};
  Vec3 point_color{1.0f, 0.2f, 0.1f};
  float line_width = 1;  // pixels
  float point_size = 6;  // pixels
  bool on_top = true;    // ignore depth (visible through the body)
};

struct DrawParams {
  int width = 0, height = 0;  // viewport, pixels
  Camera camera;  // also what Billboards turn to and LOD levels are chosen by (world.hpp)
  const TransformOverrides* overrides = nullptr;  // optional, see world.hpp
  const SkeletonOverlay* skeleton = nullptr;      // optional
  bool draw_scene = true;                         // false: background and overlay only
  // IndexedLineSet lines and PointSet points, in pixels whatever the distance (VRML97 leaves
  // both to the browser, at least one pixel: smaller values, NaN included, draw 1). The
  // defaults are view3dscene's (Castle's LineWidth 2 and PointSize 3), so pictures agree with it.
  float line_width = 2;
  float point_size = 3;
};

// What the last Renderer::upload did with the world's meshes.
struct UploadStats {
  std::size_t meshes_uploaded = 0;  // from World::meshes
  std::size_t meshes_kept = 0;      // the GPU copy of the upload before (World::mesh_ids)
};

struct RendererInfo {
  std::string version;   // GL_VERSION
  std::string renderer;  // GL_RENDERER
  int major = 0, minor = 0;
  bool es = false;  // an OpenGL ES (or WebGL) context, drawn with the GLSL ES 3.00 shaders
};

class Renderer {
 public:
  // Loads the GL functions through `resolver` and builds the plainest surface program (GLSL ES
  // 3.00 shaders when GL_VERSION starts "OpenGL ES"); the other programs are built at the first
  // draw that needs one (build_programs). Null with `status` set (GlFunctionMissing,
  // GlVersionTooOld: under 3.3, or ES 3.0; ShaderCompile, ShaderLink) on failure.
  [[nodiscard]] static std::unique_ptr<Renderer> create(const ProcResolver& resolver,
                                                        Status& status);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RendererInfo& info() const;

  // Draws a one-triangle scene with render_image at width x height and `samples`, so that
  // drivers which compile shaders lazily at the first draw (Mesa's llvmpipe does, for tens to
  // hundreds of ms) do it now, and the offscreen framebuffer exists: e.g. on a thread while the
  // world is still being parsed. Leaves an uploaded world as it was.
  [[nodiscard]] Status prepare(int samples, int width, int height);

  // Builds every program now: the surface program's variants (skinned, lit by point or spot
  // lights, fogged, textured: each shape's draw uses the one with just the code it needs), the
  // lines and points program and the Background's. Without this call each is built at the first
  // draw that needs it, since a software GL (SwiftShader, llvmpipe) spends time on every program
  // at its first draw, and most worlds need one or two; a draw fails then as create would, with
  // ShaderCompile or ShaderLink. For callers that would rather wait once, and for tests.
  [[nodiscard]] Status build_programs();
  // How many GL programs are built so far (1 after create; 18 after build_programs).
  [[nodiscard]] int programs_built() const;

  // Copies what drawing needs from `world` and uploads its meshes and textures once (replacing a
  // previous upload). The world may be destroyed afterwards; its scene must stay alive while
  // TransformOverrides keyed by its nodes are used. GlError (e.g. out of memory) on failure.
  // A mesh whose World::mesh_ids entry is one the previous upload holds (a World built again by
  // rebuild_world from the uploaded one; update_state counts its rebuilt meshes in) keeps that
  // GPU copy and is not read from world.meshes, which may have no vertex data for it then.
  [[nodiscard]] Status upload(const World& world);
  [[nodiscard]] UploadStats upload_stats() const;

  // Takes the per-frame state of `world` that a WorldUpdater rewrites (WorldNode::local,
  // ShapeData::material and texture_matrix, a Switch's WorldLod::which, the lights' fields, the
  // bound Viewpoint, Background, Fog and headlight; world_update.hpp) into the uploaded copy:
  // `world` is the World uploaded, its vertex data may be gone. GL calls only for the meshes a
  // WorldUpdater rebuilt (World::mesh_revisions not the uploaded ones), which are uploaded again
  // (replace_mesh) from world.meshes. NotUploaded before upload, SizeMismatch when its node, shape
  // or LOD count is not the uploaded one's (nothing is taken then), GlError from an upload.
  [[nodiscard]] Status update_state(const World& world);

  // Replaces the vertex and index data of uploaded mesh `index` (World::meshes) with `mesh`,
  // whose counts may differ; its shapes draw it from the next draw on, skinned when they are
  // (mesh.points then as the skin needs). The bounds follow. NotUploaded, SizeMismatch for an
  // index outside the uploaded meshes, GlError (e.g. out of memory).
  [[nodiscard]] Status replace_mesh(int index, const MeshData& mesh);

  // Draws into the framebuffer bound now (0: the window's), viewport 0,0,width,height, clearing
  // it to the world's background. Fails with NotUploaded before upload, BadSize outside
  // 1..16384, GlError when the driver reported one, ShaderCompile or ShaderLink when a program
  // it needed for the first time did not build (build_programs).
  [[nodiscard]] Status draw(const DrawParams& params);
  // Draws into an internal offscreen framebuffer of params.width x params.height (multisampled
  // when `samples` > 1, clamped to what the driver offers; kept for the next call of the same
  // size) and reads it back into `out` (rows top to bottom, alpha 255). As draw, plus
  // FramebufferIncomplete.
  [[nodiscard]] Status render_image(const DrawParams& params, Image& out, int samples = 4);
  // Reads the bound read framebuffer (e.g. the window's back buffer) into `out`, rows top to
  // bottom. BadSize, GlError.
  [[nodiscard]] Status read_pixels(int width, int height, Image& out);

  // The camera for the uploaded world: its first Viewpoint, or the VRML default one (see
  // render::default_camera); frame_bounds(bounds(), aspect) frames all its geometry.
  [[nodiscard]] Camera default_camera(float aspect) const;
  // Model-space bounds of the uploaded world's geometry with `overrides` applied (or none).
  [[nodiscard]] Bounds bounds(const TransformOverrides* overrides = nullptr) const;
  // The same for the shapes below `source` only (see subtree_bounds in world.hpp), e.g. one
  // humanoid to frame.
  [[nodiscard]] Bounds subtree_bounds(const vrml::Node* source,
                                      const TransformOverrides* overrides = nullptr) const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hanim::render
