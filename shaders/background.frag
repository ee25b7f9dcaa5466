#version 330 core
// Sky: the angle from straight up picks the colour, linear between skyAngles, the last colour
// down to the nadir. Ground, in front of the sky: the angle from straight down, linear between
// groundAngles, nothing beyond the last one. Panorama faces: their image, blended by its alpha.

const int kMaxColors = 32;  // kMaxBackgroundColors (render/world.hpp)
const float kPi = 3.14159265358979;

in vec4 v_ray;
in vec2 v_texcoord;

uniform int u_mode;
uniform int u_sky_count;  // colours, >= 1
uniform vec3 u_sky_color[kMaxColors];
uniform float u_sky_angle[kMaxColors];  // of each colour: [0] = 0, non-decreasing
uniform int u_ground_count;             // colours; < 2: no ground
uniform vec3 u_ground_color[kMaxColors];
uniform float u_ground_angle[kMaxColors];
uniform sampler2D u_texture;

out vec4 o_color;

void main() {
  if (u_mode == 1) {
    o_color = texture(u_texture, v_texcoord);
    return;
  }
  vec3 d = normalize(v_ray.xyz / v_ray.w);
  float from_top = acos(clamp(d.y, -1.0, 1.0));
  vec3 c = u_sky_color[u_sky_count - 1];
  for (int i = 1; i < u_sky_count; ++i) {
    if (from_top <= u_sky_angle[i]) {
      float span = u_sky_angle[i] - u_sky_angle[i - 1];
      float t = span > 0.0 ? (from_top - u_sky_angle[i - 1]) / span : 1.0;
      c = mix(u_sky_color[i - 1], u_sky_color[i], t);
      break;
    }
  }
  float from_bottom = kPi - from_top;
  for (int i = 1; i < u_ground_count; ++i) {
    if (from_bottom <= u_ground_angle[i]) {
      float span = u_ground_angle[i] - u_ground_angle[i - 1];
      float t = span > 0.0 ? (from_bottom - u_ground_angle[i - 1]) / span : 1.0;
      c = mix(u_ground_color[i - 1], u_ground_color[i], t);
      break;
    }
  }
  o_color = vec4(c, 1.0);
}
