#version 330 core
// The VRML97 lighting model (ISO/IEC 14772-1 clause 4.14.4), per fragment, in eye space:
//   colour = emissive + sum over lights of on * attenuation * spot * lightColour *
//            (ambient + diffuse + specular)
// Texture and per-vertex colours replace the diffuse colour as the spec says (an intensity
// texture modulates it). Unlit shapes (no Material) show their texture, colours, or white.

const int kMaxLights = 8;
const int kDirectional = 0;
const int kPoint = 1;
const int kSpot = 2;

in vec3 v_position;
in vec3 v_normal;
in vec3 v_color;
in vec2 v_texcoord;

uniform int u_light_count;
uniform int u_light_mask;  // bit i: light i applies to this shape
uniform int u_light_type[kMaxLights];
uniform vec3 u_light_color[kMaxLights];
uniform float u_light_intensity[kMaxLights];
uniform float u_light_ambient[kMaxLights];  // ambientIntensity
uniform vec3 u_light_position[kMaxLights];   // eye space (point, spot)
uniform vec3 u_light_direction[kMaxLights];  // eye space, unit, the way the light travels
uniform vec3 u_light_attenuation[kMaxLights];
uniform float u_light_radius[kMaxLights];
uniform float u_light_beam_width[kMaxLights];
uniform float u_light_cut_off[kMaxLights];

uniform bool u_lit;
uniform vec3 u_diffuse;
uniform vec3 u_specular;
uniform vec3 u_emissive;
uniform float u_ambient_intensity;
uniform float u_shininess;  // 0..1
uniform float u_alpha;      // 1 - transparency
uniform bool u_vertex_colors;
uniform int u_texture_mode;  // 0 none, 1 intensity (1-2 components), 2 colour (3-4 components)
uniform sampler2D u_texture;

out vec4 o_color;

void main() {
  vec3 base = u_diffuse;
  float alpha = u_alpha;
  if (u_vertex_colors) base = v_color;
  if (u_texture_mode != 0) {
    vec4 t = texture(u_texture, v_texcoord);
    base = u_texture_mode == 1 ? base * t.r : t.rgb;
    alpha *= t.a;
  }
  if (!u_lit) {
    o_color = vec4(u_texture_mode != 0 || u_vertex_colors ? base : vec3(1.0), alpha);
    return;
  }

  vec3 n = length(v_normal) > 0.0 ? normalize(v_normal) : vec3(0.0, 0.0, 1.0);
  if (!gl_FrontFacing) n = -n;  // two-sided lighting for solid FALSE geometry
  vec3 v = normalize(-v_position);
  float exponent = max(u_shininess * 128.0, 1.0);

  vec3 sum = vec3(0.0);
  for (int i = 0; i < u_light_count; ++i) {
    if ((u_light_mask & (1 << i)) == 0) continue;
    vec3 l;
    float factor = 1.0;
    if (u_light_type[i] == kDirectional) {
      l = -u_light_direction[i];
    } else {
      vec3 to_light = u_light_position[i] - v_position;
      float d = length(to_light);
      if (d > u_light_radius[i]) continue;
      l = to_light / max(d, 1e-6);
      vec3 a = u_light_attenuation[i];
      factor = 1.0 / max(a.x + a.y * d + a.z * d * d, 1.0);
      if (u_light_type[i] == kSpot) {
        float angle = acos(clamp(dot(-l, u_light_direction[i]), -1.0, 1.0));
        float cut = u_light_cut_off[i], beam = u_light_beam_width[i];
        if (angle >= cut) continue;
        if (angle > beam) factor *= (angle - cut) / (beam - cut);
      }
    }
    vec3 ambient = u_light_ambient[i] * base * u_ambient_intensity;
    float nl = dot(n, l);
    vec3 diffuse = max(nl, 0.0) * base;
    vec3 specular = vec3(0.0);
    if (nl > 0.0) specular = u_specular * pow(max(dot(n, normalize(l + v)), 0.0), exponent);
    sum += factor * u_light_color[i] * (ambient + u_light_intensity[i] * (diffuse + specular));
  }
  o_color = vec4(clamp(u_emissive + sum, 0.0, 1.0), alpha);
}
