// The manifest and the packet index moved to hanim::stream (stream/manifest.hpp), so that the
// curl-free client logic (stream/client_core.hpp) and a web player read it too; net keeps its
// names for the server, the catalog and the programs that use them.
#pragma once

#include "hanim/stream/manifest.hpp"

namespace hanim::net {

using stream::code_name;
using stream::index_packets;
using stream::kMaxManifestBytes;
using stream::kMaxManifestDepth;
using stream::Manifest;
using stream::manifest_to_json;
using stream::ManifestError;
using stream::ManifestErrorCode;
using stream::message_text;
using stream::PacketIndex;
using stream::PacketRef;
using stream::parse_manifest;
using stream::Representation;
using stream::safe_name;
using stream::stream_name_from_path;

}  // namespace hanim::net
