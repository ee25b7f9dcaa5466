// The node coverage table (hanim/render/coverage.hpp), walked: it names each of the 54 VRML97
// node types once, in the spec's order; every row's example world parses and builds without an
// "unsupported-node" warning (so no node prints "not drawn"); a drawn geometry gives a shape
// with a mesh; and docs/NODES.md holds the table as it is (HANIM_UPDATE_DOCS=1 rewrites it).
#include "hanim/render/coverage.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "hanim/vrml/node_table.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

TEST(NodeCoverage, NamesEveryStandardNodeOnceInTheSpecsOrder) {
  const auto specs = vrml::vrml97_node_specs();
  const auto rows = node_coverage();
  ASSERT_EQ(rows.size(), specs.size());
  EXPECT_EQ(rows.size(), 54u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].node, specs[i].name) << "row " << i;
    EXPECT_FALSE(rows[i].how.empty()) << rows[i].node;
    EXPECT_NE(role_name(rows[i].role), "unknown") << rows[i].node;
    EXPECT_NE(drawing_name(rows[i].drawing), "unknown") << rows[i].node;
  }
}

// Does `n` (or anything below it, through fields) have type `type` (a Script has a type of its
// own: by name)?
bool contains(const vrml::Node* n, std::string_view type, int depth = 0) {
  if (!n || depth > 32) return false;
  if (n->type && n->type->name == type) return true;
  for (const vrml::FieldEntry& f : n->fields) {
    if (const auto* one = std::get_if<vrml::Node*>(&f.value))
      if (contains(*one, type, depth + 1)) return true;
    if (const auto* many = std::get_if<std::vector<vrml::Node*>>(&f.value))
      for (const vrml::Node* k : *many)
        if (contains(k, type, depth + 1)) return true;
  }
  return false;
}

TEST(NodeCoverage, EveryExampleBuildsWithoutAnUnsupportedNode) {
  const WorldOptions options;  // textures loaded: the examples' files do not exist (warned)
  for (const NodeCoverage& row : node_coverage()) {
    SCOPED_TRACE(std::string(row.node) + ": " + std::string(row.example));
    auto t = test::world_from_text(row.example, options);
    ASSERT_TRUE(t->parsed.scene);
    bool found = false;
    for (const vrml::Node* root : t->parsed.scene->roots())
      found = found || contains(root, row.node);
    EXPECT_TRUE(found) << "the example does not hold the node";
    for (const WorldWarning& w : t->world.warnings)
      EXPECT_NE(w.code, WorldWarningCode::UnsupportedNode) << w.message;
    if (row.role == NodeRole::Geometry && row.drawing != NodeDrawing::NotVisual) {
      bool mesh = false;
      for (const ShapeData& s : t->world.shapes)
        mesh = mesh || (s.mesh >= 0 && !t->world.meshes[std::size_t(s.mesh)].positions.empty());
      EXPECT_TRUE(mesh) << "a drawn geometry gives no mesh";
    }
  }
}

std::string table_text() {
  std::ostringstream o;
  o << "<!-- nodes:begin -->\n<!-- generated: tests/render/coverage_test.cpp from "
       "render/src/coverage.cpp (HANIM_UPDATE_DOCS=1 rewrites) -->\n\n";
  o << "| node | role | in a picture | how |\n|---|---|---|---|\n";
  for (const NodeCoverage& row : node_coverage())
    o << "| " << row.node << " | " << role_name(row.role) << " | " << drawing_name(row.drawing)
      << " | " << row.how << " |\n";
  o << "\n<!-- nodes:end -->";
  return o.str();
}

TEST(NodeCoverage, DocsNodesHoldsTheTable) {
  const std::filesystem::path doc = std::filesystem::path(HANIM_SOURCE_DIR) / "docs" / "NODES.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto b = text.find("<!-- nodes:begin -->");
  const std::string end_mark = "<!-- nodes:end -->";
  const auto e = text.find(end_mark);
  ASSERT_NE(b, std::string::npos) << "no <!-- nodes:begin --> in " << doc;
  ASSERT_NE(e, std::string::npos) << "no <!-- nodes:end --> in " << doc;
  const std::string now = text.substr(0, b) + table_text() + text.substr(e + end_mark.size());
  if (const char* u = std::getenv("HANIM_UPDATE_DOCS"); u && std::string(u) == "1") {
    std::ofstream(doc) << now;
    GTEST_SKIP() << "rewrote " << doc;
  }
  EXPECT_EQ(text, now) << "docs/NODES.md is out of date: run with HANIM_UPDATE_DOCS=1";
}

}  // namespace
}  // namespace hanim::render
