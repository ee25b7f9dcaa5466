// docs/ERRORS.md is generated from the code and the bad-input files, and checked: every
// diagnostic code of every library is listed with its stable name and exact text, and every file
// of the bad-input catalogue gets the diagnostic the document says. HANIM_UPDATE_DOCS=1 rewrites
// the generated part of the document (between its markers); otherwise a difference fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/format.hpp"
#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/skin.hpp"
#include "hanim/net/client.hpp"
#include "hanim/net/manifest.hpp"
#include "hanim/runtime/runtime.hpp"
#if HANIM_HAVE_RENDER
#include "hanim/render/world.hpp"
#endif
#include "hanim/vrml/parser.hpp"
#include "hanim/vrml/resolver.hpp"

namespace hanim {
namespace {

namespace fs = std::filesystem;
const fs::path kData = HANIM_TEST_DATA;
const fs::path kDoc = fs::path(HANIM_SOURCE_DIR) / "docs" / "ERRORS.md";

// The message as a user sees it, with the checkout's path taken out so the document is stable.
std::string shown(std::string s) {
  const std::string top = kData.string() + "/";
  for (std::size_t at; (at = s.find(top)) != std::string::npos;)
    s.replace(at, top.size(), "tests/data/");
  for (char& c : s)
    if (c == '|') c = '/';
  return s;
}

// Diagnostics of a hanim bad-input world: skeleton, then skin, then animation.
std::vector<Diagnostic> hanim_diagnostics(const fs::path& file) {
  std::vector<Diagnostic> out;
  vrml::ParseResult p = vrml::parse_file(file.string());
  for (const SkeletonResult& s : build_skeletons(*p.scene)) {
    out.insert(out.end(), s.diagnostics.begin(), s.diagnostics.end());
    if (!s.ok) continue;
    SkinResult skin = build_skin(s.skeleton, file.string());
    out.insert(out.end(), skin.diagnostics.begin(), skin.diagnostics.end());
    AnimationResult a = extract_animations(*p.scene, s.skeleton, 30);
    out.insert(out.end(), a.diagnostics.begin(), a.diagnostics.end());
  }
  return out;
}

// Damaged streams made from the golden v1 stream, one per decoder error the catalogue shows.
std::vector<std::uint8_t> golden() {
  std::ifstream in(kData / "codec" / "golden_v1_paper30.hms", std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
std::vector<std::vector<std::uint8_t>> packets(const std::vector<std::uint8_t>& s) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t at = 0; at + codec::kPacketHeaderBytes <= s.size();) {
    auto h = codec::parse_packet_header(std::span(s).subspan(at));
    if (!h) break;
    const std::size_t n = codec::kPacketHeaderBytes + h->payload_length;
    out.emplace_back(s.begin() + at, s.begin() + at + n);
    at += n;
  }
  return out;
}
std::vector<std::uint8_t> join(const std::vector<std::vector<std::uint8_t>>& ps) {
  std::vector<std::uint8_t> out;
  for (const auto& p : ps) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct StreamCase {
  std::string what;
  std::vector<std::uint8_t> bytes;
  codec::Limits limits;
};
std::vector<StreamCase> stream_cases() {
  const auto g = golden();
  const auto ps = packets(g);
  std::vector<StreamCase> c;
  c.push_back({"the stream cut in the middle of a packet", {g.begin(), g.end() - 7}, {}});
  auto flip_payload = g;
  flip_payload[ps[0].size() + codec::kPacketHeaderBytes + 5] ^= 0x10;
  c.push_back({"one bit flipped in a data packet's payload", flip_payload, {}});
  auto flip_header = g;
  flip_header[ps[0].size() + 9] ^= 0x01;
  c.push_back({"one bit flipped in a packet header's length", flip_header, {}});
  auto garbage = g;
  garbage.insert(garbage.begin() + ps[0].size(), {'j', 'u', 'n', 'k'});
  c.push_back({"bytes that are not a packet between two packets", garbage, {}});
  std::vector<std::uint8_t> v3;
  codec::append_packet(codec::PacketType::Data, std::span(ps[1]).subspan(codec::kPacketHeaderBytes),
                       v3, codec::kNewestFormatVersion + 1);
  c.push_back({"a packet of format version 6 (this reader reads 1 to 5)", join({ps[0], v3}), {}});
  std::vector<std::uint8_t> unknown;
  const std::uint8_t body[4] = {1, 2, 3, 4};
  codec::append_packet(static_cast<codec::PacketType>(9), body, unknown);
  c.push_back({"a packet of a type version 1 does not define", join({ps[0], unknown, ps[1]}), {}});
  c.push_back({"data before any channel definition", join({ps[1], ps[0], ps[2]}), {}});
  c.push_back({"two data packets swapped", join({ps[0], ps[2], ps[1]}), {}});
  c.push_back({"a data packet lost", join({ps[0], ps[1], ps[3]}), {}});
  codec::Limits small;
  small.max_payload_bytes = 64;
  c.push_back({"a packet longer than the reader's limit (64 bytes here)", g, small});
  return c;
}

// Damaged scenes made from the golden v5 stream (several characters), one per per-character
// diagnostic: a packet's payload changed, and the packet written again with its CRCs.
std::vector<std::uint8_t> golden_scene() {
  std::ifstream in(kData / "codec" / "golden_v5_scene.hms", std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
std::vector<std::uint8_t> repacket(const std::vector<std::uint8_t>& p, std::size_t at,
                                   std::uint8_t value) {
  std::vector<std::uint8_t> payload(p.begin() + codec::kPacketHeaderBytes, p.end()), out;
  payload.at(at) = value;
  codec::append_packet(static_cast<codec::PacketType>(p[5]), payload, out, p[4]);
  return out;
}
std::vector<StreamCase> scene_cases() {
  const auto ps = packets(golden_scene());  // 3 definitions, 3 data packets
  std::vector<StreamCase> c;
  c.push_back({"character 1's definition lost", join({ps[0], ps[2], ps[3], ps[4], ps[5]}), {}});
  c.push_back({"a definition of character 3 of 3",
               join({ps[0], ps[1], ps[2], repacket(ps[2], 0, 3), ps[3]}),
               {}});
  c.push_back({"character 2 defined again for a scene of 4",
               join({ps[0], ps[1], ps[2], repacket(ps[2], 1, 4), ps[3]}),
               {}});
  c.push_back({"character 0's definition sent as character 1's (another definition under its id)",
               join({ps[0], ps[1], ps[2], repacket(ps[0], 0, 1), ps[3]}),
               {}});
  c.push_back({"a block for character 7 of 3",
               join({ps[0], ps[1], ps[2], repacket(ps[3], 9, 7), ps[4]}),
               {}});
  return c;
}

// One class of tests/data/bad/catalogue.tsv: its example file and every diagnostic line the file
// must get, in order (a row with the first three columns empty adds a line to the class above).
struct CatalogueRow {
  std::string what, reader, file;
  std::vector<std::string> lines;
};
std::vector<CatalogueRow> catalogue() {
  std::ifstream in(kData / "bad" / "catalogue.tsv");
  std::vector<CatalogueRow> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cols.push_back(c);
    if (cols.size() != 4 || cols[3].empty()) {
      ADD_FAILURE() << "catalogue.tsv: not 4 columns: " << line;
      continue;
    }
    if (cols[0].empty() && cols[1].empty() && cols[2].empty()) {
      if (rows.empty())
        ADD_FAILURE() << "catalogue.tsv: a continuation row before any class: " << line;
      else
        rows.back().lines.push_back(cols[3]);
      continue;
    }
    rows.push_back(CatalogueRow{cols[0], cols[1], cols[2], {cols[3]}});
  }
  return rows;
}

// Every diagnostic `row`'s file gets, as a user sees it, in order.
std::vector<std::string> catalogue_reports(const CatalogueRow& row) {
  std::vector<std::string> found;
  const fs::path file = kData / row.file;
  if (row.reader == "vrml") {
    vrml::ParseOptions options;
    options.resolver = vrml::FileResolver({kData.string()});
    for (const vrml::Diagnostic& d : vrml::parse_file(file.string(), options).diagnostics)
      found.push_back(shown(vrml::format(d)));
  } else if (row.reader == "hanim") {
    for (const Diagnostic& d : hanim_diagnostics(file)) found.push_back(shown(format(d)));
  } else if (row.reader == "bvh") {
    for (const Diagnostic& d : read_bvh_file(file.string()).diagnostics)
      found.push_back(shown(format(d)));
  } else {
    ADD_FAILURE() << "catalogue.tsv: unknown reader " << row.reader;
  }
  return found;
}

constexpr const char* kRenderHeading = "\n### Renderer's world warnings";

// build_world's warnings. Without the renderer in the build the document's own section is kept
// (it cannot be checked then).
std::string render_section() {
#if HANIM_HAVE_RENDER
  std::ostringstream o;
  o << kRenderHeading << " (`hanim::render::WorldWarningCode`)\n\n";
  o << "Warnings of `hanim::render::build_world` (printed by hanim-view): the world is drawn "
       "without the part named.\n\n";
  o << "| code | name | text |\n|---|---|---|\n";
  for (int i = 0; i < 256; ++i) {
    const auto code = static_cast<render::WorldWarningCode>(i);
    if (render::code_name(code) == "unknown") continue;
    o << "| " << i << " | `" << render::code_name(code) << "` | " << render::message_text(code)
      << " |\n";
  }
  return o.str();
#else
  std::ifstream in(kDoc);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const auto b = doc.find(kRenderHeading), e = doc.find("<!-- errors:end -->");
  return b == std::string::npos || e == std::string::npos || e < b ? std::string()
                                                                   : doc.substr(b, e - b);
#endif
}

std::string generate() {
  std::ostringstream o;
  o << "<!-- generated: tests/docs/errors_doc_test.cpp (HANIM_UPDATE_DOCS=1 rewrites) -->\n\n";

  o << "### Classes of bad input (`tests/data/bad/catalogue.tsv`)\n\n";
  o << "| class | file | reader | what it reports |\n|---|---|---|---|\n";
  for (const CatalogueRow& row : catalogue()) {
    std::string reports;
    for (const std::string& text : catalogue_reports(row))
      reports += (reports.empty() ? "" : "<br>") + ("`" + text + "`");
    o << "| " << row.what << " | `tests/data/" << row.file << "` | " << row.reader << " | "
      << reports << " |\n";
  }
  o << "\n";

  o << "### VRML97 parser (`hanim::vrml::ErrorCode`)\n\n";
  o << "| code | name | text | example input | what it reports |\n|---|---|---|---|---|\n";
  for (int i = 0; i < 256; ++i) {
    const auto code = static_cast<vrml::ErrorCode>(i);
    if (vrml::code_name(code) == "unknown") continue;
    const std::string name(vrml::code_name(code));
    const fs::path file = kData / "vrml" / "bad" / (name + ".wrl");
    std::string example = "-", got = "(not from a file: see the unit tests)";
    if (fs::exists(file)) {
      example = "`tests/data/vrml/bad/" + name + ".wrl`";
      // As tests/vrml/data_files_test.cpp reads them: the data folder is the allowed root.
      vrml::ParseOptions options;
      options.resolver = vrml::FileResolver({kData.string()});
      vrml::ParseResult r = vrml::parse_file(file.string(), options);
      got = "**missing**";
      for (const vrml::Diagnostic& d : r.diagnostics)
        if (d.code == code) {
          got = "`" + shown(vrml::format(d)) + "`";
          break;
        }
    }
    o << "| " << i << " | `" << name << "` | " << vrml::message_text(code) << " | " << example
      << " | " << got << " |\n";
  }

  o << "\n### H-Anim model and motion (`hanim::ErrorCode`)\n\n";
  o << "| code | name | text | example input | what it reports |\n|---|---|---|---|---|\n";
  for (int i = 0; i < 256; ++i) {
    const auto code = static_cast<ErrorCode>(i);
    if (code_name(code) == "unknown") continue;
    const std::string name(code_name(code));
    std::string example = "-", got = "(not from a file: see the unit tests)";
    std::vector<Diagnostic> ds;
    if (fs::exists(kData / "hanim" / "bad" / (name + ".wrl"))) {
      example = "`tests/data/hanim/bad/" + name + ".wrl`";
      ds = hanim_diagnostics(kData / "hanim" / "bad" / (name + ".wrl"));
    } else if (fs::exists(kData / "bvh" / (name + ".bvh"))) {
      example = "`tests/data/bvh/" + name + ".bvh`";
      ds = read_bvh_file((kData / "bvh" / (name + ".bvh")).string()).diagnostics;
    }
    if (example != "-") {
      got = "**missing**";
      for (const Diagnostic& d : ds)
        if (d.code == code) {
          got = "`" + shown(format(d)) + "`";
          break;
        }
    }
    o << "| " << i << " | `" << name << "` | " << message_text(code) << " | " << example << " | "
      << got << " |\n";
  }

  o << "\n### Stream decoder (`hanim::codec::ErrorCode`)\n\n";
  o << "| code | name | severity | text |\n|---|---|---|---|\n";
  for (int i = 1; i < 256; ++i) {
    const auto code = static_cast<codec::ErrorCode>(i);
    if (codec::code_name(code) == "unknown") continue;
    o << "| " << i << " | `" << codec::code_name(code) << "` | "
      << (codec::severity(code) == codec::Severity::Error ? "error" : "warning") << " | "
      << codec::message_text(code) << " |\n";
  }
  o << "\nDamaged streams (made from `tests/data/codec/golden_v1_paper30.hms`, 1 definition and "
       "3 data packets) and what the decoder reports, in order; every intact packet still "
       "decodes:\n\n| damage | reported | blocks decoded |\n|---|---|---|\n";
  for (const StreamCase& c : stream_cases()) {
    codec::Decoder d(c.limits);
    d.push(c.bytes);
    d.finish();
    std::string errors;
    int blocks = 0;
    for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;) {
      if (e == codec::DecodeEvent::Block) ++blocks;
      if (e == codec::DecodeEvent::Error)
        errors += (errors.empty() ? "" : ", ") + std::string("`") +
                  std::string(codec::code_name(d.error().code)) + "` at byte " +
                  std::to_string(d.error().offset);
    }
    o << "| " << c.what << " | " << (errors.empty() ? "nothing" : errors) << " | " << blocks
      << " |\n";
  }

  o << "\nDamaged streams of several characters (made from `tests/data/codec/golden_v5_scene.hms`: "
       "3 characters, 3 definitions, data packets of 3, 3 and 2 blocks): each costs only the "
       "definition or block at fault, the other characters keep playing:\n\n| damage | reported "
       "| blocks decoded per character |\n|---|---|---|\n";
  for (const StreamCase& c : scene_cases()) {
    codec::Decoder d(c.limits);
    d.push(c.bytes);
    d.finish();
    std::string errors;
    int blocks[3] = {0, 0, 0};
    for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;) {
      if (e == codec::DecodeEvent::Block && d.block().character < 3) ++blocks[d.block().character];
      if (e == codec::DecodeEvent::Error)
        errors += (errors.empty() ? "" : ", ") + std::string("`") +
                  std::string(codec::code_name(d.error().code)) + "` at byte " +
                  std::to_string(d.error().offset);
    }
    o << "| " << c.what << " | " << (errors.empty() ? "nothing" : errors) << " | " << blocks[0]
      << ", " << blocks[1] << ", " << blocks[2] << " |\n";
  }

  o << "\n### Stream manifest (`hanim::net::ManifestErrorCode`)\n\n";
  o << "| code | name | text | example manifest | what it reports |\n|---|---|---|---|---|\n";
  // One small manifest per code, parsed by the reader itself: the last column is its message.
  const std::map<net::ManifestErrorCode, std::string> examples = {
      {net::ManifestErrorCode::TooLarge, std::string(net::kMaxManifestBytes + 1, ' ')},
      {net::ManifestErrorCode::Syntax, R"({"representations": [})"},
      {net::ManifestErrorCode::TooDeep, std::string(40, '[') + std::string(40, ']')},
      {net::ManifestErrorCode::NotAnObject, "[1, 2]"},
      {net::ManifestErrorCode::MissingKey, R"({"representations": [{"id": "a"}]})"},
      {net::ManifestErrorCode::WrongType,
       R"({"representations": [{"url": "a", "channels": "x"}]})"},
      {net::ManifestErrorCode::OutOfRange,
       R"({"representations": [{"url": "a", "bytes_per_s": 1e400}]})"},
  };
  for (int i = 1; i < 256; ++i) {
    const auto code = static_cast<net::ManifestErrorCode>(i);
    if (net::code_name(code) == "unknown") continue;
    std::string example = "-", got = "**missing**";
    if (auto it = examples.find(code); it != examples.end()) {
      example = it->second.size() > 80 ? std::to_string(it->second.size()) + " bytes"
                                       : "`" + shown(it->second) + "`";
      net::ManifestError e;
      if (!net::parse_manifest(it->second, e) && e.code == code) got = "`" + shown(e.message) + "`";
    }
    o << "| " << i << " | `" << net::code_name(code) << "` | " << net::message_text(code) << " | "
      << example << " | " << got << " |\n";
  }
  o << "\n### Stream client (`hanim::net::ClientErrorCode`)\n\n";
  o << "`ClientStats::error_code` (and `cause`, the last connection's, when the client gave up "
       "reconnecting), `StreamClient::start`, `set_representation` and `http_get`; the message "
       "beside the code names the URL and the specifics "
       "(\"Servers and clients that misbehave\" above).\n\n";
  o << "| code | name | text |\n|---|---|---|\n";
  for (int i = 1; i < 256; ++i) {
    const auto code = static_cast<net::ClientErrorCode>(i);
    if (net::code_name(code) == "unknown") continue;
    o << "| " << i << " | `" << net::code_name(code) << "` | " << net::message_text(code) << " |\n";
  }
  o << "\n### VRML97 runtime (`hanim::runtime::RuntimeCode`)\n\n";
  o << "| code | name | text |\n|---|---|---|\n";
  for (int i = 1; i < 256; ++i) {
    const auto code = static_cast<runtime::RuntimeCode>(i);
    if (runtime::code_name(code) == "unknown") continue;
    o << "| " << i << " | `" << runtime::code_name(code) << "` | " << runtime::message_text(code)
      << " |\n";
  }
  o << render_section();
  return o.str();
}

// Every class of the catalogue gets exactly the diagnostic lines the table gives: the whole
// "file:line:col: severity: text: detail" line of each, all of them, in order.
TEST(BadInputCatalogue, EveryClassGetsExactlyItsDiagnosticLines) {
  const std::vector<CatalogueRow> rows = catalogue();
  EXPECT_GE(rows.size(), 20u);
  for (const CatalogueRow& row : rows) {
    EXPECT_TRUE(fs::exists(kData / row.file)) << row.file;
    const std::vector<std::string> got = catalogue_reports(row);
    std::string now;  // the rows as the file gets them now, to review and paste
    for (std::size_t i = 0; i < got.size(); ++i)
      now += (i ? "\t\t\t" : row.what + "\t" + row.reader + "\t" + row.file + "\t") + got[i] + "\n";
    EXPECT_EQ(got, row.lines) << row.what << " (" << row.file << "); the file gets now:\n" << now;
  }
}

TEST(ErrorsDoc, GeneratedSectionIsCurrent) {
  std::ifstream in(kDoc);
  ASSERT_TRUE(in) << kDoc;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string doc = ss.str();
  const std::string begin = "<!-- errors:begin -->\n", end = "<!-- errors:end -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const std::string now = generate();
  EXPECT_EQ(now.find("**missing**"), std::string::npos)
      << "an example file no longer gets its diagnostic:\n"
      << now;
  const std::string current = doc.substr(b + begin.size(), e - b - begin.size());
  if (const char* u = std::getenv("HANIM_UPDATE_DOCS"); u && std::string(u) == "1") {
    doc.replace(b + begin.size(), e - b - begin.size(), now);
    std::ofstream(kDoc) << doc;
    GTEST_SKIP() << "rewrote " << kDoc;
  }
  EXPECT_EQ(current, now) << "docs/ERRORS.md is out of date: run with HANIM_UPDATE_DOCS=1";
}

}  // namespace
}  // namespace hanim
