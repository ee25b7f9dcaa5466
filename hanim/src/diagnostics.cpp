#include "hanim/hanim/diagnostics.hpp"

namespace hanim {

namespace {
// One row per code: the stable identifier and the fixed message text.
constexpr core::CodeText<ErrorCode> kRows[] = {
    {ErrorCode::NoHumanoid, "no-humanoid", "the scene has no humanoid"},
    {ErrorCode::MissingHumanoidRoot, "missing-humanoid-root",
     "no joint named HumanoidRoot; the first root joint is used"},
    {ErrorCode::DuplicateJointName, "duplicate-joint-name", "joint name used twice"},
    {ErrorCode::JointCycle, "joint-cycle", "joint contains itself"},
    {ErrorCode::MultipleRootJoints, "multiple-root-joints", "more than one root joint"},
    {ErrorCode::BadRotation, "bad-rotation", "bad rotation; identity is used"},
    {ErrorCode::BadJointValue, "bad-joint-value", "bad joint value; a neutral value is used"},
    {ErrorCode::SharedJoint, "shared-joint", "joint used in two places of the hierarchy"},
    {ErrorCode::SkinIndexOutOfRange, "skin-index-out-of-range",
     "skinCoordIndex beyond the skin coordinates"},
    {ErrorCode::SkinWeightCountMismatch, "skin-weight-count-mismatch",
     "skinCoordWeight and skinCoordIndex counts differ"},
    {ErrorCode::SkinWeightSum, "skin-weight-sum", "skin weights do not sum to one"},
    {ErrorCode::SkinBadWeight, "skin-bad-weight", "negative or non-finite skin weight"},
    {ErrorCode::SkinUnweightedVertex, "skin-unweighted-vertex", "skin vertex without a joint"},
    {ErrorCode::SkinTooManyInfluences, "skin-too-many-influences",
     "too many joint influences on a vertex"},
    {ErrorCode::SkinNoCoordinates, "skin-no-coordinates",
     "joints have skin weights but the humanoid has no skinCoord"},
    {ErrorCode::BvhSyntax, "bvh-syntax", "invalid BVH"},
    {ErrorCode::BvhUnknownChannel, "bvh-unknown-channel", "unknown BVH channel"},
    {ErrorCode::BvhFrameCountMismatch, "bvh-frame-count-mismatch",
     "Frames: disagrees with the data rows"},
    {ErrorCode::BvhValueCountMismatch, "bvh-value-count-mismatch",
     "data row with the wrong number of values"},
    {ErrorCode::BvhBadNumber, "bvh-bad-number", "malformed number"},
    {ErrorCode::BvhNoFrames, "bvh-no-frames", "no usable frame"},
    {ErrorCode::BvhBadFrameTime, "bvh-bad-frame-time", "missing or invalid Frame Time"},
    {ErrorCode::MappingUnknownRig, "mapping-unknown-rig",
     "neither a joint name table nor the limbs' layout fits the skeleton"},
    {ErrorCode::MappingUnmappedJoint, "mapping-unmapped-joint", "joint without a counterpart"},
    {ErrorCode::InterpolatorBadKeys, "interpolator-bad-keys", "bad interpolator keys"},
    {ErrorCode::NoAnimation, "no-animation", "no animation routed to the joints"},
    {ErrorCode::ClipMismatch, "clip-mismatch", "clip does not match the skeleton"},
    {ErrorCode::MappingByShape, "mapping-by-shape",
     "no joint name table fits; joints paired by the skeleton's shape"},
    {ErrorCode::FileNotFound, "file-not-found", "cannot read file"},
    {ErrorCode::BadCharacterEntry, "bad-character-entry",
     "hanim-stream-character= needs a character number 0..254; the entry is ignored"},
    {ErrorCode::HumanoidTwoCharacters, "humanoid-two-characters",
     "humanoid names two characters; the first is kept"},
    {ErrorCode::CharacterOutOfRange, "no-such-character",
     "humanoid names a character the stream does not have; it stands still"},
    {ErrorCode::CharacterWithoutHumanoid, "character-without-humanoid",
     "no humanoid plays this character; it is not seen"},
    {ErrorCode::CharacterJointsMismatch, "character-joints-mismatch",
     "the character's channels do not fit the humanoid's joints"},
};

constexpr core::CodeTable kCodes(kRows);
static_assert(kCodes.distinct(), "a code, name or text twice in the hanim table");
}  // namespace

std::string_view message_text(ErrorCode code) {
  return kCodes.text(code);
}

std::string_view code_name(ErrorCode code) {
  return kCodes.name(code);
}

}  // namespace hanim
