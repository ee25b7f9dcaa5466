// What both ScriptEngines (script_duktape.cpp, script_page.cpp) need alike about a Script's
// fields. Internal to the runtime library.
#pragma once

#include <string_view>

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

}  // namespace hanim::runtime::detail
