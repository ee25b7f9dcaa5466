// Uses the installed libraries: parses a small humanoid (vrml, hanim), formats a diagnostic
// (core), encodes and decodes nothing but a packet header (codec), and, when the package has
// them, calls into net and render so that their link dependencies are exercised too.
#include <hanim/codec/format.hpp>
#include <hanim/core/diagnostics.hpp>
#include <hanim/hanim/recognize.hpp>
#include <hanim/vrml/parser.hpp>

#include <cstdio>
#include <vector>

#if HANIM_HAS_NET
#include <hanim/net/manifest.hpp>
#endif
#if HANIM_HAS_RENDER
#include <hanim/render/status.hpp>
#endif
#if HANIM_HAS_RENDER_OSMESA
#include <hanim/render/osmesa_context.hpp>
#endif

int main() {
  auto r = hanim::vrml::parse_string(
      "#VRML V2.0 utf8\n"
      "PROTO Joint [ exposedField SFString name \"\" exposedField MFNode children [] ] { Group {} "
      "}\n"
      "PROTO Humanoid [ exposedField SFString name \"\" exposedField MFNode humanoidBody [] ] "
      "{ Group {} }\n"
      "DEF T Transform { children Humanoid { name \"h\" humanoidBody Joint { name \"HumanoidRoot\" "
      "} } }",
      "consumer.wrl");
  auto roots = r.scene->roots();
  auto humanoids = hanim::find_humanoids(*r.scene);
  if (!r.ok() || roots.size() != 1 || roots[0]->def_name != "T" || humanoids.size() != 1 ||
      humanoids[0].joint_names.size() != 1) {
    std::fprintf(stderr, "installed hanim libraries parsed the world wrongly\n");
    return 1;
  }
  if (hanim::core::format(hanim::core::Severity::Warning, {"a.wrl", 3, 0}, "x") !=
      "a.wrl:3: warning: x") {
    std::fprintf(stderr, "installed hanim::core formats wrongly\n");
    return 1;
  }
  std::vector<std::uint8_t> packet;
  const std::uint8_t body[4] = {1, 2, 3, 4};
  if (hanim::codec::append_packet(hanim::codec::PacketType::Data, body, packet) !=
          hanim::codec::ErrorCode::Ok ||
      !hanim::codec::parse_packet_header(packet).ok()) {
    std::fprintf(stderr, "installed hanim::codec cannot read its own packet header\n");
    return 1;
  }
#if HANIM_HAS_NET
  if (!hanim::net::safe_name("walk") || hanim::net::safe_name("..")) {
    std::fprintf(stderr, "installed hanim::net judges names wrongly\n");
    return 1;
  }
#endif
#if HANIM_HAS_RENDER
  if (hanim::render::format(hanim::render::Status{}).empty()) {
    std::fprintf(stderr, "installed hanim::render formats nothing\n");
    return 1;
  }
#endif
#if HANIM_HAS_RENDER_OSMESA
  // Linked and called; a machine without a usable OSMesa driver is not the package's fault.
  hanim::render::Status s;
  auto gl = hanim::render::OsMesaContext::create(s);
  std::printf("OSMesa context: %s\n", gl ? "made" : hanim::render::format(s).c_str());
#endif
  std::printf("installed hanim libraries work: %zu node(s), humanoid '%s'\n",
              r.scene->reachable_nodes().size(), humanoids[0].name.c_str());
  return 0;
}
