#version 330 core
// Shapes with normals: positions and normals to eye space, where mesh.frag lights them.
// Skinned shapes (H-Anim skin) first move each vertex by the weighted sum of up to four joint
// matrices (linear blend skinning); their u_model_view is then the view alone.
//
// Variant: the renderer defines HANIM_SKINNED as 0 or 1 (render/src/renderer.cpp, kMeshMacros),
// so rigid shapes run a program without the skinning code. A software GL (SwiftShader in a page,
// llvmpipe) compiles each program's machine code at its first draw, in time that grows with the
// code; unset, the macro gives the whole shader, which the build's glslang check reads.
#ifndef HANIM_SKINNED
#define HANIM_SKINNED 1
#endif

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_texcoord;
layout(location = 4) in uvec4 a_joints;  // skinned shapes: indices into u_joint_matrices
layout(location = 5) in vec4 a_weights;  // their weights, summing to one

uniform mat4 u_model_view;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;  // inverse transpose of u_model_view's upper 3x3
uniform mat3 u_texture_matrix;  // the shape's TextureTransform (clause 6.53) on (s, t, 1)

#if HANIM_SKINNED
// Model space, per joint of the shape's skin: the joint's transform now times the inverse of its
// rest transform, times the shape's rest transform. 128 = kMaxSkinJoints (render/world.hpp);
// the renderer checks the block's size.
layout(std140) uniform Joints {
  mat4 u_joint_matrices[128];
};
#endif

out vec3 v_position;  // eye space
out vec3 v_normal;    // eye space, not normalised (interpolated)
out vec3 v_color;
out vec2 v_texcoord;

void main() {
  vec4 position = vec4(a_position, 1.0);
  vec3 normal = a_normal;
#if HANIM_SKINNED
  {
    mat4 skin = a_weights.x * u_joint_matrices[a_joints.x] +
                a_weights.y * u_joint_matrices[a_joints.y] +
                a_weights.z * u_joint_matrices[a_joints.z] +
                a_weights.w * u_joint_matrices[a_joints.w];
    position = skin * position;
    // The blended matrix's own 3x3 for normals: exact for rigid joints, close for the small
    // scale a blend of rotations brings; mesh.frag normalises.
    normal = mat3(skin) * normal;
  }
#endif
  vec4 eye = u_model_view * position;
  v_position = eye.xyz;
  v_normal = u_normal_matrix * normal;
  v_color = a_color;
  v_texcoord = (u_texture_matrix * vec3(a_texcoord, 1.0)).xy;
  gl_Position = u_projection * eye;
}
