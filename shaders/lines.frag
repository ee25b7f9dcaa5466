#version 330 core
// Per-vertex colour when given, else the uniform colour (a line's emissiveColor), fogged as
// mesh.frag fogs surfaces (clause 4.14.4).

in vec3 v_color;
in float v_distance;

uniform bool u_vertex_colors;
uniform vec3 u_color;
uniform float u_alpha;
uniform int u_fog_type;  // 0 none, 1 LINEAR, 2 EXPONENTIAL
uniform vec3 u_fog_color;
uniform float u_fog_range;  // eye units

out vec4 o_color;

void main() {
  vec3 c = u_vertex_colors ? v_color : u_color;
  float f0 = 1.0;
  if (u_fog_type != 0 && u_fog_range > 0.0)
    f0 = v_distance >= u_fog_range ? 0.0
         : u_fog_type == 1         ? (u_fog_range - v_distance) / u_fog_range
                                   : exp(-v_distance / (u_fog_range - v_distance));
  o_color = vec4(mix(u_fog_color, c, f0), u_alpha);
}
