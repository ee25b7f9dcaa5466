#version 330 core
// Shapes with normals: positions and normals to eye space, where mesh.frag lights them.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_texcoord;

uniform mat4 u_model_view;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;  // inverse transpose of u_model_view's upper 3x3

out vec3 v_position;  // eye space
out vec3 v_normal;    // eye space, not normalised (interpolated)
out vec3 v_color;
out vec2 v_texcoord;

void main() {
  vec4 eye = u_model_view * vec4(a_position, 1.0);
  v_position = eye.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_color = a_color;
  v_texcoord = a_texcoord;
  gl_Position = u_projection * eye;
}
