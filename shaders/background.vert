#version 330 core
// The bound Background (clause 6.5), drawn before everything else with depth off. u_mode 0: the
// sky and ground gradients on one triangle covering the viewport, each pixel coloured by the
// angle of its view ray; u_mode 1: one face of the panorama cube. Both turn with the view and the
// Background's own rotation, never move with the camera (u_matrix has no translation).

layout(location = 0) in vec3 a_position;  // mode 0: clip x, y; mode 1: a cube corner
layout(location = 1) in vec2 a_texcoord;  // mode 1

uniform int u_mode;
uniform mat4 u_matrix;  // mode 0: clip space to Background space; mode 1: the reverse

out vec4 v_ray;  // mode 0: a point on the view ray, homogeneous, in Background space
out vec2 v_texcoord;

void main() {
  v_texcoord = a_texcoord;
  if (u_mode == 0) {
    v_ray = u_matrix * vec4(a_position.xy, 1.0, 1.0);
    gl_Position = vec4(a_position.xy, 0.0, 1.0);
  } else {
    v_ray = vec4(0.0);
    gl_Position = u_matrix * vec4(a_position, 1.0);
  }
}
