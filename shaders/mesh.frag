#version 330 core
// The VRML97 lighting model (ISO/IEC 14772-1 clause 4.14.4), per fragment, in eye space:
//   lit = emissive + sum over lights of on * attenuation * spot * lightColour *
//         (ambient + diffuse + specular)
//   colour = fogColour * (1 - f0) + f0 * lit
// with attenuation and radius measured in each light's own coordinate system, and the fog
// interpolant f0 from the eye distance (in the Fog's coordinate system: the renderer scales the
// range instead). Unlit shapes are fogged too.
// Texture and per-vertex colours replace the diffuse colour as the spec says (an intensity
// texture modulates it). Unlit shapes (no Material) show their texture, colours, or white.
//
// Variants: the renderer defines each of these as 0 or 1 (render/src/renderer.cpp, kMeshMacros),
// so that a shape runs only the code its lights, the Fog and its texture need: a software GL
// (SwiftShader in a page, llvmpipe) compiles a program's machine code at its first draw, in time
// that grows with the code. Unset, they give the whole shader, which the build's glslang check
// reads; the renderer checks every variant compiles (tests/render).
//   HANIM_POINT_LIGHTS  a PointLight or SpotLight may light the shape (0: directional lights only)
//   HANIM_FOG           the bound Fog has a visibilityRange (0: u_fog_* are not read)
//   HANIM_TEXTURE       the shape has a texture (0: u_texture_mode is 0, u_alpha_mode 0)
#ifndef HANIM_POINT_LIGHTS
#define HANIM_POINT_LIGHTS 1
#endif
#ifndef HANIM_FOG
#define HANIM_FOG 1
#endif
#ifndef HANIM_TEXTURE
#define HANIM_TEXTURE 1
#endif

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
// Light-space units per eye-space unit: 1 / the scale of the light's transform (the view is
// rigid), for attenuation and radius, which the spec measures in the light's coordinates.
uniform float u_light_distance_scale[kMaxLights];

uniform int u_fog_type;      // 0 none, 1 LINEAR, 2 EXPONENTIAL
uniform vec3 u_fog_color;
uniform float u_fog_range;   // visibilityRange in eye units; 0: no fog

uniform bool u_lit;
uniform vec3 u_diffuse;
uniform vec3 u_specular;
uniform vec3 u_emissive;
uniform float u_ambient_intensity;
uniform float u_shininess;  // 0..1
uniform float u_alpha;      // 1 - transparency
uniform bool u_vertex_colors;
uniform int u_texture_mode;  // 0 none, 1 intensity (1-2 components), 2 colour (3-4 components)
uniform int u_alpha_mode;    // the texture's TextureAlpha: 0 Auto, 1 None, 2 Test, 3 Blending
uniform sampler2D u_texture;

out vec4 o_color;

#if HANIM_FOG
// f0 of clause 4.14.4: 1 leaves the colour as lit, 0 is all fog.
float fog_interpolant(float d) {
  if (u_fog_type == 0 || u_fog_range <= 0.0) return 1.0;
  if (d >= u_fog_range) return 0.0;
  return u_fog_type == 1 ? (u_fog_range - d) / u_fog_range : exp(-d / (u_fog_range - d));
}

vec3 fogged(vec3 c) {
  return mix(u_fog_color, c, fog_interpolant(length(v_position)));
}
#else
vec3 fogged(vec3 c) {
  return c;
}
#endif

void main() {
  vec3 base = u_diffuse;
  float alpha = u_alpha;
  if (u_vertex_colors) base = v_color;
  bool textured = false;
#if HANIM_TEXTURE
  if (u_texture_mode != 0) {
    textured = true;
    vec4 t = texture(u_texture, v_texcoord);
    base = u_texture_mode == 1 ? base * t.r : t.rgb;
    if (u_alpha_mode != 1) alpha *= t.a;
  }
  if (u_alpha_mode == 2) {  // alpha test, as view3dscene does it: the rest is opaque
    if (alpha < 0.5) discard;
    alpha = 1.0;
  }
#endif
  if (!u_lit) {
    o_color = vec4(fogged(textured || u_vertex_colors ? base : vec3(1.0)), alpha);
    return;
  }

  vec3 n = length(v_normal) > 0.0 ? normalize(v_normal) : vec3(0.0, 0.0, 1.0);
  if (!gl_FrontFacing) n = -n;  // two-sided lighting for solid FALSE geometry
  vec3 v = normalize(-v_position);
  float exponent = u_shininess * 128.0;  // 0 makes the highlight the whole specularColor

  vec3 sum = vec3(0.0);
  for (int i = 0; i < u_light_count; ++i) {
    if ((u_light_mask & (1 << i)) == 0) continue;
    vec3 l;
    float factor = 1.0;
#if HANIM_POINT_LIGHTS
    if (u_light_type[i] == kDirectional) {
      l = -u_light_direction[i];
    } else {
      vec3 to_light = u_light_position[i] - v_position;
      float eye_d = length(to_light);
      l = to_light / max(eye_d, 1e-6);
      float d = eye_d * u_light_distance_scale[i];
      if (d > u_light_radius[i]) continue;  // no light at all beyond the radius, not even ambient
      vec3 a = u_light_attenuation[i];
      factor = 1.0 / max(a.x + a.y * d + a.z * d * d, 1.0);
      if (u_light_type[i] == kSpot) {
        float angle = acos(clamp(dot(-l, u_light_direction[i]), -1.0, 1.0));
        float cut = u_light_cut_off[i], beam = u_light_beam_width[i];
        if (angle >= cut) continue;
        if (angle > beam) factor *= (angle - cut) / (beam - cut);  // beam >= cut: 1 inside
      }
    }
#else
    l = -u_light_direction[i];
#endif
    vec3 ambient = u_light_ambient[i] * base * u_ambient_intensity;
    float nl = dot(n, l);
    vec3 diffuse = max(nl, 0.0) * base;
    vec3 specular = vec3(0.0);
    if (nl > 0.0) {
      float nh = max(dot(n, normalize(l + v)), 0.0);
      specular = u_specular * (exponent > 0.0 ? pow(nh, exponent) : 1.0);
    }
    sum += factor * u_light_color[i] * (ambient + u_light_intensity[i] * (diffuse + specular));
  }
  o_color = vec4(fogged(clamp(u_emissive + sum, 0.0, 1.0)), alpha);
}
