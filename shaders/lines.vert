#version 330 core
// Unlit lines and points (IndexedLineSet, PointSet, the skeleton overlay) as screen-space quads:
// one instance per segment or point, drawn as six vertices (two triangles). glLineWidth above 1
// and large gl_PointSize are not portable (GL core contexts and WebGL 2 may clamp them to 1), so
// the width in pixels is made here. A segment is widened along the minor axis of its direction
// on screen, by u_width pixels in all, as GL rasterises wide lines (OpenGL 2.1, 3.4.2): lines
// then look as in browsers that use glLineWidth, view3dscene among them. A point is a square of
// u_width pixels.

layout(location = 0) in vec3 a_position0;  // per instance: a segment's two ends, or the point
layout(location = 1) in vec3 a_position1;  // (for a point the same as a_position0)
layout(location = 2) in vec3 a_color0;
layout(location = 3) in vec3 a_color1;

uniform mat4 u_mvp;
uniform mat4 u_model_view;  // for the eye distance fog needs
uniform vec2 u_viewport;    // pixels
uniform float u_width;      // pixels: the line width or the point size
uniform bool u_points;

out vec3 v_color;
out float v_distance;  // from the eye

// The quad's corners for triangles (0 1 2) and (2 1 3): which end, which side of the segment.
const int kEnd[6] = int[6](0, 0, 1, 1, 0, 1);
const float kSide[6] = float[6](-1.0, 1.0, -1.0, -1.0, 1.0, 1.0);

// `p` moved along the segment to the near plane when it is behind it (`q` is not): the screen
// direction of a segment crossing the eye plane is otherwise meaningless.
vec4 to_near_plane(vec4 p, vec4 q) {
  float dp = p.z + p.w, dq = q.z + q.w;
  return dp >= 0.0 ? p : mix(p, q, dp / (dp - dq));
}

void main() {
  int corner = gl_VertexID % 6;
  int end = kEnd[corner];
  float side = kSide[corner];
  vec3 position = end == 0 ? a_position0 : a_position1;
  v_color = end == 0 ? a_color0 : a_color1;
  v_distance = length((u_model_view * vec4(position, 1.0)).xyz);
  vec4 c0 = u_mvp * vec4(a_position0, 1.0), c1 = u_mvp * vec4(a_position1, 1.0);
  vec2 offset;
  vec4 c;
  if (u_points) {
    c = c0;
    offset = vec2(end == 0 ? -1.0 : 1.0, side);
  } else {
    if (c0.z + c0.w < 0.0 && c1.z + c1.w < 0.0) {
      gl_Position = vec4(0.0, 0.0, 2.0, 1.0);  // wholly behind the eye: clipped
      return;
    }
    c0 = to_near_plane(c0, c1);
    c1 = to_near_plane(c1, c0);
    c = end == 0 ? c0 : c1;
    vec2 d = (c1.xy / c1.w - c0.xy / c0.w) * u_viewport;
    offset = abs(d.x) >= abs(d.y) ? vec2(0.0, side) : vec2(side, 0.0);
  }
  // Half the width each side: u_width / 2 pixels are u_width / viewport in NDC.
  c.xy += offset * (u_width / u_viewport) * c.w;
  gl_Position = c;
}
