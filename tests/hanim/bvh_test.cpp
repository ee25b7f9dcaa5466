// BVH reading, writing and clip conversion on small hand-written inputs: each feature, each
// error code (tests/data/bvh/<code>.bvh), the composition order against a hand-computed
// rotation, Euler decomposition in every order including gimbal lock, and mutation fuzzing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "hanim/hanim/bvh.hpp"

namespace hanim {
namespace {

// Two joints with different channel layouts and one End Site each; two frames.
constexpr const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 1 2 3\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Chest\n"
    "\t{\n"
    "\t\tOFFSET 0 10.5 0\n"
    "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 5 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.04\n"
    "10 20 30 1 2 3 4 5 6\n"
    "-1.5 0.25 1e-3 90 -90 180 0 0 0\n";

const Diagnostic* find(const BvhReadResult& r, ErrorCode code) {
  for (const auto& d : r.diagnostics)
    if (d.code == code) return &d;
  return nullptr;
}

std::string all(const BvhReadResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics) s += format(d) + "\n";
  return s;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size())
    s.replace(at, from.size(), to);
  return s;
}

// A BVH text with one joint "J" of the given channels and rows.
std::string one_joint(const std::string& channels, const std::string& motion) {
  return "HIERARCHY\nROOT J\n{\n\tOFFSET 0 0 0\n\tCHANNELS " + channels +
         "\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\n" + motion;
}

Quat axis_quat(int axis, double degrees) {
  const double h = degrees * std::numbers::pi / 360;
  Quat q(static_cast<float>(std::cos(h)), 0, 0, 0);
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = static_cast<float>(std::sin(h));
  return q;
}

void expect_near(Vec3 a, Vec3 b, float tol = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// Equal up to sign, within a few float ulps per component.
void expect_same_rotation(Quat a, Quat b, float tol = 3e-7f) {
  if (glm::dot(a, b) < 0) b = -b;
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
  EXPECT_NEAR(a.w, b.w, tol);
}

TEST(BvhRead, SmallFile) {
  auto r = read_bvh(kSmall, "small.bvh");
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_TRUE(r.diagnostics.empty()) << all(r);
  const auto& s = r.document.skeleton;
  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.joints[0].name, "Hips");
  EXPECT_EQ(s.joints[0].parent, -1);
  EXPECT_EQ(s.joints[0].offset, (Vec3{1, 2, 3}));
  EXPECT_EQ(s.joints[1].name, "Chest");
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_EQ(s.joints[1].offset, (Vec3{0, 10.5f, 0}));
  using C = BvhChannel;
  EXPECT_EQ(s.joints[0].channels, (std::vector<C>{C::Xposition, C::Yposition, C::Zposition,
                                                  C::Zrotation, C::Xrotation, C::Yrotation}));
  EXPECT_EQ(s.joints[1].channels, (std::vector<C>{C::Yrotation, C::Xrotation, C::Zrotation}));
  ASSERT_EQ(s.end_sites.size(), 1u);
  EXPECT_EQ(s.end_sites[0].parent, 1);
  EXPECT_EQ(s.end_sites[0].offset, (Vec3{0, 5, 0}));
  EXPECT_EQ(s.channel_count(), 9u);
  EXPECT_EQ(r.document.frame_count, 2u);
  EXPECT_EQ(r.document.frame_time, 0.04);
  ASSERT_EQ(r.document.values.size(), 18u);
  EXPECT_EQ(r.document.values[0], 10);
  EXPECT_EQ(r.document.values[9], -1.5);
  EXPECT_EQ(r.document.values[11], 1e-3);
  EXPECT_EQ(r.document.values[17], 0);
}

TEST(BvhRead, LineEndingsAndTabsAgree) {
  const std::string lf = kSmall;
  auto a = read_bvh(lf);
  for (std::string text : {replace_all(lf, "\n", "\r\n"), replace_all(lf, "\n", "\r"),
                           replace_all(replace_all(lf, "\t", "  "), " ", " \t "),
                           "\xEF\xBB\xBF" + replace_all(lf, "\n", "\n\n")}) {
    auto b = read_bvh(text);
    ASSERT_TRUE(b.ok) << all(b);
    EXPECT_TRUE(b.diagnostics.empty()) << all(b);
    EXPECT_EQ(a.document, b.document);
  }
  // Lines still count with CR alone: the bad value is on line 20.
  auto cr = read_bvh(replace_all(replace_all(lf, "\n", "\r"), "-1.5", "x"));
  const Diagnostic* d = find(cr, ErrorCode::BvhBadNumber);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 20u);
  EXPECT_EQ(d->column, 1u);
}

TEST(BvhRead, NamesWithSpacesColonsAndCase) {
  const std::string text =
      "hierarchy\nroot mixamorig:Hips\n{\n offset 0 0 0\n channels 3 XROTATION yrotation "
      "Zrotation\n joint   Left \t Upper Arm  \n {\n  OFFSET 1 0 0\n  CHANNELS 1 zRotation\n"
      "  end site\n  {\n   OFFSET 1 0 0\n  }\n }\n JOINT Head{\n OFFSET 0 1 0 }\n}\n"
      "motion\nframes: 1\nframe time: 0.5\n1 2 3 4\n";
  auto r = read_bvh(text);
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_TRUE(r.diagnostics.empty()) << all(r);
  const auto& j = r.document.skeleton.joints;
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0].name, "mixamorig:Hips");
  EXPECT_EQ(j[1].name, "Left Upper Arm");
  EXPECT_EQ(j[2].name, "Head");
  EXPECT_EQ(j[2].parent, 0);
  EXPECT_TRUE(j[2].channels.empty());
  EXPECT_EQ(j[1].channels, std::vector<BvhChannel>{BvhChannel::Zrotation});
  EXPECT_EQ(r.document.frame_time, 0.5);
}

TEST(BvhRead, ChannelCountsZeroToSix) {
  for (const char* ch :
       {"0", "1 Yposition", "2 Zrotation Xposition", "3 Xposition Yposition Zposition",
        "4 Xrotation Zposition Yrotation Zrotation",
        "5 Yrotation Xposition Xrotation Zposition Zrotation",
        "6 Zrotation Yrotation Xrotation Xposition Yposition Zposition"}) {
    const int n = ch[0] - '0';
    // A second joint with one channel, so that even "0" has a frame to read.
    std::string text = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS " + std::string(ch) +
                       "\nJOINT B\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n}\n}\nMOTION\nFrames: "
                       "1\nFrame Time: 0.1\n";
    for (int i = 0; i <= n; ++i) text += std::to_string(i) + " ";
    auto r = read_bvh(text + "\n");
    ASSERT_TRUE(r.ok) << ch << all(r);
    EXPECT_EQ(r.document.skeleton.joints[0].channels.size(), static_cast<std::size_t>(n));
    EXPECT_EQ(r.document.values.back(), n);
  }
}

TEST(BvhRead, NumberForms) {
  auto r = read_bvh(one_joint("3 Xrotation Yrotation Zrotation",
                              "Frames: 1\nFrame Time: .0083333\n+1.5 2.93577e-005 -.25\n"));
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_EQ(r.document.frame_time, .0083333);
  EXPECT_EQ(r.document.values, (std::vector<double>{1.5, 2.93577e-5, -0.25}));
}

TEST(BvhRead, SeveralRoots) {
  auto r = read_bvh(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n"
      "ROOT B\n{\nOFFSET 5 0 0\nCHANNELS 1 Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n"
      "1 2 3 4\n");
  ASSERT_TRUE(r.ok) << all(r);
  ASSERT_EQ(r.document.skeleton.joints.size(), 2u);
  EXPECT_EQ(r.document.skeleton.joints[1].parent, -1);
}

// --- error codes: one file per code in tests/data/bvh ---------------------------------------

struct Expected {
  const char* file;
  ErrorCode code;
  Severity severity;
  std::uint32_t line, column;
  std::size_t frames;  // complete frames in the document afterwards
};

TEST(BvhRead, EachErrorCodeNamesItsLine) {
  const Expected cases[] = {
      {"bvh-syntax.bvh", ErrorCode::BvhSyntax, Severity::Error, 15, 1, 0},
      {"bvh-unknown-channel.bvh", ErrorCode::BvhUnknownChannel, Severity::Error, 5, 33, 0},
      {"bvh-frame-count-mismatch.bvh", ErrorCode::BvhFrameCountMismatch, Severity::Warning, 12, 1,
       2},
      {"bvh-value-count-mismatch.bvh", ErrorCode::BvhValueCountMismatch, Severity::Error, 15, 0, 1},
      {"bvh-bad-number.bvh", ErrorCode::BvhBadNumber, Severity::Error, 15, 3, 1},
      {"bvh-no-frames.bvh", ErrorCode::BvhNoFrames, Severity::Error, 12, 1, 0},
      {"bvh-bad-frame-time.bvh", ErrorCode::BvhBadFrameTime, Severity::Warning, 13, 1, 2},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = std::string(HANIM_TEST_DATA) + "/bvh/" + c.file;
    auto r = read_bvh_file(path);
    ASSERT_EQ(r.diagnostics.size(), 1u) << all(r);
    const Diagnostic& d = r.diagnostics[0];
    EXPECT_EQ(d.code, c.code) << format(d);
    EXPECT_EQ(d.severity, c.severity) << format(d);
    EXPECT_EQ(d.file, path);
    EXPECT_EQ(d.line, c.line) << format(d);
    EXPECT_EQ(d.column, c.column) << format(d);
    EXPECT_EQ(r.ok, c.severity == Severity::Warning);
    EXPECT_EQ(std::string(c.file), std::string(code_name(c.code)) + ".bvh");
    EXPECT_EQ(r.document.frame_count, c.frames);
    EXPECT_EQ(r.document.values.size(), c.frames * r.document.skeleton.channel_count());
    EXPECT_EQ(format(d).rfind(path + ":" + std::to_string(c.line), 0), 0u) << format(d);
  }
  auto t = read_bvh_file(std::string(HANIM_TEST_DATA) + "/bvh/bvh-bad-frame-time.bvh");
  EXPECT_EQ(t.document.frame_time, 1.0 / 30);
}

TEST(BvhRead, HierarchyErrors) {
  struct Case {
    std::string text;
    ErrorCode code;
    std::uint32_t line;
  };
  const std::string tail = "MOTION\nFrames: 1\nFrame Time: 1\n0\n";
  const Case cases[] = {
      {"", ErrorCode::BvhSyntax, 1},
      {"HIERARCHY\n" + tail, ErrorCode::BvhSyntax, 2},
      {"HIERARCHY\nJOINT A\n{\n}\n" + tail, ErrorCode::BvhSyntax, 2},
      {"HIERARCHY\nROOT A\nOFFSET 0 0 0\n}\n" + tail, ErrorCode::BvhSyntax, 3},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0\n}\n" + tail, ErrorCode::BvhSyntax, 5},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 1x 0\n}\n" + tail, ErrorCode::BvhBadNumber, 4},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 7 Xrotation\n}\n" + tail, ErrorCode::BvhSyntax,
       5},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Rotation\n}\n" + tail,
       ErrorCode::BvhUnknownChannel, 5},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nEnd Site\n{\nOFFSET 0 0 0\n"
       "CHANNELS 1 Xrotation\n}\n}\n" +
           tail,
       ErrorCode::BvhSyntax, 9},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nFOO 1\n}\n" + tail,
       ErrorCode::BvhSyntax, 6},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n", ErrorCode::BvhSyntax, 2},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n}\n" + tail,
       ErrorCode::BvhSyntax, 7},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n" + tail, ErrorCode::BvhNoFrames, 7},
      {"HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
       "Frame Time: 1\n1\nhello\n",
       ErrorCode::BvhBadNumber, 11},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    auto r = read_bvh(c.text, "x.bvh");
    EXPECT_FALSE(r.ok);
    ASSERT_FALSE(r.diagnostics.empty());
    const Diagnostic& d = r.diagnostics.back();
    EXPECT_EQ(d.severity, Severity::Error);
    EXPECT_EQ(d.code, c.code) << format(d);
    EXPECT_EQ(d.line, c.line) << format(d);
  }
}

TEST(BvhRead, LenientHierarchyWarnings) {
  // No HIERARCHY keyword, a joint without OFFSET, a nameless joint, a second OFFSET.
  auto r = read_bvh(
      "ROOT A\n{\nCHANNELS 1 Xrotation\nJOINT\n{\nOFFSET 1 1 1\nOFFSET 2 2 2\nCHANNELS 1 "
      "Yrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n1 2\n");
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_EQ(r.diagnostics.size(), 4u) << all(r);
  for (const auto& d : r.diagnostics) EXPECT_EQ(d.severity, Severity::Warning) << format(d);
  EXPECT_EQ(r.document.skeleton.joints[1].name, "joint1");
  EXPECT_EQ(r.document.skeleton.joints[1].offset, (Vec3{2, 2, 2}));
  EXPECT_EQ(r.document.skeleton.joints[0].offset, Vec3{});
}

TEST(BvhRead, DuplicateJointNamesAreMadeUnique) {
  // Nothing in BVH forbids two joints of one name, but the stream, the decoder and eval match
  // joints by name: later uses are renamed (skipping "B#2", which the file uses itself), with
  // a warning at each renamed JOINT, and the values stay with their own joints.
  auto r = read_bvh(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT B\n{\nOFFSET 1 0 0\n"
      "CHANNELS 1 Xrotation\n}\n  JOINT B\n{\nOFFSET -1 0 0\nCHANNELS 1 Yrotation\n}\n"
      "JOINT B#2\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n}\nJOINT A\n{\nOFFSET 0 -1 0\n"
      "CHANNELS 1 Zrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n1 2 3 4 5\n",
      "dup.bvh");
  ASSERT_TRUE(r.ok) << all(r);
  const auto& j = r.document.skeleton.joints;
  ASSERT_EQ(j.size(), 5u);
  EXPECT_EQ(j[0].name, "A");
  EXPECT_EQ(j[1].name, "B");
  EXPECT_EQ(j[2].name, "B#3");
  EXPECT_EQ(j[3].name, "B#2");
  EXPECT_EQ(j[4].name, "A#2");
  ASSERT_EQ(r.diagnostics.size(), 2u) << all(r);
  EXPECT_EQ(format(r.diagnostics[0]),
            "dup.bvh:11:3: warning: joint name used twice: 'B' (renamed 'B#3')");
  EXPECT_EQ(format(r.diagnostics[1]),
            "dup.bvh:21:1: warning: joint name used twice: 'A' (renamed 'A#2')");
  EXPECT_EQ(r.document.values, (std::vector<double>{1, 2, 3, 4, 5}));
  // Written and read again, the names are already unique and nothing changes.
  auto again = read_bvh(write_bvh(r.document));
  ASSERT_TRUE(again.ok) << all(again);
  EXPECT_TRUE(again.diagnostics.empty()) << all(again);
  EXPECT_EQ(again.document, r.document);
}

TEST(BvhRead, Utf16IsReadAsItsText) {
  // Windows tools write UTF-16: with a byte order mark (little-endian here) or without one
  // (big-endian here), the document is the UTF-8 file's, with one warning at 1:1.
  const std::string utf8 = kSmall;
  std::string le = "\xFF\xFE", be;
  for (const char c : utf8) {
    le += c;
    le += '\0';
    be += '\0';
    be += c;
  }
  const auto want = read_bvh(utf8);
  ASSERT_TRUE(want.ok) << all(want);
  for (const auto& [text, order] : {std::pair{le, "little"}, {be, "big"}}) {
    auto r = read_bvh(text, "u16.bvh");
    ASSERT_TRUE(r.ok) << all(r);
    EXPECT_EQ(r.document, want.document);
    ASSERT_EQ(r.diagnostics.size(), 1u) << all(r);
    EXPECT_EQ(format(r.diagnostics[0]),
              std::string("u16.bvh:1:1: warning: invalid BVH: the file is "
                          "UTF-16 (") +
                  order + "-endian); read as the same text in UTF-8");
  }
}

TEST(BvhRead, ControlBytesInMessagesAreEscaped) {
  // A binary byte in a keyword is shown as \xNN: a diagnostic stays one printable line.
  auto r = read_bvh(std::string("HIERARCHY\nROOT A\n{\nOFF\x01\x7fSET 0 0 0\n}\n"), "b.bvh");
  ASSERT_FALSE(r.ok);
  ASSERT_FALSE(r.diagnostics.empty());
  EXPECT_EQ(format(r.diagnostics[0]),
            "b.bvh:4:1: error: invalid BVH: unexpected 'OFF\\x01\\x7fSET'");
}

// --- the data section policy ------------------------------------------------------------------

TEST(BvhPolicy, FewerRowsThanFrames) {
  auto r = read_bvh(one_joint("2 Xrotation Yrotation", "Frames: 5\nFrame Time: 1\n1 2\n3 4\n"));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.document.frame_count, 2u);
  const Diagnostic* d = find(r, ErrorCode::BvhFrameCountMismatch);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::Warning);
  EXPECT_EQ(d->line, 12u);
  EXPECT_NE(d->message.find("lines 14-15"), std::string::npos) << d->message;
}

TEST(BvhPolicy, MoreRowsThanFrames) {
  auto r = read_bvh(one_joint("2 Xrotation Yrotation", "Frames: 1\nFrame Time: 1\n1 2\n3 4\n"));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.document.frame_count, 1u);
  EXPECT_EQ(r.document.values, (std::vector<double>{1, 2}));
  EXPECT_NE(find(r, ErrorCode::BvhFrameCountMismatch), nullptr);
}

TEST(BvhPolicy, TruncatedLastRowIsDropped) {
  auto r = read_bvh(
      one_joint("3 Xrotation Yrotation Zrotation", "Frames: 3\nFrame Time: 1\n1 2 3\n4 5 6\n7"));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.document.frame_count, 2u);
  const Diagnostic* d = find(r, ErrorCode::BvhValueCountMismatch);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::Warning);
  EXPECT_EQ(d->line, 16u);
  // The header said 3: the mismatch is reported as well.
  EXPECT_NE(find(r, ErrorCode::BvhFrameCountMismatch), nullptr);
}

TEST(BvhPolicy, WrappedRowsAreAStream) {
  auto r = read_bvh(
      one_joint("3 Xrotation Yrotation Zrotation", "Frames: 2\nFrame Time: 1\n1 2\n3 4\n5 6\n"));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.document.frame_count, 2u);
  EXPECT_EQ(r.document.values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  const Diagnostic* d = find(r, ErrorCode::BvhValueCountMismatch);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::Warning);
  EXPECT_EQ(d->line, 14u);
  EXPECT_EQ(r.diagnostics.size(), 1u);
}

TEST(BvhPolicy, LongRowInTheMiddleIsAnError) {
  auto r = read_bvh(
      one_joint("2 Xrotation Yrotation", "Frames: 3\nFrame Time: 1\n1 2\n3 4 5\n6 7\n8 9\n"));
  EXPECT_FALSE(r.ok);
  const Diagnostic* d = find(r, ErrorCode::BvhValueCountMismatch);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::Error);
  EXPECT_EQ(d->line, 15u);
  EXPECT_EQ(r.document.frame_count, 1u);  // what came before is kept for salvage
}

TEST(BvhPolicy, MissingHeaderLines) {
  auto r = read_bvh(one_joint("1 Xrotation", "\n1\n2\n"));
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_EQ(r.document.frame_count, 2u);
  EXPECT_EQ(r.document.frame_time, 1.0 / 30);
  EXPECT_NE(find(r, ErrorCode::BvhBadFrameTime), nullptr);
  EXPECT_NE(find(r, ErrorCode::BvhFrameCountMismatch), nullptr);
  for (const char* t : {"-1", "nan", "inf", "abc", ""}) {
    auto b =
        read_bvh(one_joint("1 Xrotation", std::string("Frames: 1\nFrame Time: ") + t + "\n1\n"));
    ASSERT_TRUE(b.ok) << t;
    EXPECT_EQ(b.document.frame_time, 1.0 / 30) << t;
    ASSERT_EQ(b.diagnostics.size(), 1u) << t;
    EXPECT_EQ(b.diagnostics[0].code, ErrorCode::BvhBadFrameTime) << t;
  }
}

TEST(BvhPolicy, HeaderLinesInEitherOrder) {
  auto r = read_bvh(one_joint("1 Xrotation", "Frame Time: 0.25\n\nFrames: 2\n1\n2\n"));
  ASSERT_TRUE(r.ok) << all(r);
  EXPECT_TRUE(r.diagnostics.empty()) << all(r);
  EXPECT_EQ(r.document.frame_count, 2u);
  EXPECT_EQ(r.document.frame_time, 0.25);
}

TEST(BvhPolicy, NonFiniteValuesAreRejected) {
  for (const char* v : {"nan", "inf", "-inf", "1e999", "0x10", "1,5", "--1", "+"}) {
    auto r =
        read_bvh(one_joint("1 Xrotation", std::string("Frames: 2\nFrame Time: 1\n1\n") + v + "\n"));
    EXPECT_FALSE(r.ok) << v;
    const Diagnostic* d = find(r, ErrorCode::BvhBadNumber);
    ASSERT_NE(d, nullptr) << v;
    EXPECT_EQ(d->line, 15u);
    EXPECT_EQ(r.document.frame_count, 1u);
  }
}

TEST(BvhPolicy, InputEndingInsideANumber) {
  for (const char* tail : {"3 -", "3 1e", "3 -.", "3 4 +"}) {
    auto r = read_bvh(
        one_joint("2 Xrotation Yrotation", std::string("Frames: 2\nFrame Time: 1\n1 2\n") + tail));
    EXPECT_TRUE(r.ok) << tail << all(r);
    EXPECT_EQ(r.document.frame_count, 1u) << tail;
    const Diagnostic* d = find(r, ErrorCode::BvhBadNumber);
    ASSERT_NE(d, nullptr) << tail;
    EXPECT_EQ(d->severity, Severity::Warning);
    EXPECT_EQ(d->line, 15u);
    EXPECT_NE(find(r, ErrorCode::BvhFrameCountMismatch), nullptr) << tail;
  }
  // Not at the end: an error.
  EXPECT_FALSE(read_bvh(one_joint("1 Xrotation", "Frames: 2\nFrame Time: 1\n1\n- \n")).ok);
}

TEST(BvhRead, MissingFile) {
  auto r = read_bvh_file(std::string(HANIM_TEST_DATA) + "/bvh/no-such-file.bvh");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::Error);
  EXPECT_NE(r.diagnostics[0].file.find("no-such-file.bvh"), std::string::npos);
  EXPECT_FALSE(read_bvh_file(HANIM_TEST_DATA).ok);  // a directory
}

// --- writing ----------------------------------------------------------------------------------

TEST(BvhWrite, StandardLayout) {
  auto r = read_bvh(kSmall);
  ASSERT_TRUE(r.ok);
  const std::string expected =
      "HIERARCHY\n"
      "ROOT Hips\n"
      "{\n"
      "\tOFFSET 1 2 3\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT Chest\n"
      "\t{\n"
      "\t\tOFFSET 0 10.5 0\n"
      "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
      "\t\tEnd Site\n"
      "\t\t{\n"
      "\t\t\tOFFSET 0 5 0\n"
      "\t\t}\n"
      "\t}\n"
      "}\n"
      "MOTION\n"
      "Frames: 2\n"
      "Frame Time: 0.04\n"
      "10 20 30 1 2 3 4 5 6\n"
      "-1.5 0.25 0.001 90 -90 180 0 0 0\n";
  EXPECT_EQ(write_bvh(r.document), expected);
}

TEST(BvhWrite, RoundTripIsExact) {
  std::mt19937_64 rng(7);
  BvhDocument doc;
  auto& s = doc.skeleton;
  // Two trees; End Sites before, between and after child joints.
  s.joints = {{"Root A", -1, {0.1f, -0.2f, 1e-7f}, {BvhChannel::Xposition, BvhChannel::Zrotation}},
              {"a:1", 0, {1, 2, 3}, {BvhChannel::Yrotation}},
              {"a2", 1, {}, {}},
              {"a3", 0, {3.4028235e38f, 0, -0.f}, {BvhChannel::Xrotation, BvhChannel::Yposition}},
              {"B", -1, {9, 9, 9}, {BvhChannel::Zposition}}};
  s.end_sites = {{0, {1, 0, 0}}, {2, {0, 1, 0}}, {0, {0, 0, 1}}, {3, {}}, {4, {2, 2, 2}}};
  doc.frame_time = 1.0 / 120;
  doc.frame_count = 50;
  std::uniform_real_distribution<double> u(-1000, 1000);
  for (std::size_t i = 0; i < doc.frame_count * s.channel_count(); ++i) {
    double v = u(rng);
    if (i % 7 == 0) v = std::ldexp(v, -300);
    if (i % 11 == 0) v = std::nextafter(v, 1e9);
    doc.values.push_back(v);
  }
  const std::string text = write_bvh(doc);
  auto r = read_bvh(text);
  ASSERT_TRUE(r.ok) << all(r) << text;
  EXPECT_TRUE(r.diagnostics.empty()) << all(r);
  EXPECT_EQ(r.document, doc) << text;
  EXPECT_EQ(write_bvh(r.document), text);
}

TEST(BvhWrite, DeepNestingNeitherRecursesNorGrowsQuadratically) {
  constexpr int kDepth = 200000;
  std::string text = "HIERARCHY\n";
  for (int i = 0; i < kDepth; ++i) text += (i ? "JOINT j\n{\nOFFSET 0 1 0\n" : "ROOT j\n{\n");
  text += "CHANNELS 1 Xrotation\n";
  text += std::string(kDepth, '}');
  text += "\nMOTION\nFrames: 1\nFrame Time: 1\n5\n";
  auto r = read_bvh(text);
  ASSERT_TRUE(r.ok) << all(r).substr(0, 2000);
  EXPECT_EQ(r.document.skeleton.joints.size(), static_cast<std::size_t>(kDepth));
  const std::string out = write_bvh(r.document);
  EXPECT_LT(out.size(), text.size() * 40);
  auto back = read_bvh(out);
  EXPECT_TRUE(back.document == r.document);
  Clip clip = bvh_to_clip(r.document);
  EXPECT_EQ(clip.joint_count(), static_cast<std::size_t>(kDepth));
}

// --- clips ------------------------------------------------------------------------------------

TEST(BvhClip, CompositionOrderIsAsListed) {
  // Zrotation 90 then Xrotation 90: R = Rz(90) Rx(90), so x stays x under Rx, then turns to y;
  // y goes to z under Rx and stays there. The other order would give (0, 0, 1) and (-1, 0, 0).
  auto r = read_bvh(one_joint("2 Zrotation Xrotation", "Frames: 1\nFrame Time: 1\n90 90\n"));
  ASSERT_TRUE(r.ok) << all(r);
  Clip c = bvh_to_clip(r.document);
  ASSERT_EQ(c.rotations.size(), 1u);
  expect_near(rotate(c.rotations[0], {1, 0, 0}), {0, 1, 0});
  expect_near(rotate(c.rotations[0], {0, 1, 0}), {0, 0, 1});
  // Three channels: Yrotation 90, Xrotation -90, Zrotation 180, checked against the product.
  auto r3 = read_bvh(
      one_joint("3 Yrotation Xrotation Zrotation", "Frames: 1\nFrame Time: 1\n90 -90 180\n"));
  ASSERT_TRUE(r3.ok);
  Clip c3 = bvh_to_clip(r3.document);
  expect_same_rotation(c3.rotations[0], axis_quat(1, 90) * axis_quat(0, -90) * axis_quat(2, 180));
  // Rz(180) x = -x; Rx(-90) (-x) = -x; Ry(90) (-x) = +z.
  expect_near(rotate(c3.rotations[0], {1, 0, 0}), {0, 0, 1});
}

TEST(BvhClip, Fields) {
  auto r = read_bvh(kSmall);
  ASSERT_TRUE(r.ok);
  Clip c = bvh_to_clip(r.document);
  EXPECT_TRUE(c.name.empty());
  EXPECT_EQ(c.joint_names, (std::vector<std::string>{"Hips", "Chest"}));
  EXPECT_EQ(c.joint_parents, (std::vector<int>{-1, 0}));
  EXPECT_DOUBLE_EQ(c.frame_rate, 25);
  EXPECT_EQ(c.frame_count, 2u);
  ASSERT_EQ(c.root_translation.size(), 2u);
  EXPECT_EQ(c.root_translation[0], (Vec3{10, 20, 30}));
  EXPECT_EQ(c.root_translation[1], (Vec3{-1.5f, 0.25f, 1e-3f}));
  EXPECT_TRUE(c.translations.empty());  // only the root translates
  ASSERT_EQ(c.rotations.size(), 4u);
  expect_same_rotation(c.rotations[0], axis_quat(2, 1) * axis_quat(0, 2) * axis_quat(1, 3));
  expect_same_rotation(c.rotations[1], axis_quat(1, 4) * axis_quat(0, 5) * axis_quat(2, 6));
  expect_same_rotation(c.rotations[2], axis_quat(2, 90) * axis_quat(0, -90) * axis_quat(1, 180));
  expect_same_rotation(c.rotations[3], Quat{});
  EXPECT_EQ(c.find_joint("Chest"), 1);
  EXPECT_EQ(c.find_joint("Hips"), 0);
  EXPECT_EQ(c.find_joint("chest"), -1);
}

TEST(BvhClip, PositionChannelsReplaceOffsetComponents) {
  auto r = read_bvh(
      "HIERARCHY\nROOT A\n{\nOFFSET 1 2 3\nCHANNELS 2 Zposition Xposition\nJOINT B\n{\nOFFSET 4 "
      "5 6\nCHANNELS 2 Yposition Xrotation\n}\nJOINT C\n{\nOFFSET 7 8 9\nCHANNELS 1 Zrotation\n"
      "}\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n30 10 50 0 0\n");
  ASSERT_TRUE(r.ok) << all(r);
  Clip c = bvh_to_clip(r.document);
  EXPECT_DOUBLE_EQ(c.frame_rate, 2);
  EXPECT_EQ(c.root_translation[0], (Vec3{10, 2, 30}));
  ASSERT_EQ(c.translations.size(), 3u);  // B has a position channel: every joint is filled
  EXPECT_EQ(c.translations[0], (Vec3{10, 2, 30}));
  EXPECT_EQ(c.translations[1], (Vec3{4, 50, 6}));
  EXPECT_EQ(c.translations[2], (Vec3{7, 8, 9}));
}

struct Order {
  BvhChannel a, b, c;
};

TEST(BvhClip, EulerDecompositionEveryOrder) {
  using C = BvhChannel;
  const C rot[3] = {C::Xrotation, C::Yrotation, C::Zrotation};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-180, 180);
  int orders = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) {
        if (a == b || b == c) continue;
        ++orders;
        BvhSkeleton s;
        // Position channels interleaved: they must not disturb the rotation columns.
        s.joints = {{"J", -1, {}, {rot[a], C::Xposition, rot[b], rot[c]}}};
        BvhDocument doc;
        doc.skeleton = s;
        const double middle_lock = a == c ? 0 : 90;  // where the first and last axes line up
        for (int f = 0; f < 400; ++f) {
          double m = angle(rng);
          if (f % 4 == 1) m = middle_lock + (f % 8 - 4) * 1e-6;
          if (f % 4 == 2) m = -middle_lock;
          if (f % 4 == 3) m = a == c ? 180 : middle_lock;
          doc.values.insert(doc.values.end(), {angle(rng), 1.0 * f, m, angle(rng)});
        }
        doc.frame_count = 400;
        Clip clip = bvh_to_clip(doc);
        BvhDocument back;
        std::vector<Diagnostic> diags;
        ASSERT_TRUE(clip_to_bvh(clip, s, back, diags));
        EXPECT_TRUE(diags.empty());
        Clip again = bvh_to_clip(back);
        for (std::size_t f = 0; f < clip.frame_count; ++f) {
          SCOPED_TRACE("order " + std::to_string(a) + std::to_string(b) + std::to_string(c) +
                       " frame " + std::to_string(f));
          expect_same_rotation(clip.rotations[f], again.rotations[f]);
          EXPECT_EQ(back.values[f * 4 + 1], static_cast<double>(f));
          // Away from lock the angles themselves come back when the middle one is in the
          // range the decomposition returns ([-90, 90], or [0, 180] for a proper Euler order).
          const double mid = doc.values[f * 4 + 2];
          if (f % 4 == 0 && (a != c ? std::fabs(mid) < 89 : mid > 1 && mid < 179)) {
            for (int k : {0, 2, 3}) {
              const double d = std::remainder(back.values[f * 4 + k] - doc.values[f * 4 + k], 360);
              EXPECT_NEAR(d, 0, 1e-3) << k;
            }
          }
        }
      }
  EXPECT_EQ(orders, 12);
}

TEST(BvhClip, FewerRotationChannels) {
  using C = BvhChannel;
  BvhSkeleton s;
  s.joints = {{"One", -1, {}, {C::Yrotation}},
              {"Two", 0, {}, {C::Zrotation, C::Xrotation}},
              {"Repeat", 1, {}, {C::Xrotation, C::Xrotation, C::Yrotation}},
              {"None", 2, {}, {C::Xposition}}};
  BvhDocument doc;
  doc.skeleton = s;
  doc.frame_count = 1;
  doc.values = {-170, 33, -120, 10, 20, 30, 7};
  Clip clip = bvh_to_clip(doc);
  BvhDocument back;
  std::vector<Diagnostic> diags;
  ASSERT_TRUE(clip_to_bvh(clip, s, back, diags));
  Clip again = bvh_to_clip(back);
  for (int j = 0; j < 4; ++j) expect_same_rotation(clip.rotations[j], again.rotations[j]);
  EXPECT_NEAR(back.values[0], -170, 1e-4);
  EXPECT_NEAR(back.values[1], 33, 1e-4);
  EXPECT_NEAR(back.values[2], -120, 1e-4);
  EXPECT_NEAR(back.values[3] + back.values[4], 30, 1e-4);  // two X channels in a row add up
  EXPECT_NEAR(back.values[5], 30, 1e-4);
  EXPECT_EQ(back.values[6], 7);
}

TEST(BvhClip, MismatchIsRefused) {
  auto r = read_bvh(kSmall);
  ASSERT_TRUE(r.ok);
  Clip c = bvh_to_clip(r.document);
  BvhDocument out;
  std::vector<Diagnostic> diags;
  Clip renamed = c;
  renamed.joint_names[1] = "Spine";
  EXPECT_FALSE(clip_to_bvh(renamed, r.document.skeleton, out, diags));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags[0].code, ErrorCode::ClipMismatch);
  EXPECT_NE(diags[0].message.find("Spine"), std::string::npos);
  Clip fewer = c;
  fewer.joint_names.pop_back();
  fewer.joint_parents.pop_back();
  EXPECT_FALSE(clip_to_bvh(fewer, r.document.skeleton, out, diags));
  EXPECT_EQ(diags.size(), 2u);
  Clip short_arrays = c;
  short_arrays.rotations.pop_back();
  EXPECT_FALSE(clip_to_bvh(short_arrays, r.document.skeleton, out, diags));
  EXPECT_EQ(diags.size(), 3u);
  EXPECT_TRUE(has_errors(diags));
  EXPECT_TRUE(clip_to_bvh(c, r.document.skeleton, out, diags));
  EXPECT_EQ(diags.size(), 3u);
  EXPECT_EQ(out.frame_count, 2u);
  EXPECT_NEAR(out.frame_time, 0.04, 1e-15);
}

// --- fuzzing ----------------------------------------------------------------------------------

// What every result must satisfy, whatever the input.
void check_invariants(const BvhReadResult& r, std::size_t lines) {
  const auto& doc = r.document;
  const std::size_t nch = doc.skeleton.channel_count();
  EXPECT_EQ(doc.values.size(), doc.frame_count * nch);
  for (std::size_t j = 0; j < doc.skeleton.joints.size(); ++j)
    EXPECT_LT(doc.skeleton.joints[j].parent, static_cast<int>(j));
  for (const auto& e : doc.skeleton.end_sites) {
    EXPECT_GE(e.parent, 0);
    EXPECT_LT(e.parent, static_cast<int>(doc.skeleton.joints.size()));
  }
  for (const auto& d : r.diagnostics) EXPECT_LE(d.line, lines + 1) << format(d);
  EXPECT_EQ(r.ok, !has_errors(r.diagnostics));
  if (!r.ok) return;
  EXPECT_GT(doc.frame_count, 0u);
  EXPECT_TRUE(doc.frame_time > 0 && std::isfinite(doc.frame_time));
  // Whatever was accepted writes back to the same document and converts to a clip.
  auto again = read_bvh(write_bvh(doc));
  EXPECT_TRUE(again.ok);
  EXPECT_TRUE(again.document == doc);
  Clip clip = bvh_to_clip(doc);
  BvhDocument back;
  std::vector<Diagnostic> diags;
  EXPECT_TRUE(clip_to_bvh(clip, doc.skeleton, back, diags));
}

TEST(BvhFuzz, TruncatedAtEveryOffset) {
  const std::string full = kSmall;
  const std::size_t last_value = full.rfind(' ') + 1;
  for (std::size_t n = 0; n < full.size(); ++n) {
    SCOPED_TRACE(n);
    auto r = read_bvh(std::string_view(full).substr(0, n));
    check_invariants(r, 20);
    if (n < last_value) {
      EXPECT_FALSE(r.diagnostics.empty()) << full.substr(0, n);
    }
  }
}

TEST(BvhFuzz, RandomMutations) {
  const std::string base = std::string(kSmall) + "7 8 9 10 11 12 13 14 15\n";
  const char specials[] = {'{', '}', '\n', '\r', '\t', ' ', '\0', '-', '+', '.', 'e', '9', ':'};
  std::mt19937 rng(1234);
  int failures = 0, accepted = 0;
  for (int i = 0; i < 20000 && failures == 0; ++i) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0:
          text[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          text[at] = specials[rng() % sizeof specials];
          break;
        case 2:
          text.erase(at, 1 + rng() % 8);
          break;
        default:
          text.insert(at, 1, specials[rng() % sizeof specials]);
          break;
      }
      if (text.empty()) text = "x";
    }
    auto r = read_bvh(text);
    accepted += r.ok;
    check_invariants(r, static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n') +
                                                 std::count(text.begin(), text.end(), '\r')));
    if (::testing::Test::HasFailure()) {
      ++failures;
      ADD_FAILURE() << "input:\n" << text;
    }
  }
  // Enough mutants are accepted for the write-back and clip checks to mean something.
  EXPECT_GT(accepted, 500);
  EXPECT_LT(accepted, 19000);
}

// --- diagnostics ------------------------------------------------------------------------------

TEST(HanimDiagnostics, NamesTextsAndFormat) {
  std::vector<std::string> names;
  for (int v = 0; v < 100; ++v) {
    const auto code = static_cast<ErrorCode>(v);
    if (code_name(code) == "unknown") continue;
    EXPECT_NE(message_text(code), "unknown diagnostic");
    names.emplace_back(code_name(code));
  }
  EXPECT_EQ(names.size(), 34u);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
  EXPECT_EQ(code_name(ErrorCode::DuplicateJointName), "duplicate-joint-name");
  EXPECT_EQ(code_name(ErrorCode::BvhFrameCountMismatch), "bvh-frame-count-mismatch");

  Diagnostic d{Severity::Warning, ErrorCode::BvhSyntax, "a.bvh", 3, 7, "invalid BVH: x"};
  EXPECT_EQ(format(d), "a.bvh:3:7: warning: invalid BVH: x");
  d.column = 0;
  EXPECT_EQ(format(d), "a.bvh:3: warning: invalid BVH: x");
  d.line = 0;
  d.severity = Severity::Error;
  EXPECT_EQ(format(d), "a.bvh: error: invalid BVH: x");
  d.file.clear();
  EXPECT_EQ(format(d), "error: invalid BVH: x");
  EXPECT_TRUE(has_errors({d}));
  d.severity = Severity::Warning;
  EXPECT_FALSE(has_errors({d}));
  EXPECT_FALSE(has_errors({}));
}

}  // namespace
}  // namespace hanim
