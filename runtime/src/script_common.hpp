// What both ScriptEngines (script_duktape.cpp, script_page.cpp) need alike about a Script's
// fields. Internal to the runtime library.
#pragma once

#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "hanim/vrml/types.hpp"

namespace hanim::runtime::detail {

// The SF type of an MF type's elements; an SF type is its own.
inline vrml::FieldType single_of(vrml::FieldType t) {
  using F = vrml::FieldType;
  switch (t) {
    case F::MFColor:
      return F::SFColor;
    case F::MFFloat:
      return F::SFFloat;
    case F::MFInt32:
      return F::SFInt32;
    case F::MFNode:
      return F::SFNode;
    case F::MFRotation:
      return F::SFRotation;
    case F::MFString:
      return F::SFString;
    case F::MFTime:
      return F::SFTime;
    case F::MFVec2f:
      return F::SFVec2f;
    case F::MFVec3f:
      return F::SFVec3f;
    default:
      return t;
  }
}

// The Script node's own fields, which are not the script's globals.
inline bool is_builtin_script_field(std::string_view name) {
  return name == "url" || name == "directOutput" || name == "mustEvaluate";
}

// An eventOut whose value the script holds as a number, boolean, string or node: it cannot
// change in place, so only an assignment sends it.
inline bool is_primitive(vrml::FieldType t) {
  using F = vrml::FieldType;
  return t == F::SFBool || t == F::SFInt32 || t == F::SFFloat || t == F::SFTime ||
         t == F::SFString || t == F::SFNode;
}

// An MF type's value from a script's list: `each(add)` calls `add(element)` for the list's
// elements in order, and `read(element)` gives an element's value as the SF type of t's elements
// (single_of(t)); an element read as another type (a value that does not convert) is left out.
// Each engine brings its own list and element reader; the list's assembly is this one.
template <class Each, class Read>
vrml::Value mf_from_elements(vrml::FieldType t, Each&& each, Read&& read) {
  vrml::Value out = vrml::make_value(t);
  std::visit(
      [&](auto& list) {
        using T = std::decay_t<decltype(list)>;
        if constexpr (requires { list.push_back(typename T::value_type{}); } &&
                      !std::is_same_v<T, std::string>) {
          using E = typename T::value_type;
          each([&](const auto& element) {
            vrml::Value one = read(element);
            if (auto* e = std::get_if<E>(&one)) list.push_back(std::move(*e));
          });
        }
      },
      out);
  return out;
}

}  // namespace hanim::runtime::detail
