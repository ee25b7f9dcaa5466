#version 330 core
// Per-vertex colour when given, else the uniform colour (a line's emissiveColor).

in vec3 v_color;

uniform bool u_vertex_colors;
uniform vec3 u_color;
uniform float u_alpha;

out vec4 o_color;

void main() {
  o_color = vec4(u_vertex_colors ? v_color : u_color, u_alpha);
}
