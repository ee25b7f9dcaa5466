// `hanim encode`, `hanim decode`, `hanim inspect`: motion to stream files (.hms) and back.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/codec/decoder.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/keyed.hpp"
#include "json.hpp"

namespace hanim::cli {

namespace {
constexpr const char* kEncodeUsage =
    "usage: hanim encode IN.bvh|IN.wrl -o OUT.hms [--mode MODE] [--fps F] [--block-seconds S]\n"
    "                    [--tolerance-mm X] [--tolerance-deg X] [--rate B] "
    "[--no-joint-translations]\n"
    "                    [--clip NAME] [--json]\n"
    "\n"
    "Encodes motion (a BVH file, or a VRML world's interpolator animation) as a stream of\n"
    "packets: one channel definition, then one data packet per block.\n"
    "\n"
    "  --mode MODE        raw | paper30 | paper15 | paper6 | paper30q | paper15q | paper6q | "
    "keyed\n"
    "                     (default paper30): the 1998 method with 30, 15 or 6 frames per block;\n"
    "                     'q' splines quaternions instead of axis/angle at the same bytes; keyed:\n"
    "                     per-channel keys and steps, bit-packed (the default with the options\n"
    "                     below)\n"
    "  --tolerance-mm X   keyed, error-bounded: no joint or End Site more than X mm off in any\n"
    "                     frame (the figure scaled to 1.75 m, after forward kinematics)\n"
    "  --tolerance-deg X  keyed: no joint rotation more than X degrees off (alone: the bound;\n"
    "                     with --tolerance-mm or --rate: a cap)\n"
    "  --rate B           keyed, rate-controlled: at most B data bytes per second on the wire\n"
    "                     (packet headers included; the definition packet is reported apart),\n"
    "                     the lowest position error that fits, block by block\n"
    "  --no-joint-translations  keyed: do not stream moving non-root joint translations\n"
    "  --fps F            frame rate of the stream; the motion is resampled to it (default: the\n"
    "                     mode's frames per block over --block-seconds, i.e. 30 for paper30)\n"
    "  --block-seconds S  block duration (default 1)\n"
    "  --clip NAME        VRML: the TimeSensor to take\n"
    "  --json             print the summary as JSON (frames, blocks, payload_bytes,\n"
    "                     packet_bytes, payload_bytes_per_s, data_bytes_per_s, bytes_per_s,\n"
    "                     clip_data_bytes_per_s: data bytes per second of motion, padding paid;\n"
    "                     encode_cpu_s: CPU seconds of the encoding alone;\n"
    "                     keyed: max_error_mm, missed_blocks)\n"
    "\n"
    "exit status: 0 written, 1 the input did not load or encode, 2 bad usage\n";

constexpr const char* kDecodeUsage =
    "usage: hanim decode IN.hms (-o OUT.bvh --skeleton SOURCE.bvh|SOURCE.wrl | --json)\n"
    "\n"
    "Decodes a stream. A stream carries joint names and rotations, not bone lengths, so BVH\n"
    "output takes the skeleton from the source file (the BVH, or the world whose humanoid the\n"
    "motion came from); the frame rate is the stream's. --json prints the frames instead: an\n"
    "object with joints, frame_rate and frames (root position, then axis-angle per joint).\n"
    "Damaged packets are reported and skipped.\n"
    "\n"
    "exit status: 0 decoded (damaged packets allowed), 1 nothing decodable, 2 bad usage\n";

constexpr const char* kInspectUsage =
    "usage: hanim inspect IN.hms [--json]\n"
    "\n"
    "Lists every packet: type, timestamp (s), size, the payload Table 1 counts, and the\n"
    "channel table of each definition. Damaged packets are flagged with their error code.\n"
    "With --json: {\"packets\": [{type, timestamp, bytes, payload_bytes, ...}], \"errors\": "
    "[...]}\n"
    "\n"
    "exit status: 0 read (damaged packets allowed), 1 unreadable, 2 bad usage\n";

bool read_bytes(const std::string& path, std::vector<std::uint8_t>& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), {});
  return true;
}

void report(const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
}

std::string error_text(const codec::StreamError& e) {
  return std::string(codec::code_name(e.code)) + " at byte " + std::to_string(e.offset) +
         (e.length ? " (" + std::to_string(e.length) + " bytes dropped)" : std::string()) + ": " +
         std::string(codec::message_text(e.code));
}
}  // namespace

int encode_command(int argc, char** argv) {
  std::string in, out, mode_name = "paper30";
  MotionOptions options;
  double fps = 0, block_seconds = 1;
  bool json = false, mode_given = false;
  stream::KeyedTargets targets;
  bool keyed_options = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kEncodeUsage, stdout);
      return 0;
    }
    if (a == "--json") {
      json = true;
      continue;
    }
    if (a == "--no-joint-translations") {
      targets.joint_translations = false;
      continue;
    }
    if (a == "--tolerance-mm" || a == "--tolerance-deg" || a == "--rate") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim encode: %s needs a value\n", argv[i]);
        return 2;
      }
      char* end = nullptr;
      const double d = std::strtod(argv[++i], &end);
      if (*end || !(d > 0) || !std::isfinite(d)) {
        std::fprintf(stderr, "hanim encode: %s needs a positive number\n", argv[i - 1]);
        return 2;
      }
      (a == "--tolerance-mm" ? targets.tolerance_mm
       : a == "--rate"       ? targets.rate_bytes_per_s
                             : targets.tolerance_deg) = d;
      keyed_options = true;
      continue;
    }
    if (a == "-o" || a == "--mode" || a == "--fps" || a == "--block-seconds" || a == "--clip") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim encode: %s needs a value\n", argv[i]);
        return 2;
      }
      const char* v = argv[++i];
      if (a == "-o") out = v;
      if (a == "--mode") mode_name = v, mode_given = true;
      if (a == "--clip") options.clip = v;
      if (a == "--fps" || a == "--block-seconds") {
        char* end = nullptr;
        double d = std::strtod(v, &end);
        if (*end || !(d > 0) || d > 1000) {
          std::fprintf(stderr, "hanim encode: %s needs a number in (0, 1000]\n", argv[i - 1]);
          return 2;
        }
        (a == "--fps" ? fps : block_seconds) = d;
      }
      continue;
    }
    if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim encode: unknown option '%s'\n\n%s", argv[i], kEncodeUsage);
      return 2;
    }
    if (!in.empty()) {
      std::fprintf(stderr, "hanim encode: one input file only\n");
      return 2;
    }
    in = argv[i];
  }
  if (keyed_options && !mode_given) mode_name = "keyed";
  auto mode = codec::mode_from_name(mode_name);
  if (mode && keyed_options && mode->method != codec::Method::Keyed) {
    std::fprintf(stderr,
                 "hanim encode: --tolerance-mm, --tolerance-deg and --rate need --mode keyed\n");
    return 2;
  }
  if (in.empty() || out.empty() || !mode) {
    if (!mode) std::fprintf(stderr, "hanim encode: unknown mode '%s'\n", mode_name.c_str());
    std::fputs(kEncodeUsage, stderr);
    return 2;
  }
  if (fps == 0) fps = mode->frames_per_block / block_seconds;
  const long frames_per_block = std::lround(fps * block_seconds);
  if (frames_per_block < 1 || frames_per_block > long(codec::kMaxFramesPerBlock)) {
    std::fprintf(stderr, "hanim encode: --fps x --block-seconds must give 1..%zu frames\n",
                 codec::kMaxFramesPerBlock);
    return 2;
  }
  mode->frames_per_block = static_cast<std::uint16_t>(frames_per_block);
  options.frame_rate = fps;

  MotionFile m = load_motion(in, options);
  report(m.diagnostics);
  if (!m.ok) return 1;
  Clip clip = resample(m.clip, fps);
  const bool progress = !json && isatty(2) && clip.frame_count > 20000;
  if (progress) std::fprintf(stderr, "encoding %zu frames...\n", clip.frame_count);
  const bool keyed = mode->method == codec::Method::Keyed;
  const std::clock_t encode_start = std::clock();
  auto enc = keyed ? stream::encode_clip_keyed(clip, m.skeleton, *mode, targets)
                   : stream::encode_clip(clip, *mode);
  // CPU time of the encoding alone (loading and resampling excluded; one thread).
  const double encode_cpu_s = double(std::clock() - encode_start) / CLOCKS_PER_SEC;
  if (!enc) {
    std::fprintf(stderr, "hanim encode: %s\n",
                 std::string(codec::message_text(enc.error())).c_str());
    return 1;
  }
  std::ofstream f(out, std::ios::binary);
  f.write(reinterpret_cast<const char*>(enc->bytes.data()), std::streamsize(enc->bytes.size()));
  if (!f) {
    std::fprintf(stderr, "hanim encode: cannot write %s\n", out.c_str());
    return 1;
  }
  const double seconds = double(enc->blocks) * block_seconds;
  const double payload_rate = seconds > 0 ? enc->data_sizes.payload_bytes / seconds : 0;
  const double wire_rate = seconds > 0 ? (enc->bytes.size()) / seconds : 0;
  const double data_rate = seconds > 0 ? enc->data_sizes.packet_bytes / seconds : 0;
  // Per second of motion: a short clip (or the last block) padded to a long block pays for
  // frames it does not have, which the per-block figures above hide.
  const double clip_seconds = fps > 0 ? double(clip.frame_count) / fps : 0;
  const double clip_data_rate = clip_seconds > 0 ? enc->data_sizes.packet_bytes / clip_seconds : 0;
  if (json) {
    JsonWriter w;
    w.begin_object().key("input").value(in).key("output").value(out).key("mode").value(mode_name);
    w.key("frames").value(std::uint64_t(clip.frame_count)).key("frame_rate").value(fps);
    w.key("joints").value(std::uint64_t(clip.joint_count()));
    w.key("blocks").value(std::uint64_t(enc->blocks));
    w.key("payload_bytes").value(std::uint64_t(enc->data_sizes.payload_bytes));
    w.key("packet_bytes").value(std::uint64_t(enc->bytes.size()));
    w.key("definition_bytes").value(std::uint64_t(enc->definition_sizes.packet_bytes));
    w.key("payload_bytes_per_s").value(payload_rate).key("bytes_per_s").value(wire_rate);
    w.key("data_bytes_per_s").value(data_rate);
    w.key("clip_data_bytes_per_s").value(clip_data_rate);
    w.key("encode_cpu_s").value(encode_cpu_s);
    if (keyed) {
      w.key("max_error_mm").value(enc->max_error_mm);
      w.key("missed_blocks").value(std::uint64_t(enc->missed_blocks));
    }
    w.end_object();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("%s -> %s: %s, %zu joints, %zu frames at %g fps, %zu blocks of %g s\n", in.c_str(),
                out.c_str(), mode_name.c_str(), clip.joint_count(), clip.frame_count, fps,
                enc->blocks, block_seconds);
    std::printf(
        "  payload %.1f B/s (Table 1 count); on the wire %.1f B/s with headers "
        "(%zu B data headers, %zu B definition)\n",
        payload_rate, wire_rate, enc->data_sizes.header_bytes, enc->definition_sizes.packet_bytes);
    if (keyed)
      std::printf(
          "  data packets %.1f B/s; largest position error %.3f mm%s\n", data_rate,
          enc->max_error_mm,
          enc->missed_blocks
              ? (", " + std::to_string(enc->missed_blocks) + " blocks missed the target").c_str()
              : "");
  }
  return 0;
}

int decode_command(int argc, char** argv) {
  std::string in, out, skeleton_path;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kDecodeUsage, stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "-o" || a == "--skeleton") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim decode: %s needs a value\n", argv[i]);
        return 2;
      }
      (a == "-o" ? out : skeleton_path) = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim decode: unknown option '%s'\n\n%s", argv[i], kDecodeUsage);
      return 2;
    } else if (in.empty()) {
      in = argv[i];
    } else {
      std::fprintf(stderr, "hanim decode: one input file only\n");
      return 2;
    }
  }
  if (in.empty() || (!json && (out.empty() || skeleton_path.empty()))) {
    std::fputs(kDecodeUsage, stderr);
    return 2;
  }
  std::vector<std::uint8_t> bytes;
  if (!read_bytes(in, bytes)) {
    std::fprintf(stderr, "%s: error: cannot read file\n", in.c_str());
    return 1;
  }
  stream::DecodedStream d = stream::decode_stream(bytes);
  for (const codec::StreamError& e : d.errors)
    std::fprintf(stderr, "%s: %s: %s\n", in.c_str(),
                 codec::severity(e.code) == codec::Severity::Error ? "error" : "warning",
                 error_text(e).c_str());
  if (d.blocks == 0) {
    std::fprintf(stderr, "%s: error: no decodable block\n", in.c_str());
    return 1;
  }
  const Clip& c = d.clip;
  if (json) {
    JsonWriter w;
    w.begin_object().key("joints").begin_array();
    for (const std::string& n : c.joint_names) w.value(n);
    w.end_array().key("frame_rate").value(c.frame_rate).key("frames").begin_array();
    std::vector<float> v(3 + 4 * c.joint_count());
    for (std::size_t f = 0; f < c.frame_count; ++f) {
      stream::clip_frame_values(c, f, v);
      w.begin_array();
      for (float x : v) w.value(double(x));
      w.end_array();
    }
    w.end_array().end_object();
    std::printf("%s\n", w.str().c_str());
    if (out.empty()) return 0;
  }
  MotionFile src = load_motion(skeleton_path);
  if (!src.ok) {
    report(src.diagnostics);
    return 1;
  }
  Clip on;
  if (!stream::clip_on_skeleton(c, src.skeleton, on, d.position_joint, d.translated_joints)) {
    std::fprintf(stderr, "hanim decode: the stream's joints do not match %s\n",
                 skeleton_path.c_str());
    return 1;
  }
  BvhDocument doc;
  std::vector<Diagnostic> ds;
  if (!clip_to_bvh(on, src.skeleton, doc, ds)) {
    report(ds);
    return 1;
  }
  std::ofstream f(out, std::ios::binary);
  f << write_bvh(doc);
  if (!f) {
    std::fprintf(stderr, "hanim decode: cannot write %s\n", out.c_str());
    return 1;
  }
  if (!json)
    std::printf("%s -> %s: %zu joints, %zu frames at %g fps, %zu blocks, %zu damaged packets\n",
                in.c_str(), out.c_str(), c.joint_count(), c.frame_count, c.frame_rate, d.blocks,
                d.errors.size());
  return 0;
}

int inspect_command(int argc, char** argv) {
  std::string in;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kInspectUsage, stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim inspect: unknown option '%s'\n\n%s", argv[i], kInspectUsage);
      return 2;
    } else if (in.empty()) {
      in = argv[i];
    } else {
      std::fprintf(stderr, "hanim inspect: one input file only\n");
      return 2;
    }
  }
  if (in.empty()) {
    std::fputs(kInspectUsage, stderr);
    return 2;
  }
  std::vector<std::uint8_t> bytes;
  if (!read_bytes(in, bytes)) {
    std::fprintf(stderr, "%s: error: cannot read file\n", in.c_str());
    return 1;
  }
  codec::Decoder dec;
  dec.push(bytes);
  dec.finish();
  JsonWriter w;
  w.begin_object().key("file").value(in).key("packets").begin_array();
  std::vector<std::string> errors;
  std::size_t packets = 0;
  for (codec::DecodeEvent e; (e = dec.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Definition) {
      const codec::StreamDefinition& d = *dec.definition();
      const codec::PacketSizes s = codec::definition_packet_sizes(d);
      ++packets;
      if (json) {
        w.begin_object().key("type").value("channel_definition").key("timestamp").value(0.0);
        w.key("bytes").value(std::uint64_t(s.packet_bytes));
        w.key("payload_bytes").value(std::uint64_t(s.payload_bytes));
        w.key("id").value(unsigned(d.id)).key("frame_rate").value(d.rate.fps());
        w.key("frames_per_block").value(unsigned(d.frames_per_block));
        w.key("channels").begin_array();
        for (const codec::Channel& c : d.channels) {
          w.begin_object().key("id").value(unsigned(c.id)).key("name").value(c.name);
          w.key("type").value(c.type == codec::ChannelType::SFVec3f ? "SFVec3f" : "SFRotation");
          w.key("class").value(
              c.channel_class == codec::ChannelClass::RootPosition      ? "root_position"
              : c.channel_class == codec::ChannelClass::RootOrientation ? "root_orientation"
                                                                        : "joint_rotation");
          w.key("compression").value(codec::compression_name(c.compression));
          w.key("data_size").value(std::uint64_t(codec::channel_data_size(d, c)));
          w.end_object();
        }
        w.end_array().end_object();
      } else {
        std::printf("definition %u: %zu channels, %g fps, %u frames/block, %zu B (%zu payload)\n",
                    unsigned(d.id), d.channels.size(), d.rate.fps(), unsigned(d.frames_per_block),
                    s.packet_bytes, s.payload_bytes);
        for (const codec::Channel& c : d.channels)
          std::printf("  %4u %-24s %-10s %-22s %4zu B/block\n", unsigned(c.id), c.name.c_str(),
                      c.type == codec::ChannelType::SFVec3f ? "SFVec3f" : "SFRotation",
                      std::string(codec::compression_name(c.compression)).c_str(),
                      codec::channel_data_size(d, c));
      }
    } else if (e == codec::DecodeEvent::Block) {
      const codec::DecodedBlock& b = dec.block();
      const double t = dec.definition() ? b.first_frame / dec.definition()->rate.fps() : 0;
      ++packets;
      if (json) {
        w.begin_object().key("type").value("data").key("timestamp").value(t);
        w.key("bytes").value(std::uint64_t(b.packet_bytes));
        w.key("payload_bytes").value(std::uint64_t(b.payload_bytes));
        w.key("first_frame").value(std::uint64_t(b.first_frame));
        w.key("frames").value(std::uint64_t(b.frame_count)).end_object();
      } else {
        std::printf("data t=%.3f s  frames %llu..%llu  %zu B (%zu payload)\n", t,
                    static_cast<unsigned long long>(b.first_frame),
                    static_cast<unsigned long long>(b.first_frame + b.frame_count - 1),
                    b.packet_bytes, b.payload_bytes);
      }
    } else if (e == codec::DecodeEvent::Error) {
      errors.push_back(error_text(dec.error()));
      if (!json) std::printf("DAMAGED %s\n", errors.back().c_str());
    }
  }
  if (json) {
    w.end_array().key("errors").begin_array();
    for (const std::string& s : errors) w.value(s);
    w.end_array().end_object();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("%zu packets, %zu damaged, %zu bytes\n", packets, errors.size(), bytes.size());
  }
  return packets ? 0 : 1;
}

}  // namespace hanim::cli
