#version 330 core
// Unlit lines and points: IndexedLineSet, PointSet, the skeleton overlay.

layout(location = 0) in vec3 a_position;
layout(location = 2) in vec3 a_color;

uniform mat4 u_mvp;
uniform mat4 u_model_view;  // for the eye distance fog needs
uniform float u_point_size;

out vec3 v_color;
out float v_distance;  // from the eye

void main() {
  v_color = a_color;
  gl_PointSize = u_point_size;
  v_distance = length((u_model_view * vec4(a_position, 1.0)).xyz);
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
