// `hanim parse WORLD.wrl [--json]`: load a world and summarise it.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "hanim/hanim/recognize.hpp"
#include "hanim/vrml/parser.hpp"
#include "hanim/vrml/writer.hpp"
#include "json.hpp"
#include "options.hpp"

namespace hanim::cli {

namespace {
struct Summary {
  std::map<std::string, std::size_t> by_type;  // node type name -> count
  std::size_t nodes = 0;
  std::map<std::string, std::size_t> proto_uses;
  std::size_t inlines_loaded = 0, inlines_total = 0;
};

Summary summarise(const vrml::Scene& scene) {
  Summary s;
  for (const vrml::Node* n : scene.reachable_nodes()) {
    ++s.nodes;
    ++s.by_type[n->type->name];
    if (n->type->kind == vrml::NodeKind::Proto || n->type->kind == vrml::NodeKind::ExternProto)
      ++s.proto_uses[n->type->name];
    if (n->type->name == "Inline" && n->type->kind == vrml::NodeKind::Builtin) {
      ++s.inlines_total;
      if (n->inline_scene) ++s.inlines_loaded;
    }
  }
  return s;
}
}  // namespace

int parse_command(int argc, char** argv) {
  bool json = false, no_inline = false;
  std::string path;
  vrml::ParseOptions options;
  std::vector<std::string> roots;
  std::string write_to;
  CLI::App app{"", "hanim parse"};
  setup_app(
      app, "usage: hanim parse WORLD.wrl [--json] [--allow DIR]... [--no-inline] [--write OUT.wrl]",
      "Loads a VRML97 world (gzip-compressed or not) and prints its diagnostics as\n"
      "file:line:col: severity: message, the node count per type, the PROTOs defined and used.",
      "exit status: 0 the world loaded (warnings allowed), 1 it did not, 2 bad usage");
  app.add_option("WORLD", path, "the world to load (.wrl or .wrl.gz)")->required()->type_name("");
  app.add_flag("--json", json,
               "print one JSON object instead (keys: file, loaded, diagnostics,\n"
               "node_count, node_types, protos, routes, inlines, humanoids, bytes)");
  app.add_option("--allow", roots,
                 "also read files under DIR (default: only the world's own directory\n"
                 "tree); may be repeated")
      ->type_name("DIR")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  app.add_flag("--no-inline", no_inline, "do not load Inline worlds or EXTERNPROTO files");
  app.add_option("--write", write_to,
                 "write the parsed world back as VRML97 to FILE ('-': standard output)")
      ->type_name("FILE");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (no_inline) {
    options.load_inlines = false;
    options.load_externprotos = false;
  }
  if (!roots.empty()) {
    // The world's own directory stays allowed beside the extra roots.
    std::string dir = std::filesystem::path(path).parent_path().string();
    roots.push_back(dir.empty() ? "." : dir);
    options.resolver = vrml::FileResolver(roots);
  }

  vrml::ParseResult result = vrml::parse_file(path, options);
  if (!write_to.empty()) {
    std::string text = vrml::write_vrml(*result.scene);
    std::FILE* f = write_to == "-" ? stdout : std::fopen(write_to.c_str(), "wb");
    if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size()) {
      std::fprintf(stderr, "hanim parse: cannot write %s\n", write_to.c_str());
      if (f && f != stdout) std::fclose(f);
      return 1;
    }
    if (f != stdout) std::fclose(f);
    if (write_to == "-") return result.ok() ? 0 : 1;
  }
  Summary s = summarise(*result.scene);
  auto protos = result.scene->protos();
  auto humanoids = find_humanoids(*result.scene);

  if (json) {
    Json diagnostics = Json::array();
    for (const auto& d : result.diagnostics)
      diagnostics.push_back(
          {{"severity", d.severity == vrml::Severity::Error ? "error" : "warning"},
           {"code", vrml::code_name(d.code)},
           {"file", d.file},
           {"line", d.line},
           {"column", d.column},
           {"message", d.message}});
    Json node_types = Json::object();
    for (const auto& [name, count] : s.by_type) node_types[name] = count;
    Json proto_list = Json::array();
    for (const auto* p : protos) {
      auto it = s.proto_uses.find(p->type.name);
      proto_list.push_back({{"name", p->type.name},
                            {"extern", p->is_extern()},
                            {"resolved", !p->is_extern() || p->implementation != nullptr},
                            {"uses", it == s.proto_uses.end() ? std::size_t{0} : it->second}});
    }
    Json humanoid_list = Json::array();
    for (const auto& h : humanoids)
      humanoid_list.push_back(
          {{"name", h.name}, {"version", h.version}, {"joints", h.joint_names}});
    print_json({{"file", path},
                {"loaded", result.ok()},
                {"diagnostics", std::move(diagnostics)},
                {"node_count", s.nodes},
                {"node_types", std::move(node_types)},
                {"protos", std::move(proto_list)},
                {"routes", result.scene->routes.size()},
                {"inlines", {{"total", s.inlines_total}, {"loaded", s.inlines_loaded}}},
                {"humanoids", std::move(humanoid_list)},
                {"bytes", result.bytes_read}});
    return result.ok() ? 0 : 1;
  }

  for (const auto& d : result.diagnostics) std::fprintf(stderr, "%s\n", vrml::format(d).c_str());
  std::size_t errors = 0, warnings = 0;
  for (const auto& d : result.diagnostics)
    (d.severity == vrml::Severity::Error ? errors : warnings)++;
  std::printf("%s: %s, %zu error(s), %zu warning(s), %llu bytes\n", path.c_str(),
              result.ok() ? "loaded" : "did not load", errors, warnings,
              static_cast<unsigned long long>(result.bytes_read));
  std::printf("nodes: %zu\n", s.nodes);
  for (const auto& [name, count] : s.by_type) std::printf("  %-28s %zu\n", name.c_str(), count);
  std::printf("PROTOs defined: %zu\n", protos.size());
  for (const auto* p : protos) {
    auto it = s.proto_uses.find(p->type.name);
    std::printf("  %-28s %s, used %zu time(s)\n", p->type.name.c_str(),
                p->is_extern()
                    ? (p->implementation ? "EXTERNPROTO (loaded)" : "EXTERNPROTO (interface only)")
                    : "PROTO",
                it == s.proto_uses.end() ? std::size_t{0} : it->second);
  }
  std::printf("routes: %zu\n", result.scene->routes.size());
  for (const auto& h : humanoids) {
    std::printf("humanoid \"%s\" (H-Anim %s): %zu joints\n", h.name.c_str(),
                h.version.empty() ? "?" : h.version.c_str(), h.joint_names.size());
    std::string line = " ";
    for (const auto& j : h.joint_names) {
      if (line.size() + j.size() > 96) {
        std::printf("%s\n", line.c_str());
        line = " ";
      }
      line += ' ' + j;
    }
    std::printf("%s\n", line.c_str());
  }
  if (s.inlines_total)
    std::printf("inlines: %zu of %zu loaded\n", s.inlines_loaded, s.inlines_total);
  return result.ok() ? 0 : 1;
}

}  // namespace hanim::cli
