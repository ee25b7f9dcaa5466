// `hanim pack --world` and `hanim serve --scene --world`: the world a scene is shown on, checked
// against the scene's stream as hanim-view will play it (hanim/characters.hpp), so that the world
// and the pack agree before anything is written or served.
#pragma once

#include <cstdio>
#include <string>

#include "hanim/hanim/characters.hpp"
#include "hanim/hanim/recognize.hpp"
#include "hanim/net/catalog.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::cli {

// Prints every diagnostic of mapping `s`'s characters onto `world`'s humanoids (the parse's
// errors, map_characters', check_character_joints' for each humanoid that plays). False when
// the world does not parse or any of them is an error (a warning, such as a character no
// humanoid plays, is printed and passes).
inline bool check_scene_world(const std::string& world, const net::StoredStream& s,
                              std::size_t characters) {
  vrml::ParseResult parsed = vrml::parse_file(world);
  if (!parsed.scene || vrml::has_errors(parsed.diagnostics)) {
    for (const vrml::Diagnostic& d : parsed.diagnostics)
      if (d.severity == core::Severity::Error) std::fprintf(stderr, "%s\n", format(d).c_str());
    std::fprintf(stderr, "%s: error: the world does not load\n", world.c_str());
    return false;
  }
  const std::vector<HumanoidFound> humanoids = find_humanoids(*parsed.scene);
  CharacterMap map = map_characters(humanoids, characters, world);
  if (!s.reps.empty())
    for (std::size_t h = 0; h < humanoids.size(); ++h)
      if (const int c = map.character_of[h]; c >= 0) {
        const stream::DecodedStream d =
            stream::decode_stream(s.reps.front().bytes, {}, std::uint8_t(c));
        check_character_joints(humanoids[h], d.clip.joint_names, c, map.diagnostics, world);
      }
  for (const Diagnostic& d : map.diagnostics) std::fprintf(stderr, "%s\n", format(d).c_str());
  return !has_errors(map.diagnostics);
}

}  // namespace hanim::cli
