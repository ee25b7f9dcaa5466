// hanim::codec: a pure motion stream codec after Matsushita 1998 ("A Motion Data Stream
// Compressing Method for VRML Humanoid Animation"). Byte spans in, frames out: no files,
// sockets, clocks or printing; errors are returned codes (the only exception that can escape is
// std::bad_alloc from the standard containers). The wire format is docs/FORMAT.md.
#pragma once

#include "hanim/codec/crc32c.hpp"
#include "hanim/codec/decoder.hpp"
#include "hanim/codec/encoder.hpp"
#include "hanim/codec/errors.hpp"
#include "hanim/codec/format.hpp"
#include "hanim/codec/rotation.hpp"
#include "hanim/codec/spline.hpp"
