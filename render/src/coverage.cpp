// The node coverage table (coverage.hpp). Each row's `how` says what build_world and the
// renderer do today; keep it true when either changes (tests/render/coverage_test.cpp builds
// each example and docs/NODES.md is generated from this table).
#include "hanim/render/coverage.hpp"

namespace hanim::render {

namespace {

using R = NodeRole;
using D = NodeDrawing;

constexpr NodeCoverage kRows[] = {
    {"Anchor", R::Grouping, D::Drawn, "its children, as a Group (following the link is runtime)",
     "Anchor { url \"x.wrl\" children Shape { geometry Box {} } }"},
    {"Appearance", R::Appearance, D::Drawn, "material, texture and textureTransform of its Shape",
     "Shape { appearance Appearance { material Material {} } geometry Box {} }"},
    {"AudioClip", R::Sound, D::NotVisual, "parsed; not played", "Sound { source AudioClip {} }"},
    {"Background", R::Bindable, D::Drawn,
     "the first one: sky and ground colour gradients by angle, the six panorama images",
     "Background { skyColor [0 0 1, 1 1 1] skyAngle [1.57] }"},
    {"Billboard", R::Grouping, D::Drawn,
     "its children turned about axisOfRotation toward the viewer every frame (0 0 0: facing "
     "the screen)",
     "Billboard { children Shape { geometry Box {} } }"},
    {"Box", R::Geometry, D::Drawn, "size, with texture coordinates per face",
     "Shape { geometry Box {} }"},
    {"Collision", R::Grouping, D::Drawn, "its children; the proxy is never drawn",
     "Collision { proxy Shape { geometry Sphere {} } children Shape { geometry Box {} } }"},
    {"Color", R::Property, D::Used, "per-vertex or per-face colours of the geometry that holds it",
     "Shape { geometry PointSet { coord Coordinate { point [0 0 0] } color Color { color [1 0 "
     "0] } } }"},
    {"ColorInterpolator", R::Interpolator, D::NotVisual, "parsed; runs in the runtime",
     "ColorInterpolator { key [0 1] keyValue [0 0 0, 1 1 1] }"},
    {"Cone", R::Geometry, D::Drawn, "bottomRadius, height, side, bottom",
     "Shape { geometry Cone {} }"},
    {"Coordinate", R::Property, D::Used, "the points of the geometry that holds it",
     "Shape { geometry PointSet { coord Coordinate { point [0 0 0] } } }"},
    {"CoordinateInterpolator", R::Interpolator, D::NotVisual, "parsed; runs in the runtime",
     "CoordinateInterpolator { key [0 1] keyValue [0 0 0, 1 1 1] }"},
    {"Cylinder", R::Geometry, D::Drawn, "radius, height, side, top, bottom",
     "Shape { geometry Cylinder {} }"},
    {"CylinderSensor", R::Sensor, D::NotVisual, "parsed; input is the runtime's",
     "Group { children [CylinderSensor {} Shape { geometry Box {} }] }"},
    {"DirectionalLight", R::Light, D::Drawn,
     "lights its siblings and their children only (clause 4.14 lighting)",
     "Group { children [DirectionalLight {} Shape { geometry Box {} }] }"},
    {"ElevationGrid", R::Geometry, D::Drawn,
     "heights, colour and normals per vertex or per quad, creaseAngle, texture coordinates, "
     "ccw, solid",
     "Shape { geometry ElevationGrid { xDimension 2 zDimension 2 height [0 0 0 0] } }"},
    {"Extrusion", R::Geometry, D::Drawn,
     "spine, crossSection, scale, orientation, caps, creaseAngle; closed and collinear spines",
     "Shape { geometry Extrusion {} }"},
    {"Fog", R::Bindable, D::Drawn,
     "the first one: LINEAR or EXPONENTIAL over visibilityRange, blended as clause 4.14 says",
     "Fog { visibilityRange 10 }"},
    {"FontStyle", R::Appearance, D::Used,
     "family, style, size, spacing, justify, horizontal, leftToRight, topToBottom of its Text",
     "Shape { geometry Text { string \"A\" fontStyle FontStyle { family \"SERIF\" } } }"},
    {"Group", R::Grouping, D::Drawn, "its children",
     "Group { children Shape { geometry Box {} } }"},
    {"ImageTexture", R::Appearance, D::Drawn,
     "PNG and JPEG (what stb reads), repeatS/repeatT, within the texture limits; the "
     "alphaChannel extension (below)",
     "Shape { appearance Appearance { texture ImageTexture { url \"none.png\" } } geometry Box "
     "{} }"},
    {"IndexedFaceSet", R::Geometry, D::Drawn,
     "faces (concave ones triangulated), colour/normal/texCoord per vertex or face with their "
     "indices, creaseAngle, ccw, solid, convex",
     "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } "
     "coordIndex [0 1 2] } }"},
    {"IndexedLineSet", R::Geometry, D::Drawn,
     "polylines, colour per vertex or per polyline; 2 pixels wide (DrawParams::line_width, "
     "hanim-view --line-width)",
     "Shape { geometry IndexedLineSet { coord Coordinate { point [0 0 0, 1 0 0] } coordIndex [0 "
     "1] } }"},
    {"Inline", R::Grouping, D::Drawn, "the world its url names, read through the resolver",
     "Inline { url \"none.wrl\" }"},
    {"LOD", R::Grouping, D::Drawn,
     "the level the viewer's distance to center picks, every frame (no range: the first level)",
     "LOD { level [Shape { geometry Box {} } Shape { geometry Sphere {} }] range [10] }"},
    {"Material", R::Appearance, D::Drawn,
     "diffuse, ambientIntensity, specular, shininess, emissive, transparency (clause 4.14)",
     "Shape { appearance Appearance { material Material {} } geometry Box {} }"},
    {"MovieTexture", R::Appearance, D::Partly,
     "not played (no movie decoder): the shape is drawn untextured, with a warning",
     "Shape { appearance Appearance { texture MovieTexture { url \"m.mpg\" } } geometry Box {} "
     "}"},
    {"NavigationInfo", R::Bindable, D::Used,
     "the first one: headlight, avatarSize[0] (near plane), visibilityLimit (far plane)",
     "NavigationInfo { headlight FALSE }"},
    {"Normal", R::Property, D::Used, "the normals of the geometry that holds it",
     "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } "
     "coordIndex [0 1 2] normal Normal { vector [0 0 1] } normalPerVertex FALSE } }"},
    {"NormalInterpolator", R::Interpolator, D::NotVisual, "parsed; runs in the runtime",
     "NormalInterpolator { key [0 1] keyValue [0 0 1, 0 1 0] }"},
    {"OrientationInterpolator", R::Interpolator, D::NotVisual,
     "parsed; H-Anim worlds' animations are read by hanim::hanim as motion clips",
     "OrientationInterpolator { key [0 1] keyValue [0 0 1 0, 0 0 1 1] }"},
    {"PixelTexture", R::Appearance, D::Drawn,
     "the image field (1-4 components), repeatS/repeatT; the alphaChannel extension (below)",
     "Shape { appearance Appearance { texture PixelTexture { image 1 1 1 0xFF } } geometry Box "
     "{} }"},
    {"PlaneSensor", R::Sensor, D::NotVisual, "parsed; input is the runtime's",
     "Group { children [PlaneSensor {} Shape { geometry Box {} }] }"},
    {"PointLight", R::Light, D::Drawn,
     "location, attenuation, radius, ambientIntensity (clause 4.14 lighting)",
     "Group { children [PointLight {} Shape { geometry Box {} }] }"},
    {"PointSet", R::Geometry, D::Drawn,
     "points, colour per point; squares of 3 x 3 pixels (DrawParams::point_size)",
     "Shape { geometry PointSet { coord Coordinate { point [0 0 0] } } }"},
    {"PositionInterpolator", R::Interpolator, D::NotVisual,
     "parsed; H-Anim worlds' animations are read by hanim::hanim as motion clips",
     "PositionInterpolator { key [0 1] keyValue [0 0 0, 1 1 1] }"},
    {"ProximitySensor", R::Sensor, D::NotVisual, "parsed; runs in the runtime",
     "ProximitySensor { size 1 1 1 }"},
    {"ScalarInterpolator", R::Interpolator, D::NotVisual, "parsed; runs in the runtime",
     "ScalarInterpolator { key [0 1] keyValue [0 1] }"},
    {"Script", R::Other, D::NotVisual, "parsed with its interface; runs in the runtime",
     "Script { url \"javascript: function f() {}\" }"},
    {"Shape", R::Grouping, D::Drawn, "its geometry with its appearance",
     "Shape { geometry Box {} }"},
    {"Sound", R::Sound, D::NotVisual, "parsed; not played", "Sound {}"},
    {"Sphere", R::Geometry, D::Drawn, "radius", "Shape { geometry Sphere {} }"},
    {"SphereSensor", R::Sensor, D::NotVisual, "parsed; input is the runtime's",
     "Group { children [SphereSensor {} Shape { geometry Box {} }] }"},
    {"SpotLight", R::Light, D::Drawn,
     "location, direction, beamWidth, cutOffAngle, attenuation, radius (clause 4.14 lighting)",
     "Group { children [SpotLight {} Shape { geometry Box {} }] }"},
    {"Switch", R::Grouping, D::Drawn,
     "the choice whichChoice names (-1 or out of range: none); every choice built, so a running "
     "world's whichChoice changes it",
     "Switch { whichChoice 0 choice Shape { geometry Box {} } }"},
    {"Text", R::Geometry, D::Drawn,
     "UTF-8 strings as triangulated FreeType outlines (fontconfig fonts), or as a 20-pixel "
     "texture font (hanim-view --text texture), length, maxExtent",
     "Shape { geometry Text { string \"Hello\" } }"},
    {"TextureCoordinate", R::Property, D::Used, "the texture coordinates of the geometry",
     "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } "
     "coordIndex [0 1 2] texCoord TextureCoordinate { point [0 0, 1 0, 0 1] } } }"},
    {"TextureTransform", R::Appearance, D::Drawn,
     "center, rotation, scale, translation applied to the texture coordinates",
     "Shape { appearance Appearance { textureTransform TextureTransform { scale 2 2 } } "
     "geometry Box {} }"},
    {"TimeSensor", R::Sensor, D::NotVisual, "parsed; runs in the runtime", "TimeSensor {}"},
    {"TouchSensor", R::Sensor, D::NotVisual, "parsed; input is the runtime's",
     "Group { children [TouchSensor {} Shape { geometry Box {} }] }"},
    {"Transform", R::Grouping, D::Drawn,
     "translation, rotation, scale, scaleOrientation, center; H-Anim Joints move it per frame",
     "Transform { translation 1 0 0 children Shape { geometry Box {} } }"},
    {"Viewpoint", R::Bindable, D::Used,
     "the first one (else the spec's default, 0 0 10 down -Z): position, orientation, "
     "fieldOfView",
     "Viewpoint { position 0 0 5 }"},
    {"VisibilitySensor", R::Sensor, D::NotVisual, "parsed; runs in the runtime",
     "VisibilitySensor {}"},
    {"WorldInfo", R::Other, D::NotVisual, "parsed; nothing to draw", "WorldInfo { title \"t\" }"},
};

}  // namespace

std::span<const NodeCoverage> node_coverage() {
  return kRows;
}

std::string_view role_name(NodeRole role) {
  switch (role) {
    case R::Geometry:
      return "geometry";
    case R::Property:
      return "geometric property";
    case R::Appearance:
      return "appearance";
    case R::Grouping:
      return "grouping";
    case R::Bindable:
      return "bindable";
    case R::Light:
      return "light";
    case R::Sensor:
      return "sensor";
    case R::Interpolator:
      return "interpolator";
    case R::Sound:
      return "sound";
    case R::Other:
      return "other";
  }
  return "unknown";
}

std::string_view drawing_name(NodeDrawing drawing) {
  switch (drawing) {
    case D::Drawn:
      return "drawn";
    case D::Used:
      return "used";
    case D::Partly:
      return "partly drawn";
    case D::NotVisual:
      return "not visual";
  }
  return "unknown";
}

}  // namespace hanim::render
