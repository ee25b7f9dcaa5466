// Writes a Scene back as VRML97 text, and compares two Scenes.
//
// The writer reproduces the file's statements in order, with its DEF names, USE sharing, PROTO
// and EXTERNPROTO declarations, IS bindings, Script interfaces and ROUTEs; only the values given
// explicitly in the file are written (defaults stay implicit). Floats are written in their
// shortest form that reads back to the same bits, so parse -> write -> parse gives equal scenes.
// Inline worlds and EXTERNPROTO files are separate files and are not written.
#pragma once

#include <string>

#include "hanim/vrml/scene.hpp"

namespace hanim::vrml {

struct WriteOptions {
  int indent = 2;           // spaces per level; <= 0 writes no indentation
  int values_per_line = 8;  // MF elements per line in long arrays; <= 0 never wraps
};

// Never fails and never throws (beyond std::bad_alloc); the text is a valid world for any options.
// (A scene made in code with a non-finite float, which the parser never makes, is written as
// inf/nan, which no VRML97 reader accepts.)
std::string write_vrml(const Scene& scene, const WriteOptions& options = {});

// Empty when the two scenes are the same (statements, node types, DEF names, explicit values,
// sharing, IS bindings, PROTO interfaces and bodies, routes); otherwise the first difference.
std::string scene_difference(const Scene& a, const Scene& b);

}  // namespace hanim::vrml
