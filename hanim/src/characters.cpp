// Which humanoid each character of a scene drives (characters.hpp).
#include "hanim/hanim/characters.hpp"

#include <charconv>
#include <unordered_set>
#include <variant>

namespace hanim {

namespace {

Diagnostic at(const HumanoidFound& h, Severity sev, ErrorCode code, std::string_view file,
              const std::string& detail) {
  const std::string who =
      h.name.empty() ? (h.node && !h.node->def_name.empty() ? "humanoid " + h.node->def_name
                                                            : std::string("humanoid"))
                     : "humanoid '" + h.name + "'";
  return {sev,
          code,
          std::string(file),
          h.node ? h.node->line : 0,
          h.node ? h.node->column : 0,
          std::string(message_text(code)) + ": " + who + (detail.empty() ? "" : ", " + detail)};
}

// The character numbers a humanoid's info entries name, in order; bad entries reported.
std::vector<int> named_characters(const HumanoidFound& h, std::string_view file,
                                  std::vector<Diagnostic>& out) {
  std::vector<int> found;
  if (!h.node) return found;
  const vrml::Value* v = h.node->get("info");
  const auto* info = v ? std::get_if<std::vector<std::string>>(v) : nullptr;
  if (!info) return found;
  for (const std::string& e : *info) {
    if (e.compare(0, kCharacterInfoKey.size(), kCharacterInfoKey) != 0) continue;
    const char* first = e.data() + kCharacterInfoKey.size();
    const char* last = e.data() + e.size();
    int n = -1;
    const auto r = std::from_chars(first, last, n);
    if (first == last || r.ec != std::errc{} || r.ptr != last || n < 0 || n > 254) {
      out.push_back(at(h, Severity::Error, ErrorCode::BadCharacterEntry, file, "\"" + e + "\""));
      continue;
    }
    found.push_back(n);
  }
  return found;
}

}  // namespace

std::vector<std::size_t> CharacterMap::humanoids_of(int character) const {
  std::vector<std::size_t> out;
  for (std::size_t h = 0; h < character_of.size(); ++h)
    if (character_of[h] == character) out.push_back(h);
  return out;
}

CharacterMap map_characters(std::span<const HumanoidFound> humanoids, std::size_t character_count,
                            std::string_view file) {
  CharacterMap m;
  m.character_of.assign(humanoids.size(), -1);
  std::vector<std::vector<int>> named(humanoids.size());
  for (std::size_t h = 0; h < humanoids.size(); ++h) {
    named[h] = named_characters(humanoids[h], file, m.diagnostics);
    if (!named[h].empty()) m.explicit_entries = true;
  }
  for (std::size_t h = 0; h < humanoids.size(); ++h) {
    int c = -1;
    if (!m.explicit_entries) {
      if (h < character_count) c = int(h);
    } else if (!named[h].empty()) {
      c = named[h][0];
      for (std::size_t k = 1; k < named[h].size(); ++k)
        if (named[h][k] != c) {
          m.diagnostics.push_back(
              at(humanoids[h], Severity::Error, ErrorCode::HumanoidTwoCharacters, file,
                 "characters " + std::to_string(c) + " and " + std::to_string(named[h][k])));
          break;
        }
      if (std::size_t(c) >= character_count) {
        m.diagnostics.push_back(at(humanoids[h], Severity::Warning, ErrorCode::CharacterOutOfRange,
                                   file,
                                   "character " + std::to_string(c) + " of a stream of " +
                                       std::to_string(character_count)));
        c = -1;
      }
    }
    m.character_of[h] = c;
  }
  for (std::size_t c = 0; c < character_count; ++c)
    if (m.humanoids_of(int(c)).empty())
      m.diagnostics.push_back({Severity::Warning, ErrorCode::CharacterWithoutHumanoid,
                               std::string(file), 0, 0,
                               std::string(message_text(ErrorCode::CharacterWithoutHumanoid)) +
                                   ": character " + std::to_string(c) + " (the world has " +
                                   std::to_string(humanoids.size()) + " humanoids)"});
  return m;
}

bool check_character_joints(const HumanoidFound& humanoid,
                            std::span<const std::string> character_joints, int character,
                            std::vector<Diagnostic>& out, std::string_view file) {
  const std::unordered_set<std::string_view> named(character_joints.begin(),
                                                   character_joints.end());
  const std::string who = "character " + std::to_string(character);
  if (humanoid.joint_names.empty() || !named.count(humanoid.joint_names[0])) {
    out.push_back(at(humanoid, Severity::Error, ErrorCode::CharacterJointsMismatch, file,
                     who + " has no joint '" +
                         (humanoid.joint_names.empty() ? std::string() : humanoid.joint_names[0]) +
                         "' (the humanoid's root): it stands still"));
    return false;
  }
  // Humanoid joints the channels leave out are not a mismatch: an encoder leaves out joints
  // that never turn (FORMAT.md 4.1), and they are at rest either way. Channels for joints the
  // humanoid lacks are: that motion is not seen.
  const std::unordered_set<std::string_view> has(humanoid.joint_names.begin(),
                                                 humanoid.joint_names.end());
  std::size_t foreign = 0;
  std::string first;
  for (const std::string& j : character_joints)
    if (!has.count(j) && foreign++ == 0) first = j;
  if (foreign > 0)
    out.push_back(at(humanoid, Severity::Warning, ErrorCode::CharacterJointsMismatch, file,
                     who + " names " + std::to_string(foreign) + " of its " +
                         std::to_string(character_joints.size()) +
                         " joints that the humanoid does not have ('" + first +
                         "' first): their motion is not seen"));
  return true;
}

}  // namespace hanim
