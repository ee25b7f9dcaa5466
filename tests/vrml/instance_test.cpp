// The instance-field view of PROTO bodies (instance.hpp): IS followed to the instance's value,
// through nested PROTOs, EXTERNPROTO interfaces matched by name, and the frames registry.
#include "hanim/vrml/instance.hpp"

#include <gtest/gtest.h>

#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

const Node* def(const ParseResult& r, std::string_view name) {
  for (const Node& n : r.scene->all_nodes())
    if (n.def_name == name) return &n;
  return nullptr;
}

template <class T>
T value_of(const FieldView& v) {
  EXPECT_NE(v.value, nullptr);
  return v.value ? std::get<T>(*v.value) : T{};
}

TEST(InstanceView, IsTakesTheInstancesValueOrTheInterfaceDefault) {
  auto r = parse(
      "PROTO P [ field SFFloat size 2 exposedField SFColor tint 1 0 0 ] {\n"
      "  DEF M Material { diffuseColor IS tint shininess 0.5 transparency IS size }\n"
      "}\n"
      "Shape { appearance Appearance { material DEF A P { size 0.25 } } }\n"
      "Shape { appearance Appearance { material DEF B P { } } }\n"
      "DEF G Group { }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node *a = def(r, "A"), *b = def(r, "B"), *m = def(r, "M");
  EXPECT_TRUE(is_proto_instance(a));
  EXPECT_FALSE(is_proto_instance(def(r, "G")));
  EXPECT_FALSE(is_proto_instance(nullptr));
  const ProtoDecl* decl = instance_implementation(a);
  ASSERT_NE(decl, nullptr);
  EXPECT_EQ(decl, r.scene->protos()[0]);
  EXPECT_EQ(instance_implementation(def(r, "G")), nullptr);

  InstanceFrames frames;
  const InstanceFrame* fa = frames.get(a, decl, nullptr);
  const InstanceFrame* fb = frames.get(b, decl, nullptr);
  EXPECT_EQ(frames.get(a, decl, nullptr), fa);  // made once
  EXPECT_NE(fa, fb);
  EXPECT_EQ(frames.find(a, decl, nullptr), fa);
  EXPECT_EQ(frames.find(a, decl, fb), nullptr);
  EXPECT_EQ(frames.size(), 2u);

  EXPECT_EQ(value_of<float>(field_view(m, "transparency", fa)), 0.25f);  // A's value
  EXPECT_EQ(value_of<float>(field_view(m, "transparency", fb)), 2.0f);   // the default
  EXPECT_EQ(value_of<Color>(field_view(m, "diffuseColor", fb)), (Color{1, 0, 0}));
  EXPECT_EQ(value_of<float>(field_view(m, "shininess", fa)), 0.5f);  // not bound: its own
  // Outside a frame a bound field is the node's own (here its default).
  EXPECT_EQ(value_of<float>(field_view(m, "transparency", nullptr)), 0.0f);
  EXPECT_EQ(field_view(m, "nothing", fa).value, nullptr);
  EXPECT_EQ(field_view(nullptr, "shininess", fa).value, nullptr);
}

TEST(InstanceView, NestedProtosAndTheFrameOfNodeValues) {
  auto r = parse(
      "PROTO Inner [ exposedField SFVec3f at 0 0 0 eventOut SFVec3f moved\n"
      "              exposedField MFNode kids [] ] {\n"
      "  DEF Leaf Transform { translation_changed IS moved translation IS at children IS kids }\n"
      "}\n"
      "PROTO Outer [ exposedField SFVec3f pos 1 1 1 field MFNode stuff [] ] {\n"
      "  DEF Mid Inner { at IS pos kids IS stuff }\n"
      "}\n"
      "DEF O Outer { stuff [ DEF Given Group { } ] }\n"
      "DEF Q Outer { pos 3 0 0 }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node *o = def(r, "O"), *q = def(r, "Q"), *mid = def(r, "Mid"), *leaf = def(r, "Leaf");
  InstanceFrames frames;
  const InstanceFrame* fo = frames.get(o, instance_implementation(o), nullptr);
  const InstanceFrame* fm = frames.get(mid, instance_implementation(mid), fo);
  // Two levels of IS, down to Outer's default; the eventOut bound to the same field first
  // carries no value and is passed over.
  EXPECT_EQ(value_of<Vec3f>(field_view(leaf, "translation", fm)), (Vec3f{1, 1, 1}));
  const InstanceFrame* fq = frames.get(q, instance_implementation(q), nullptr);
  const InstanceFrame* fqm = frames.get(mid, instance_implementation(mid), fq);
  EXPECT_EQ(value_of<Vec3f>(field_view(leaf, "translation", fqm)), (Vec3f{3, 0, 0}));
  // Nodes given to O live in O's own frame (the top level), not in the bodies.
  const FieldView kids = field_view(leaf, "children", fm);
  ASSERT_NE(kids.value, nullptr);
  const auto& nodes = std::get<std::vector<Node*>>(*kids.value);
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0], def(r, "Given"));
  EXPECT_EQ(kids.frame, nullptr);
  // Another registry's frames of the same expansion are the same expansion.
  InstanceFrames other;
  const InstanceFrame* ofo = other.get(o, instance_implementation(o), nullptr);
  const InstanceFrame* ofm = other.get(mid, instance_implementation(mid), ofo);
  EXPECT_TRUE(same_expansion(ofm, fm));
  EXPECT_TRUE(same_expansion(fm, fm));
  EXPECT_TRUE(same_expansion(nullptr, nullptr));
  EXPECT_FALSE(same_expansion(ofm, fqm));  // Mid of Q, not of O
  EXPECT_FALSE(same_expansion(ofm, ofo));
  EXPECT_FALSE(same_expansion(fo, nullptr));
  // A value of the body's own stays in the frame it was read in.
  EXPECT_EQ(field_view(leaf, "scale", fm).frame, fm);
}

TEST(InstanceView, AnExternProtoInterfaceIsMatchedByName) {
  // The EXTERNPROTO lists the built-in Material's members in an order of its own.
  auto r = parse(
      "EXTERNPROTO M [ exposedField SFFloat shininess exposedField SFColor diffuseColor ]\n"
      "  \"urn:web3d:vrml97:node:Material\"\n"
      "Shape { appearance Appearance { material DEF X M { diffuseColor 0 0 1 } } }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* x = def(r, "X");
  const ProtoDecl* impl = instance_implementation(x);
  ASSERT_NE(impl, nullptr);
  EXPECT_NE(impl, x->type->proto);  // the implementation, not the EXTERNPROTO
  InstanceFrames frames;
  const InstanceFrame* f = frames.get(x, impl, nullptr);
  EXPECT_EQ(instance_field(*f, 1), x->type->find_exact("diffuseColor"));
  EXPECT_EQ(instance_field(*f, 7), -1);
  const Node* body = impl->first_node();
  EXPECT_EQ(value_of<Color>(field_view(body, "diffuseColor", f)), (Color{0, 0, 1}));
  EXPECT_EQ(value_of<float>(field_view(body, "shininess", f)), 0.2f);     // built-in default
  EXPECT_EQ(value_of<float>(field_view(body, "transparency", f)), 0.0f);  // not declared
}

}  // namespace
}  // namespace hanim::vrml
