// The VRML97 node table: every node of ISO/IEC 14772-1:1997 clause 6, its members in the spec's
// order and its defaults as the spec writes them. Only declared members are listed: the set_x /
// x_changed events of an exposedField are implied (4.6.2) and resolved by NodeType::find.
#include "hanim/vrml/node_table.hpp"

namespace hanim::vrml {

namespace {

using enum FieldType;
using namespace category;

constexpr auto F = AccessType::Field;
constexpr auto E = AccessType::ExposedField;
constexpr auto In = AccessType::EventIn;
constexpr auto Out = AccessType::EventOut;

// One row per member, as the spec prints it; clang-format would bin-pack the rows.
// clang-format off

// Grouping nodes repeat the same rows; written out per node so each table is a copy of the spec.

constexpr FieldSpec kAnchorFields[] = {
    {In, MFNode, "addChildren", "", kChildren},
    {In, MFNode, "removeChildren", "", kChildren},
    {E, MFNode, "children", "[]", kChildren},
    {E, SFString, "description", "\"\""},
    {E, MFString, "parameter", "[]"},
    {E, MFString, "url", "[]"},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
};

constexpr FieldSpec kAppearanceFields[] = {
    {E, SFNode, "material", "NULL", kMaterial},
    {E, SFNode, "texture", "NULL", kTexture},
    {E, SFNode, "textureTransform", "NULL", kTextureTransform},
};

constexpr FieldSpec kAudioClipFields[] = {
    {E, SFString, "description", "\"\""},
    {E, SFBool, "loop", "FALSE"},
    {E, SFFloat, "pitch", "1.0"},
    {E, SFTime, "startTime", "0"},
    {E, SFTime, "stopTime", "0"},
    {E, MFString, "url", "[]"},
    {Out, SFTime, "duration_changed", ""},
    {Out, SFBool, "isActive", ""},
};

constexpr FieldSpec kBackgroundFields[] = {
    {In, SFBool, "set_bind", ""},
    {E, MFFloat, "groundAngle", "[]"},
    {E, MFColor, "groundColor", "[]"},
    {E, MFString, "backUrl", "[]"},
    {E, MFString, "bottomUrl", "[]"},
    {E, MFString, "frontUrl", "[]"},
    {E, MFString, "leftUrl", "[]"},
    {E, MFString, "rightUrl", "[]"},
    {E, MFString, "topUrl", "[]"},
    {E, MFFloat, "skyAngle", "[]"},
    {E, MFColor, "skyColor", "0 0 0"},
    {Out, SFBool, "isBound", ""},
};

constexpr FieldSpec kBillboardFields[] = {
    {In, MFNode, "addChildren", "", kChildren},
    {In, MFNode, "removeChildren", "", kChildren},
    {E, SFVec3f, "axisOfRotation", "0 1 0"},
    {E, MFNode, "children", "[]", kChildren},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
};

constexpr FieldSpec kBoxFields[] = {
    {F, SFVec3f, "size", "2 2 2"},
};

// proxy is a children node that stands in for the children in collision tests (6.8).
constexpr FieldSpec kCollisionFields[] = {
    {In, MFNode, "addChildren", "", kChildren},
    {In, MFNode, "removeChildren", "", kChildren},
    {E, MFNode, "children", "[]", kChildren},
    {E, SFBool, "collide", "TRUE"},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
    {F, SFNode, "proxy", "NULL", kChildren},
    {Out, SFTime, "collideTime", ""},
};

constexpr FieldSpec kColorFields[] = {
    {E, MFColor, "color", "[]"},
};

constexpr FieldSpec kColorInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFColor, "keyValue", "[]"},
    {Out, SFColor, "value_changed", ""},
};

constexpr FieldSpec kConeFields[] = {
    {F, SFFloat, "bottomRadius", "1"},
    {F, SFFloat, "height", "2"},
    {F, SFBool, "side", "TRUE"},
    {F, SFBool, "bottom", "TRUE"},
};

constexpr FieldSpec kCoordinateFields[] = {
    {E, MFVec3f, "point", "[]"},
};

constexpr FieldSpec kCoordinateInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFVec3f, "keyValue", "[]"},
    {Out, MFVec3f, "value_changed", ""},
};

constexpr FieldSpec kCylinderFields[] = {
    {F, SFBool, "bottom", "TRUE"},
    {F, SFFloat, "height", "2"},
    {F, SFFloat, "radius", "1"},
    {F, SFBool, "side", "TRUE"},
    {F, SFBool, "top", "TRUE"},
};

constexpr FieldSpec kCylinderSensorFields[] = {
    {E, SFBool, "autoOffset", "TRUE"},
    {E, SFFloat, "diskAngle", "0.262"},
    {E, SFBool, "enabled", "TRUE"},
    {E, SFFloat, "maxAngle", "-1"},
    {E, SFFloat, "minAngle", "0"},
    {E, SFFloat, "offset", "0"},
    {Out, SFBool, "isActive", ""},
    {Out, SFRotation, "rotation_changed", ""},
    {Out, SFVec3f, "trackPoint_changed", ""},
};

constexpr FieldSpec kDirectionalLightFields[] = {
    {E, SFFloat, "ambientIntensity", "0"},
    {E, SFColor, "color", "1 1 1"},
    {E, SFVec3f, "direction", "0 0 -1"},
    {E, SFFloat, "intensity", "1"},
    {E, SFBool, "on", "TRUE"},
};

// xSpacing/zSpacing are 1.0 in the final text (some 1996 drafts said 0.0).
constexpr FieldSpec kElevationGridFields[] = {
    {In, MFFloat, "set_height", ""},
    {E, SFNode, "color", "NULL", kColor},
    {E, SFNode, "normal", "NULL", kNormal},
    {E, SFNode, "texCoord", "NULL", kTextureCoordinate},
    {F, MFFloat, "height", "[]"},
    {F, SFBool, "ccw", "TRUE"},
    {F, SFBool, "colorPerVertex", "TRUE"},
    {F, SFFloat, "creaseAngle", "0"},
    {F, SFBool, "normalPerVertex", "TRUE"},
    {F, SFBool, "solid", "TRUE"},
    {F, SFInt32, "xDimension", "0"},
    {F, SFFloat, "xSpacing", "1.0"},
    {F, SFInt32, "zDimension", "0"},
    {F, SFFloat, "zSpacing", "1.0"},
};

constexpr FieldSpec kExtrusionFields[] = {
    {In, MFVec2f, "set_crossSection", ""},
    {In, MFRotation, "set_orientation", ""},
    {In, MFVec2f, "set_scale", ""},
    {In, MFVec3f, "set_spine", ""},
    {F, SFBool, "beginCap", "TRUE"},
    {F, SFBool, "ccw", "TRUE"},
    {F, SFBool, "convex", "TRUE"},
    {F, SFFloat, "creaseAngle", "0"},
    {F, MFVec2f, "crossSection", "[ 1 1, 1 -1, -1 -1, -1 1, 1 1 ]"},
    {F, SFBool, "endCap", "TRUE"},
    {F, MFRotation, "orientation", "0 0 1 0"},
    {F, MFVec2f, "scale", "1 1"},
    {F, SFBool, "solid", "TRUE"},
    {F, MFVec3f, "spine", "[ 0 0 0, 0 1 0 ]"},
};

// Unlike the other bindable nodes, the spec lists Fog's set_bind after its exposedFields.
constexpr FieldSpec kFogFields[] = {
    {E, SFColor, "color", "1 1 1"},
    {E, SFString, "fogType", "\"LINEAR\""},
    {E, SFFloat, "visibilityRange", "0"},
    {In, SFBool, "set_bind", ""},
    {Out, SFBool, "isBound", ""},
};

// family is MFString in VRML97 (it was SFString in the VRML 2.0 drafts).
constexpr FieldSpec kFontStyleFields[] = {
    {F, MFString, "family", "\"SERIF\""},
    {F, SFBool, "horizontal", "TRUE"},
    {F, MFString, "justify", "\"BEGIN\""},
    {F, SFString, "language", "\"\""},
    {F, SFBool, "leftToRight", "TRUE"},
    {F, SFFloat, "size", "1.0"},
    {F, SFFloat, "spacing", "1.0"},
    {F, SFString, "style", "\"PLAIN\""},
    {F, SFBool, "topToBottom", "TRUE"},
};

constexpr FieldSpec kGroupFields[] = {
    {In, MFNode, "addChildren", "", kChildren},
    {In, MFNode, "removeChildren", "", kChildren},
    {E, MFNode, "children", "[]", kChildren},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
};

constexpr FieldSpec kImageTextureFields[] = {
    {E, MFString, "url", "[]"},
    {F, SFBool, "repeatS", "TRUE"},
    {F, SFBool, "repeatT", "TRUE"},
    {F, SFString, "alphaChannel", "\"AUTO\""},  // extension (Castle): docs/NODES.md
};

constexpr FieldSpec kIndexedFaceSetFields[] = {
    {In, MFInt32, "set_colorIndex", ""},
    {In, MFInt32, "set_coordIndex", ""},
    {In, MFInt32, "set_normalIndex", ""},
    {In, MFInt32, "set_texCoordIndex", ""},
    {E, SFNode, "color", "NULL", kColor},
    {E, SFNode, "coord", "NULL", kCoordinate},
    {E, SFNode, "normal", "NULL", kNormal},
    {E, SFNode, "texCoord", "NULL", kTextureCoordinate},
    {F, SFBool, "ccw", "TRUE"},
    {F, MFInt32, "colorIndex", "[]"},
    {F, SFBool, "colorPerVertex", "TRUE"},
    {F, SFBool, "convex", "TRUE"},
    {F, MFInt32, "coordIndex", "[]"},
    {F, SFFloat, "creaseAngle", "0"},
    {F, MFInt32, "normalIndex", "[]"},
    {F, SFBool, "normalPerVertex", "TRUE"},
    {F, SFBool, "solid", "TRUE"},
    {F, MFInt32, "texCoordIndex", "[]"},
};

constexpr FieldSpec kIndexedLineSetFields[] = {
    {In, MFInt32, "set_colorIndex", ""},
    {In, MFInt32, "set_coordIndex", ""},
    {E, SFNode, "color", "NULL", kColor},
    {E, SFNode, "coord", "NULL", kCoordinate},
    {F, MFInt32, "colorIndex", "[]"},
    {F, SFBool, "colorPerVertex", "TRUE"},
    {F, MFInt32, "coordIndex", "[]"},
};

constexpr FieldSpec kInlineFields[] = {
    {E, MFString, "url", "[]"},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
};

// LOD and Switch have no addChildren/removeChildren: their lists are level and choice.
constexpr FieldSpec kLODFields[] = {
    {E, MFNode, "level", "[]", kChildren},
    {F, SFVec3f, "center", "0 0 0"},
    {F, MFFloat, "range", "[]"},
};

constexpr FieldSpec kMaterialFields[] = {
    {E, SFFloat, "ambientIntensity", "0.2"},
    {E, SFColor, "diffuseColor", "0.8 0.8 0.8"},
    {E, SFColor, "emissiveColor", "0 0 0"},
    {E, SFFloat, "shininess", "0.2"},
    {E, SFColor, "specularColor", "0 0 0"},
    {E, SFFloat, "transparency", "0"},
};

constexpr FieldSpec kMovieTextureFields[] = {
    {E, SFBool, "loop", "FALSE"},
    {E, SFFloat, "speed", "1.0"},
    {E, SFTime, "startTime", "0"},
    {E, SFTime, "stopTime", "0"},
    {E, MFString, "url", "[]"},
    {F, SFBool, "repeatS", "TRUE"},
    {F, SFBool, "repeatT", "TRUE"},
    {F, SFString, "alphaChannel", "\"AUTO\""},  // extension (Castle): docs/NODES.md
    {Out, SFTime, "duration_changed", ""},
    {Out, SFBool, "isActive", ""},
};

// type defaults to WALK in VRML97; X3D changed it to [ "EXAMINE" "ANY" ].
constexpr FieldSpec kNavigationInfoFields[] = {
    {In, SFBool, "set_bind", ""},
    {E, MFFloat, "avatarSize", "[ 0.25, 1.6, 0.75 ]"},
    {E, SFBool, "headlight", "TRUE"},
    {E, SFFloat, "speed", "1.0"},
    {E, MFString, "type", "[ \"WALK\", \"ANY\" ]"},
    {E, SFFloat, "visibilityLimit", "0.0"},
    {Out, SFBool, "isBound", ""},
};

constexpr FieldSpec kNormalFields[] = {
    {E, MFVec3f, "vector", "[]"},
};

constexpr FieldSpec kNormalInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFVec3f, "keyValue", "[]"},
    {Out, MFVec3f, "value_changed", ""},
};

constexpr FieldSpec kOrientationInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFRotation, "keyValue", "[]"},
    {Out, SFRotation, "value_changed", ""},
};

constexpr FieldSpec kPixelTextureFields[] = {
    {E, SFImage, "image", "0 0 0"},
    {F, SFBool, "repeatS", "TRUE"},
    {F, SFBool, "repeatT", "TRUE"},
    {F, SFString, "alphaChannel", "\"AUTO\""},  // extension (Castle): docs/NODES.md
};

constexpr FieldSpec kPlaneSensorFields[] = {
    {E, SFBool, "autoOffset", "TRUE"},
    {E, SFBool, "enabled", "TRUE"},
    {E, SFVec2f, "maxPosition", "-1 -1"},
    {E, SFVec2f, "minPosition", "0 0"},
    {E, SFVec3f, "offset", "0 0 0"},
    {Out, SFBool, "isActive", ""},
    {Out, SFVec3f, "trackPoint_changed", ""},
    {Out, SFVec3f, "translation_changed", ""},
};

constexpr FieldSpec kPointLightFields[] = {
    {E, SFFloat, "ambientIntensity", "0"},
    {E, SFVec3f, "attenuation", "1 0 0"},
    {E, SFColor, "color", "1 1 1"},
    {E, SFFloat, "intensity", "1"},
    {E, SFVec3f, "location", "0 0 0"},
    {E, SFBool, "on", "TRUE"},
    {E, SFFloat, "radius", "100"},
};

constexpr FieldSpec kPointSetFields[] = {
    {E, SFNode, "color", "NULL", kColor},
    {E, SFNode, "coord", "NULL", kCoordinate},
};

constexpr FieldSpec kPositionInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFVec3f, "keyValue", "[]"},
    {Out, SFVec3f, "value_changed", ""},
};

// The spec's order here is not alphabetical within the eventOuts; kept as written.
constexpr FieldSpec kProximitySensorFields[] = {
    {E, SFVec3f, "center", "0 0 0"},
    {E, SFVec3f, "size", "0 0 0"},
    {E, SFBool, "enabled", "TRUE"},
    {Out, SFBool, "isActive", ""},
    {Out, SFVec3f, "position_changed", ""},
    {Out, SFRotation, "orientation_changed", ""},
    {Out, SFTime, "enterTime", ""},
    {Out, SFTime, "exitTime", ""},
};

constexpr FieldSpec kScalarInterpolatorFields[] = {
    {In, SFFloat, "set_fraction", ""},
    {E, MFFloat, "key", "[]"},
    {E, MFFloat, "keyValue", "[]"},
    {Out, SFFloat, "value_changed", ""},
};

// Only the fixed members; each Script node declares the rest itself (the parser extends a copy).
constexpr FieldSpec kScriptFields[] = {
    {E, MFString, "url", "[]"},
    {F, SFBool, "directOutput", "FALSE"},
    {F, SFBool, "mustEvaluate", "FALSE"},
};

constexpr FieldSpec kShapeFields[] = {
    {E, SFNode, "appearance", "NULL", kAppearance},
    {E, SFNode, "geometry", "NULL", kGeometry},
};

constexpr FieldSpec kSoundFields[] = {
    {E, SFVec3f, "direction", "0 0 1"},
    {E, SFFloat, "intensity", "1"},
    {E, SFVec3f, "location", "0 0 0"},
    {E, SFFloat, "maxBack", "10"},
    {E, SFFloat, "maxFront", "10"},
    {E, SFFloat, "minBack", "1"},
    {E, SFFloat, "minFront", "1"},
    {E, SFFloat, "priority", "0"},
    {E, SFNode, "source", "NULL", kSoundSource},
    {F, SFBool, "spatialize", "TRUE"},
};

constexpr FieldSpec kSphereFields[] = {
    {F, SFFloat, "radius", "1"},
};

constexpr FieldSpec kSphereSensorFields[] = {
    {E, SFBool, "autoOffset", "TRUE"},
    {E, SFBool, "enabled", "TRUE"},
    {E, SFRotation, "offset", "0 1 0 0"},
    {Out, SFBool, "isActive", ""},
    {Out, SFRotation, "rotation_changed", ""},
    {Out, SFVec3f, "trackPoint_changed", ""},
};

constexpr FieldSpec kSpotLightFields[] = {
    {E, SFFloat, "ambientIntensity", "0"},
    {E, SFVec3f, "attenuation", "1 0 0"},
    {E, SFFloat, "beamWidth", "1.570796"},
    {E, SFColor, "color", "1 1 1"},
    {E, SFFloat, "cutOffAngle", "0.785398"},
    {E, SFVec3f, "direction", "0 0 -1"},
    {E, SFFloat, "intensity", "1"},
    {E, SFVec3f, "location", "0 0 0"},
    {E, SFBool, "on", "TRUE"},
    {E, SFFloat, "radius", "100"},
};

constexpr FieldSpec kSwitchFields[] = {
    {E, MFNode, "choice", "[]", kChildren},
    {E, SFInt32, "whichChoice", "-1"},
};

constexpr FieldSpec kTextFields[] = {
    {E, MFString, "string", "[]"},
    {E, SFNode, "fontStyle", "NULL", kFontStyle},
    {E, MFFloat, "length", "[]"},
    {E, SFFloat, "maxExtent", "0.0"},
};

constexpr FieldSpec kTextureCoordinateFields[] = {
    {E, MFVec2f, "point", "[]"},
};

constexpr FieldSpec kTextureTransformFields[] = {
    {E, SFVec2f, "center", "0 0"},
    {E, SFFloat, "rotation", "0"},
    {E, SFVec2f, "scale", "1 1"},
    {E, SFVec2f, "translation", "0 0"},
};

constexpr FieldSpec kTimeSensorFields[] = {
    {E, SFTime, "cycleInterval", "1"},
    {E, SFBool, "enabled", "TRUE"},
    {E, SFBool, "loop", "FALSE"},
    {E, SFTime, "startTime", "0"},
    {E, SFTime, "stopTime", "0"},
    {Out, SFTime, "cycleTime", ""},
    {Out, SFFloat, "fraction_changed", ""},
    {Out, SFBool, "isActive", ""},
    {Out, SFTime, "time", ""},
};

constexpr FieldSpec kTouchSensorFields[] = {
    {E, SFBool, "enabled", "TRUE"},
    {Out, SFVec3f, "hitNormal_changed", ""},
    {Out, SFVec3f, "hitPoint_changed", ""},
    {Out, SFVec2f, "hitTexCoord_changed", ""},
    {Out, SFBool, "isActive", ""},
    {Out, SFBool, "isOver", ""},
    {Out, SFTime, "touchTime", ""},
};

constexpr FieldSpec kTransformFields[] = {
    {In, MFNode, "addChildren", "", kChildren},
    {In, MFNode, "removeChildren", "", kChildren},
    {E, SFVec3f, "center", "0 0 0"},
    {E, MFNode, "children", "[]", kChildren},
    {E, SFRotation, "rotation", "0 0 1 0"},
    {E, SFVec3f, "scale", "1 1 1"},
    {E, SFRotation, "scaleOrientation", "0 0 1 0"},
    {E, SFVec3f, "translation", "0 0 0"},
    {F, SFVec3f, "bboxCenter", "0 0 0"},
    {F, SFVec3f, "bboxSize", "-1 -1 -1"},
};

constexpr FieldSpec kViewpointFields[] = {
    {In, SFBool, "set_bind", ""},
    {E, SFFloat, "fieldOfView", "0.785398"},
    {E, SFBool, "jump", "TRUE"},
    {E, SFRotation, "orientation", "0 0 1 0"},
    {E, SFVec3f, "position", "0 0 10"},
    {F, SFString, "description", "\"\""},
    {Out, SFTime, "bindTime", ""},
    {Out, SFBool, "isBound", ""},
};

constexpr FieldSpec kVisibilitySensorFields[] = {
    {E, SFVec3f, "center", "0 0 0"},
    {E, SFBool, "enabled", "TRUE"},
    {E, SFVec3f, "size", "0 0 0"},
    {Out, SFTime, "enterTime", ""},
    {Out, SFTime, "exitTime", ""},
    {Out, SFBool, "isActive", ""},
};

constexpr FieldSpec kWorldInfoFields[] = {
    {F, MFString, "info", "[]"},
    {F, SFString, "title", "\"\""},
};

// Sorted by name (byte order), so callers may binary-search it.
constexpr NodeSpec kNodes[] = {
    {"Anchor", kChildren, kAnchorFields},
    {"Appearance", kAppearance, kAppearanceFields},
    {"AudioClip", kSoundSource, kAudioClipFields},
    {"Background", kChildren, kBackgroundFields},
    {"Billboard", kChildren, kBillboardFields},
    {"Box", kGeometry, kBoxFields},
    {"Collision", kChildren, kCollisionFields},
    {"Color", kColor, kColorFields},
    {"ColorInterpolator", kChildren, kColorInterpolatorFields},
    {"Cone", kGeometry, kConeFields},
    {"Coordinate", kCoordinate, kCoordinateFields},
    {"CoordinateInterpolator", kChildren, kCoordinateInterpolatorFields},
    {"Cylinder", kGeometry, kCylinderFields},
    {"CylinderSensor", kChildren, kCylinderSensorFields},
    {"DirectionalLight", kChildren, kDirectionalLightFields},
    {"ElevationGrid", kGeometry, kElevationGridFields},
    {"Extrusion", kGeometry, kExtrusionFields},
    {"Fog", kChildren, kFogFields},
    {"FontStyle", kFontStyle, kFontStyleFields},
    {"Group", kChildren, kGroupFields},
    {"ImageTexture", kTexture, kImageTextureFields},
    {"IndexedFaceSet", kGeometry, kIndexedFaceSetFields},
    {"IndexedLineSet", kGeometry, kIndexedLineSetFields},
    {"Inline", kChildren, kInlineFields},
    {"LOD", kChildren, kLODFields},
    {"Material", kMaterial, kMaterialFields},
    {"MovieTexture", kTexture | kSoundSource, kMovieTextureFields},  // also a Sound source (6.42)
    {"NavigationInfo", kChildren, kNavigationInfoFields},
    {"Normal", kNormal, kNormalFields},
    {"NormalInterpolator", kChildren, kNormalInterpolatorFields},
    {"OrientationInterpolator", kChildren, kOrientationInterpolatorFields},
    {"PixelTexture", kTexture, kPixelTextureFields},
    {"PlaneSensor", kChildren, kPlaneSensorFields},
    {"PointLight", kChildren, kPointLightFields},
    {"PointSet", kGeometry, kPointSetFields},
    {"PositionInterpolator", kChildren, kPositionInterpolatorFields},
    {"ProximitySensor", kChildren, kProximitySensorFields},
    {"ScalarInterpolator", kChildren, kScalarInterpolatorFields},
    {"Script", kChildren, kScriptFields},
    {"Shape", kChildren, kShapeFields},
    {"Sound", kChildren, kSoundFields},
    {"Sphere", kGeometry, kSphereFields},
    {"SphereSensor", kChildren, kSphereSensorFields},
    {"SpotLight", kChildren, kSpotLightFields},
    {"Switch", kChildren, kSwitchFields},
    {"Text", kGeometry, kTextFields},
    {"TextureCoordinate", kTextureCoordinate, kTextureCoordinateFields},
    {"TextureTransform", kTextureTransform, kTextureTransformFields},
    {"TimeSensor", kChildren, kTimeSensorFields},
    {"TouchSensor", kChildren, kTouchSensorFields},
    {"Transform", kChildren, kTransformFields},
    {"Viewpoint", kChildren, kViewpointFields},
    {"VisibilitySensor", kChildren, kVisibilitySensorFields},
    {"WorldInfo", kChildren, kWorldInfoFields},
};
// clang-format on

}  // namespace

std::span<const NodeSpec> vrml97_node_specs() {
  return kNodes;
}

}  // namespace hanim::vrml
