// hanim-view --headless: OSMesa context, offscreen frames, PNG files and a contact sheet.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <thread>

#include "hanim/render/osmesa_context.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {

bool make_parent_dir(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return true;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  return !ec;
}

}  // namespace

int run_headless(const Options& opt) {
  // The GL context is made, and its shaders compiled, on a thread while this one parses: the
  // two take comparable time for small worlds, and llvmpipe compiles at the first draw.
  const double t0 = now_seconds();
  render::Status status;
  std::unique_ptr<render::OsMesaContext> context;
  std::unique_ptr<render::Renderer> renderer;
  double gl_ready = 0;
  auto make_gl = [&](bool on_thread) {
    context = render::OsMesaContext::create(status);
    if (!context) return;
    renderer = render::Renderer::create(context->resolver(), status);
    if (renderer) status = renderer->prepare(opt.samples, opt.width, opt.height);
    if (status && on_thread) status = context->release();
    gl_ready = now_seconds();
  };
  std::thread gl_thread;
  try {
    gl_thread = std::thread(make_gl, true);
  } catch (const std::system_error&) {
    make_gl(false);  // no thread to be had: one after the other
  }
  Loaded loaded;
  const int load_status = load_world(opt, loaded);
  const double loaded_at = now_seconds();
  if (gl_thread.joinable()) gl_thread.join();
  if (load_status != 0) return load_status;
  if (status && context) status = context->make_current();
  if (!status || !renderer) {
    std::fprintf(stderr, "hanim-view: %s\n", render::format(status).c_str());
    return 1;
  }
  const double t1 = now_seconds();
  double t2 = t1;
  const float aspect = float(opt.width) / float(opt.height);
  Animator animator;
  WorldRun run;
  render::Camera camera;
  std::vector<Vec3> joints;  // the skeleton overlay's positions, when it is drawn
  OverlayJoints shown;       // whose (every humanoid the motion plays on)
  render::SkeletonOverlay overlay;
  // Everything after the parse, for the world given and for a world an Anchor links to: the
  // upload, the motion, the runtime from the world's load at time `t0`, the camera and overlay.
  const auto open_world = [&](const Options& o, double t0) {
    if (render::Status s = renderer->upload(loaded.world); !s) {
      std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
      return 1;
    }
    // Picking (--events) needs the meshes; without it they are on the GPU only.
    if (opt.events.empty()) {
      loaded.world.meshes.clear();
      loaded.world.meshes.shrink_to_fit();
    }
    t2 = now_seconds();
    if (const int m = prepare_motion(o, loaded, animator); m != 0) return m;
    if (const int r = run.start(o, loaded); r != 0) return r;
    if (animator.active) animator.drive(run);
    run.navigated_to = t0;
    const std::vector<Vec3> rest_joints = skeleton_positions(loaded);
    // The camera does not depend on the pose (--follow moves it along with the root below).
    camera = choose_camera(o, loaded, *renderer, aspect, rest_joints);
    // The world's load: its first timestamp, before its first frame is drawn.
    run.set_viewer(camera, aspect);
    run.feed_events(t0, camera, opt.width, opt.height, loaded);
    animator.post_all(t0, run);
    run.advance(t0, loaded, *renderer);
    run.loaded_at(loaded, camera);  // the camera chosen above stands, or a link's Viewpoint
    const bool bare = humanoid_without_geometry(loaded, *renderer);
    if (bare && !o.skeleton && !o.quiet)
      std::fprintf(stderr, "hanim-view: humanoid '%s' draws no geometry; drawing its skeleton\n",
                   loaded.humanoid_name.c_str());
    shown = o.skeleton || bare ? overlay_joints(loaded, animator) : OverlayJoints{};
    joints = skeleton_positions(loaded, shown);
    overlay.positions = joints;
    overlay.parents = shown.parents;
    if (o.skeleton && joints.empty() && !o.quiet)
      std::fprintf(stderr, "hanim-view: warning: no humanoid in '%s'; no skeleton to draw\n",
                   o.world.c_str());
    return 0;
  };
  // The world runs from its load at time 0, whatever the first frame drawn: frame N shows the
  // world after every frame time up to N / fps, so a run is the same from any first frame.
  if (const int r = open_world(opt, 0); r != 0) return r;
  // A link followed (an Anchor clicked, Browser.loadURL): that world replaces this one at world
  // time `t`, without the motion or --clip given for the first, the --events going on.
  const auto follow_link = [&](double t) {
    Options o;
    if (!run.follow_link(opt, loaded, o)) return 0;
    animator = Animator{};
    return open_world(o, t);
  };
  // Each world step: the camera moved by the navigation keys held since the last step, the
  // viewer where the camera is, the --events up to its time (each at its own time, picked with
  // the camera and the world as it stands), the motion's frame at that time as events into the
  // Joints, then the cascade; then a link it followed.
  const auto step = [&](double t) {
    run.navigate(t, camera, loaded);
    run.set_viewer(camera, aspect);
    run.feed_events(t, camera, opt.width, opt.height, loaded);
    animator.post_all(t, run);
    const bool moved = run.advance(t, loaded, *renderer);
    run.bound_camera(loaded, camera);
    if (run.next_world.empty()) return moved ? 0 : -1;
    return follow_link(t);
  };
  int ran_to = 0;  // the last frame whose time the world has run

  const int first = opt.frames_given ? opt.first_frame : 0;
  const int last = opt.frames_given ? opt.last_frame : 0;
  const int count = last - first + 1;

  // Contact sheet cells are kept already shrunk, so long runs do not hold every full frame.
  int columns = opt.columns > 0 ? opt.columns : static_cast<int>(std::ceil(std::sqrt(count)));
  columns = std::min(columns, count);
  const int max_sheet_width = 2048;
  int factor = 1;
  while (factor < opt.width && (opt.width / factor + 2) * columns + 2 > max_sheet_width) ++factor;
  std::vector<render::Image> cells;
  std::vector<std::string> labels;

  double pose_time = 0, draw_time = 0, write_time = 0, last_report = now_seconds();
  render::Image image;
  for (int frame = first; frame <= last; ++frame) {
    const double time = frame / opt.fps;  // presentation time, never the wall clock
    render::DrawParams params;
    params.width = opt.width;
    params.height = opt.height;
    params.line_width = opt.line_width;
    const double p0 = now_seconds();
    bool world_moved = false;
    for (; ran_to < frame; ++ran_to) {
      const int r = step((ran_to + 1) / opt.fps);
      if (r > 0) return r;
      world_moved |= r == 0;
    }
    if (world_moved && !joints.empty()) {
      joints = skeleton_positions(loaded, shown);
      overlay.positions = joints;
    }
    params.camera = camera;
    if (opt.follow && animator.active)
      params.camera.position = params.camera.position + animator.travel_at(time);
    params.skeleton = joints.empty() ? nullptr : &overlay;
    const double a = now_seconds();
    pose_time += a - p0;
    if (render::Status s = renderer->render_image(params, image, opt.samples); !s) {
      std::fprintf(stderr, "hanim-view: frame %d: %s\n", frame, render::format(s).c_str());
      return 1;
    }
    const double b = now_seconds();
    draw_time += b - a;
    if (opt.timing && count > 1)
      std::fprintf(stderr, "timing: frame %d drawn in %.1f ms\n", frame, (b - a) * 1e3);
    if (!opt.out.empty()) {
      std::string path;
      format_frame_path(opt.out, frame, path);
      if (!make_parent_dir(path)) {
        std::fprintf(stderr, "hanim-view: cannot make the directory for '%s'\n", path.c_str());
        return 1;
      }
      if (render::Status s = render::write_png(image, path); !s) {
        std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
        return 1;
      }
    }
    if (!opt.contact_sheet.empty()) {
      cells.push_back(render::downscale(image, factor));
      char label[64];
      std::snprintf(label, sizeof label, "%d T=%.2f", frame, frame / opt.fps);
      labels.emplace_back(label);
    }
    write_time += now_seconds() - b;
    if (!opt.quiet && count > 1 && (now_seconds() - last_report > 0.5 || frame == last)) {
      std::fprintf(stderr, "hanim-view: frame %d/%d\n", frame - first + 1, count);
      last_report = now_seconds();
    }
  }
  if (!opt.contact_sheet.empty()) {
    render::Image sheet;
    render::Status s = render::make_contact_sheet(cells, labels, columns, 0, sheet);
    if (s && !make_parent_dir(opt.contact_sheet))
      s = render::error(render::ErrorCode::FileWrite,
                        "cannot make the directory for '" + opt.contact_sheet + "'");
    if (s) s = render::write_png(sheet, opt.contact_sheet);
    if (!s) {
      std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
      return 1;
    }
  }
  if (opt.timing)
    std::fprintf(stderr,
                 "timing: context and shaders %.1f ms on a thread (%s; waited %.1f ms for it), "
                 "upload %.1f ms, pose %.1f ms, draw %.1f ms, write %.1f ms for %d frame(s); "
                 "%.1f frames/s posed and drawn; total %.1f ms since start\n",
                 (gl_ready - t0) * 1e3, renderer->info().version.c_str(),
                 std::max(0.0, gl_ready - loaded_at) * 1e3, (t2 - t1) * 1e3, pose_time * 1e3,
                 draw_time * 1e3, write_time * 1e3, count,
                 count / std::max(pose_time + draw_time, 1e-9), now_seconds() * 1e3);
  // Done: everything is written. Leaving without destructors saves tens of ms on big worlds
  // (freeing the parsed scene, the GPU copies and the context); the OS reclaims it all at once.
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(0);
}

}  // namespace hanim::view
