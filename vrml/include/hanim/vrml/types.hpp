// VRML97 field types and values (ISO/IEC 14772-1:1997, clause 5).
// Values own their data; SFNode/MFNode hold non-owning pointers to nodes owned by a Scene.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hanim::vrml {

class Node;

// The 20 field types of VRML97, in the order of the alternatives of Value.
enum class FieldType : std::uint8_t {
  SFBool,
  SFColor,
  SFFloat,
  SFImage,
  SFInt32,
  SFNode,
  SFRotation,
  SFString,
  SFTime,
  SFVec2f,
  SFVec3f,
  MFColor,
  MFFloat,
  MFInt32,
  MFNode,
  MFRotation,
  MFString,
  MFTime,
  MFVec2f,
  MFVec3f,
};
inline constexpr int kFieldTypeCount = 20;

// The four kinds of interface member (clause 4.6.2).
enum class AccessType : std::uint8_t { Field, ExposedField, EventIn, EventOut };

struct Vec2f {
  float x = 0, y = 0;
  bool operator==(const Vec2f&) const = default;
};
struct Vec3f {
  float x = 0, y = 0, z = 0;
  bool operator==(const Vec3f&) const = default;
};
// RGB, each component in [0, 1].
struct Color {
  float r = 0, g = 0, b = 0;
  bool operator==(const Color&) const = default;
};
// Axis (x, y, z) and angle in radians, as written in the file (the axis is not normalised here).
struct Rotation {
  float x = 0, y = 0, z = 1, angle = 0;
  bool operator==(const Rotation&) const = default;
};
// Uncompressed image: width x height pixels of `components` (1-4) bytes, packed one per uint32
// exactly as the file writes them (clause 5.5), rows bottom to top.
struct Image {
  std::int32_t width = 0, height = 0, components = 0;
  std::vector<std::uint32_t> pixels;
  bool operator==(const Image&) const = default;
};

// One field value. The alternative index equals static_cast<int>(FieldType).
using Value =
    std::variant<bool, Color, float, Image, std::int32_t, Node*, Rotation, std::string, double,
                 Vec2f, Vec3f, std::vector<Color>, std::vector<float>, std::vector<std::int32_t>,
                 std::vector<Node*>, std::vector<Rotation>, std::vector<std::string>,
                 std::vector<double>, std::vector<Vec2f>, std::vector<Vec3f>>;

[[nodiscard]] inline FieldType type_of(const Value& v) {
  return static_cast<FieldType>(v.index());
}

// A default-constructed value of the given type (false, 0, empty, NULL, rotation 0 0 1 0).
[[nodiscard]] Value make_value(FieldType type);

// "SFVec3f" etc.; field_type_from_name returns nullopt for an unknown name.
[[nodiscard]] std::string_view field_type_name(FieldType type);
[[nodiscard]] std::optional<FieldType> field_type_from_name(std::string_view name);
[[nodiscard]] std::string_view access_type_name(AccessType access);  // "field", "exposedField", ...

[[nodiscard]] inline bool is_node_type(FieldType t) {
  return t == FieldType::SFNode || t == FieldType::MFNode;
}
[[nodiscard]] inline bool is_multi(FieldType t) {
  return t >= FieldType::MFColor;
}

}  // namespace hanim::vrml
