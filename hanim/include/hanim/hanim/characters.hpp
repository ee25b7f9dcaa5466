// Which humanoid of a world each character of a scene stream (format version 5: several
// characters in one stream) drives. A world names it in each Humanoid's `info` field, as H-Anim
// keeps free-form "key=value" metadata there:
//
//   DEF Dancer Humanoid { info [ "hanim-stream-character=2" ] ... }
//
// Without any such entry in the world, the i-th humanoid in file order (find_humanoids) plays
// character i. With one, only the humanoids that name a character move. Several humanoids may
// play one character (copies of one dancer); one humanoid plays at most one.
//
// Nothing prints or throws (but std::bad_alloc): problems are diagnostics (diagnostics.hpp).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/recognize.hpp"

namespace hanim {

// The prefix of the info entry, followed by a character number 0..254 in decimal.
inline constexpr std::string_view kCharacterInfoKey = "hanim-stream-character=";

struct CharacterMap {
  // Per humanoid (find_humanoids order): the character it plays, -1 none (it stands still).
  std::vector<int> character_of;
  bool explicit_entries = false;  // the world named characters (else the file-order default)
  std::vector<Diagnostic> diagnostics;
  // The humanoids playing `character`, in file order.
  [[nodiscard]] std::vector<std::size_t> humanoids_of(int character) const;
};

// Maps `character_count` characters (1 for a stream of one) onto `humanoids`. `file` names the
// world in the diagnostics (at each Humanoid's line and column):
// - bad-character-entry (error): an entry that is not hanim-stream-character=N, N in 0..254;
//   ignored.
// - humanoid-two-characters (error): a humanoid with entries of two characters; the first kept.
// - no-such-character (warning): a humanoid naming a character >= character_count; it
//   stands still.
// - character-without-humanoid (warning): a character no humanoid plays (also when the world has
//   fewer humanoids than the stream has characters); it is decoded but not seen.
[[nodiscard]] CharacterMap map_characters(std::span<const HumanoidFound> humanoids,
                                          std::size_t character_count, std::string_view file = {});

// Whether a character whose channels name `character_joints` (a decoded stream's joint names:
// stream::DecodedStream's clip.joint_names) can drive `humanoid`. A stream plays on a humanoid
// by joint name, the root first: without the humanoid's root joint among them it cannot
// (character-joints-mismatch, an error: false, the humanoid stands still). Humanoid joints it
// does not name keep their rest rotation, silently (encoders leave out joints that never turn);
// joints it names that the humanoid lacks are not seen (character-joints-mismatch, a warning
// naming how many: true). Diagnostics are appended to `out`.
bool check_character_joints(const HumanoidFound& humanoid,
                            std::span<const std::string> character_joints, int character,
                            std::vector<Diagnostic>& out, std::string_view file = {});

}  // namespace hanim
