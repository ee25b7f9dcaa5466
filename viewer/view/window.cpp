// hanim-view in a GLFW window (OpenGL 3.3 core): orbit, zoom, frame, screenshot.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "hanim/render/camera.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {

struct WindowState {
  const Options* opt = nullptr;
  render::Renderer* renderer = nullptr;
  const Loaded* loaded = nullptr;
  Animator* animator = nullptr;   // set once the motion is prepared
  std::vector<Vec3> rest_joints;  // the skeleton at rest, framed when nothing else can be
  render::Camera camera;
  Vec3 target;  // orbit centre
  bool skeleton = false;
  bool playing = true;
  double clip_time = 0;   // presentation time of the motion, seconds
  double step_frame = 0;  // one frame of the motion, seconds (arrow keys)
  bool dragging = false, zooming = false, panning = false;
  double last_x = 0, last_y = 0;
  float aspect = 1;
  // The world's pointing sensors: the left button goes to them where they are under it.
  WorldRun* run = nullptr;
  double world_time = 0;
  bool sensor_held = false;  // the left button went down over a sensor
};

// The cursor in framebuffer pixels (window units scaled, for dense framebuffers).
void cursor_pixels(GLFWwindow* w, double x, double y, float& px, float& py, int& fw, int& fh) {
  glfwGetFramebufferSize(w, &fw, &fh);
  int wx = 0, wy = 0;
  glfwGetWindowSize(w, &wx, &wy);
  px = float(x * (wx > 0 ? double(fw) / wx : 1));
  py = float(y * (wy > 0 ? double(fh) / wy : 1));
}

// Gives the runtime the pointer; true when a sensor takes it there.
bool send_pointer(GLFWwindow* w, WindowState& s, bool down, double x, double y) {
  if (!s.run || !s.run->has_pointer_sensors) return false;
  float px, py;
  int fw, fh;
  cursor_pixels(w, x, y, px, py, fw, fh);
  return s.run->pointer(s.world_time, down, px, py, s.camera, fw, fh, *s.loaded);
}

// The point the camera orbits: the centre of the geometry, moved onto the view axis at its
// distance, so orbiting from a Viewpoint does not jump.
Vec3 orbit_target(const render::Camera& c, const render::Bounds& b) {
  if (b.empty()) return c.position + rotate(c.orientation, Vec3{0, 0, -10});
  const Vec3 forward = rotate(c.orientation, Vec3{0, 0, -1});
  const float d = std::max(dot(b.center() - c.position, forward), 1e-3f);
  return c.position + forward * d;
}

// The camera of --camera, or of the key pressed: f frames everything, h the humanoid.
void reset_camera(WindowState& s, std::optional<CameraChoice> choice = std::nullopt) {
  Options o = *s.opt;
  if (choice) o.camera = *choice;
  s.camera = choose_camera(o, *s.loaded, *s.renderer, s.aspect, s.rest_joints);
  render::Bounds b = s.renderer->bounds();
  if (b.empty())
    for (const Vec3& p : s.rest_joints) b.add(p);  // a skeleton-only figure: orbit about it
  s.target = orbit_target(s.camera, b);
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  auto& s = *static_cast<WindowState*>(glfwGetWindowUserPointer(w));
  // WALK and FLY: the arrows and Page Up/Down move the eye while held (NavigationInfo).
  const bool walking = s.run && (s.run->navigation.mode == Navigation::Mode::Walk ||
                                 s.run->navigation.mode == Navigation::Mode::Fly);
  if (walking && action != GLFW_REPEAT) {
    const char* name = key == GLFW_KEY_UP          ? "Up"
                       : key == GLFW_KEY_DOWN      ? "Down"
                       : key == GLFW_KEY_LEFT      ? "Left"
                       : key == GLFW_KEY_RIGHT     ? "Right"
                       : key == GLFW_KEY_PAGE_UP   ? "PageUp"
                       : key == GLFW_KEY_PAGE_DOWN ? "PageDown"
                                                   : nullptr;
    if (bool* held = name ? navigation_key(s.run->keys, name) : nullptr) {
      *held = action == GLFW_PRESS;
      return;
    }
  }
  if (action != GLFW_PRESS) return;
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) glfwSetWindowShouldClose(w, GLFW_TRUE);
  if (key == GLFW_KEY_F) reset_camera(s, CameraChoice::Frame);
  if (key == GLFW_KEY_H) reset_camera(s, CameraChoice::Humanoid);
  if (key == GLFW_KEY_R) reset_camera(s, CameraChoice::Viewpoint);
  if (key == GLFW_KEY_S) s.skeleton = !s.skeleton;
  if (key == GLFW_KEY_SPACE) s.playing = !s.playing;
  // Stepping a frame: the arrows (when they do not walk), or '.' and ','.
  const bool next = key == GLFW_KEY_RIGHT || key == GLFW_KEY_PERIOD;
  if (next || key == GLFW_KEY_LEFT || key == GLFW_KEY_COMMA) {
    s.playing = false;  // stepping pauses
    s.clip_time += next ? s.step_frame : -s.step_frame;
  }
  // A stream's representation: 1..9 force the manifest's i-th, 0 or a the automatic choice.
  int choice = -2;
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9) choice = key - GLFW_KEY_1;
  if (key >= GLFW_KEY_KP_1 && key <= GLFW_KEY_KP_9) choice = key - GLFW_KEY_KP_1;
  if (key == GLFW_KEY_0 || key == GLFW_KEY_KP_0 || key == GLFW_KEY_A) choice = -1;
  if (choice > -2 && s.animator) {
    std::string message;
    const bool ok = s.animator->choose_representation(choice, message);
    if (!ok || !s.opt->quiet) std::fprintf(stderr, "hanim-view: %s\n", message.c_str());
  }
}

void on_button(GLFWwindow* w, int button, int action, int mods) {
  auto& s = *static_cast<WindowState*>(glfwGetWindowUserPointer(w));
  // Where the pointer was at this event: the last motion event's position (on_cursor), not
  // glfwGetCursorPos, which on X11 asks the server where the pointer is now; after a busy frame
  // that is past motion events still queued, which would then drag backwards.
  // Left drag orbits (with Shift it pans), middle drag pans, right drag zooms.
  const bool press = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    const bool shift = (mods & GLFW_MOD_SHIFT) != 0;
    // Over a sensor (without Shift) the button is the sensor's, not the orbit's (4.6.7.2).
    const bool sensed = !shift && send_pointer(w, s, press, s.last_x, s.last_y);
    if (press) s.sensor_held = sensed;
    if (!press && s.sensor_held) {
      s.sensor_held = false;
      return;
    }
    s.dragging = press && !shift && !s.sensor_held;
    s.panning = press && shift;
  }
  if (button == GLFW_MOUSE_BUTTON_MIDDLE) s.panning = press;
  if (button == GLFW_MOUSE_BUTTON_RIGHT) s.zooming = press;
}

void on_cursor(GLFWwindow* w, double x, double y) {
  auto& s = *static_cast<WindowState*>(glfwGetWindowUserPointer(w));
  const double dx = x - s.last_x, dy = y - s.last_y;
  s.last_x = x;
  s.last_y = y;
  if (!s.dragging && !s.zooming && !s.panning) send_pointer(w, s, s.sensor_held, x, y);
  if (s.dragging)
    s.camera = render::orbit(s.camera, s.target, float(-dx * 0.01), float(-dy * 0.01));
  else if (s.zooming)
    s.camera = render::dolly(s.camera, s.target, float(std::exp(dy * 0.01)));
  else if (s.panning) {
    int width = 0, height = 0;
    glfwGetFramebufferSize(w, &width, &height);
    int wx = 0, wy = 0;  // cursor positions are in window units, the framebuffer may be denser
    glfwGetWindowSize(w, &wx, &wy);
    const float scale = wy > 0 ? float(height) / float(wy) : 1;
    // The field of view spans the smaller side.
    s.camera = render::pan(s.camera, s.target, float(dx) * scale, float(dy) * scale,
                           std::min(width, height));
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  auto& s = *static_cast<WindowState*>(glfwGetWindowUserPointer(w));
  s.camera = render::dolly(s.camera, s.target, float(std::pow(0.9, dy)));
}

void on_error(int code, const char* text) {
  std::fprintf(stderr, "hanim-view: GLFW error %d: %s\n", code, text);
}

}  // namespace

int run_window(const Options& opt) {
  Loaded loaded;
  if (int status = load_world(opt, loaded); status != 0) return status;
  glfwSetErrorCallback(on_error);
  if (!glfwInit()) {
    std::fprintf(stderr, "hanim-view: cannot open a window (no display?); use --headless\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, opt.samples > 1 ? opt.samples : 0);
  const std::string title = "hanim-view: " + opt.world;
  GLFWwindow* window = glfwCreateWindow(opt.width, opt.height, title.c_str(), nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "hanim-view: cannot make an OpenGL 3.3 core window\n");
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  // Frame-limited runs (tests, screenshots) should not wait for vertical sync.
  glfwSwapInterval(opt.frames_given ? 0 : 1);
  int status = 0;
  {
    render::Status s;
    std::unique_ptr<render::Renderer> renderer = render::Renderer::create(
        [](const char* name) {
          return reinterpret_cast<render::GlFunction>(glfwGetProcAddress(name));
        },
        s);
    if (renderer) s = renderer->upload(loaded.world);
    if (!renderer || !s) {
      std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
      status = 1;
    } else {
      WindowState state;
      state.opt = &opt;
      state.renderer = renderer.get();
      state.loaded = &loaded;
      state.rest_joints = skeleton_positions(loaded);
      state.skeleton = opt.skeleton || humanoid_without_geometry(loaded, *renderer);
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(window, &fw, &fh);
      state.aspect = fh > 0 ? float(fw) / float(fh) : 1.0f;
      reset_camera(state);
      glfwSetWindowUserPointer(window, &state);
      glfwGetCursorPos(window, &state.last_x, &state.last_y);  // until the first motion event
      glfwSetKeyCallback(window, on_key);
      glfwSetMouseButtonCallback(window, on_button);
      glfwSetCursorPosCallback(window, on_cursor);
      glfwSetScrollCallback(window, on_scroll);
      Animator animator;
      if (prepare_motion(opt, loaded, animator) != 0) status = 1;
      state.animator = &animator;
      state.step_frame = animator.active ? 1.0 / animator.clip.frame_rate : 0;
      // The world clock: from 0 at load, one frame per drawn frame in frame-limited runs, else
      // the wall clock while playing (space pauses the world too; it never runs back).
      WorldRun run;
      if (status == 0 && run.start(opt, loaded) != 0) status = 1;
      if (status == 0 && !animator.skeleton.joint_names.empty()) animator.drive(run);
      // On the GPU now; picking (sensors, and WALK's and FLY's ground and collision) needs them.
      const auto keep_meshes = [&run] {
        return run.has_pointer_sensors || run.navigation.mode == Navigation::Mode::Walk ||
               run.navigation.mode == Navigation::Mode::Fly;
      };
      if (!keep_meshes()) {
        loaded.world.meshes.clear();
        loaded.world.meshes.shrink_to_fit();
      }
      state.run = &run;
      run.navigated_to = glfwGetTime();  // the keys move the eye on the wall clock
      if (status == 0) run.set_viewer(state.camera, state.aspect);
      if (status == 0) animator.post_all(0, run);
      if (status == 0) run.advance(0, loaded, *renderer);
      run.loaded_at(loaded, state.camera);  // the camera chosen stands until a set_bind
      double& world_time = state.world_time;
      // The overlay: every humanoid the motion plays on (state.rest_joints frames the camera).
      OverlayJoints shown = overlay_joints(loaded, animator);
      std::vector<Vec3> joints = skeleton_positions(loaded, shown);
      render::SkeletonOverlay overlay;
      overlay.positions = joints;
      overlay.parents = shown.parents;
      std::string screenshot = opt.screenshot;  // cleared once written
      const int limit = opt.frames_given ? opt.last_frame - opt.first_frame + 1 : -1;
      double last_time = glfwGetTime(), fps_since = last_time;
      int fps_frames = 0;
      std::string shown_link;              // the Anchor description in the title
      std::string world_name = opt.world;  // the world shown (a link followed changes it)
      for (int frame = 0;
           status == 0 && !glfwWindowShouldClose(window) && (limit < 0 || frame < limit); ++frame) {
        glfwPollEvents();
        const double now = glfwGetTime();
        // Frame-limited runs (tests) advance by exactly one motion frame per drawn frame, so
        // what they capture does not depend on the machine's speed.
        if (state.playing) {
          const double step = limit > 0 ? 1.0 / opt.fps : now - last_time;
          state.clip_time += step;
          world_time += step;
        }
        last_time = now;
        run.navigate(now, state.camera, loaded);
        run.set_viewer(state.camera, state.aspect);
        {
          int ew = 0, eh = 0;
          glfwGetFramebufferSize(window, &ew, &eh);
          run.feed_events(world_time, state.camera, ew, eh, loaded);
        }
        // A stream URL: frames that arrived since the last drawn frame join the clip. The frame
        // shown now enters the Joints as events of this timestamp.
        if (follow_characters(opt, loaded, animator, run)) {
          // A scene's characters changed: the overlay draws the humanoids that play now.
          shown = overlay_joints(loaded, animator);
          joints = skeleton_positions(loaded, shown);
          overlay.positions = joints;
          overlay.parents = shown.parents;
        }
        animator.update_from_stream();
        animator.note_playback(state.clip_time);
        animator.post_all(state.clip_time, run);
        if (run.advance(world_time, loaded, *renderer) && !joints.empty()) {
          joints = skeleton_positions(loaded, shown);
          overlay.positions = joints;
        }
        if (run.bound_camera(loaded, state.camera))
          state.target = orbit_target(state.camera, renderer->bounds());
        // A link followed (an Anchor clicked, Browser.loadURL): that world replaces this one,
        // from its load at the world time now, in a camera of its own.
        Options linked;
        if (!run.next_world.empty() && run.follow_link(opt, loaded, linked)) {
          animator = Animator{};
          state.step_frame = 0;
          if (render::Status u = renderer->upload(loaded.world); !u) {
            std::fprintf(stderr, "hanim-view: %s\n", render::format(u).c_str());
            status = 1;
            break;
          }
          state.rest_joints = skeleton_positions(loaded);
          state.skeleton = opt.skeleton || humanoid_without_geometry(loaded, *renderer);
          reset_camera(state);
          if (run.start(linked, loaded) != 0) {
            status = 1;
            break;
          }
          if (!keep_meshes()) {
            loaded.world.meshes.clear();
            loaded.world.meshes.shrink_to_fit();
          }
          run.navigated_to = glfwGetTime();
          run.set_viewer(state.camera, state.aspect);
          run.advance(world_time, loaded, *renderer);
          run.loaded_at(loaded, state.camera);  // a link's "#Name" Viewpoint, if it gave one
          state.target = orbit_target(state.camera, renderer->bounds());
          shown = overlay_joints(loaded, animator);
          joints = skeleton_positions(loaded, shown);
          overlay.positions = joints;
          overlay.parents = shown.parents;
          world_name = linked.world;
          const std::string t = "hanim-view: " + world_name;
          glfwSetWindowTitle(window, t.c_str());
        }
        // The description of the Anchor under the pointer (6.2) shows in the title at once.
        const std::string& link = run.runtime ? run.runtime->pointer_description() : std::string();
        const bool link_changed = link != shown_link;
        if (++fps_frames >= 30 || link_changed) {
          shown_link = link;
          char t[640], rate[320] = "";
          if (animator.feed)
            std::snprintf(rate, sizeof rate, "%s", animator.stream_status(state.clip_time).c_str());
          else if (animator.stream_bits_per_second > 0)
            std::snprintf(rate, sizeof rate, "  %.1f kbit/s",
                          animator.stream_bits_per_second / 1000);
          std::snprintf(t, sizeof t, "hanim-view: %s  %.0f fps%s%s%s%s%s", world_name.c_str(),
                        fps_frames / std::max(now - fps_since, 1e-6),
                        animator.active ? (state.playing ? "  playing " : "  paused ") : "",
                        animator.active ? animator.description.c_str() : "", rate,
                        link.empty() ? "" : "  link: ", link.c_str());
          glfwSetWindowTitle(window, t);
          if (!link_changed || fps_frames >= 30) {
            fps_frames = 0;
            fps_since = now;
          }
        }
        glfwGetFramebufferSize(window, &fw, &fh);
        if (fw < 1 || fh < 1) {
          glfwWaitEvents();
          continue;
        }
        state.aspect = float(fw) / float(fh);
        render::DrawParams params;
        params.width = fw;
        params.height = fh;
        params.line_width = opt.line_width;
        params.camera = state.camera;
        if (animator.active && opt.follow)
          params.camera.position = params.camera.position + animator.travel_at(state.clip_time);
        params.skeleton = state.skeleton && !joints.empty() ? &overlay : nullptr;
        if (render::Status d = renderer->draw(params); !d) {
          std::fprintf(stderr, "hanim-view: %s\n", render::format(d).c_str());
          status = 1;
          break;
        }
        // The screenshot is of the last frame drawn: of the frame limit's last, or, without
        // one, of the frame drawn when the window is asked to close (after the user's input).
        const bool last = limit > 0 ? frame == limit - 1 : glfwWindowShouldClose(window) != 0;
        if (!screenshot.empty() && last) {
          render::Image image;
          render::Status r = renderer->read_pixels(fw, fh, image);
          if (r) r = render::write_png(image, screenshot);
          if (!r) {
            std::fprintf(stderr, "hanim-view: %s\n", render::format(r).c_str());
            status = 1;
            break;
          }
          if (!opt.quiet) std::fprintf(stderr, "hanim-view: wrote %s\n", screenshot.c_str());
          screenshot.clear();
        }
        glfwSwapBuffers(window);
      }
    }
  }  // the renderer frees its GL objects while the context is still current
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace hanim::view
