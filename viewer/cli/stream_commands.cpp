// `hanim encode`, `hanim decode`, `hanim inspect`: motion to stream files (.hms) and back.
#include <unistd.h>

#include <chrono>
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
#include "hanim/codec/scene.hpp"
#include "hanim/core/file.hpp"
#include "hanim/hanim/bvh_fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/keyed.hpp"
#include "json.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace hanim::cli {

namespace {
// A stream file: a regular file only (a FIFO would block for ever), with the reason printed.
bool read_bytes(const std::string& path, std::vector<std::uint8_t>& out) {
  std::string why;
  if (core::read_regular_file(path, out, why) == core::ReadFileStatus::Ok) return true;
  std::fprintf(stderr, "%s: error: cannot read file: %s\n", path.c_str(), why.c_str());
  return false;
}

void report(const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
}

const char* channel_class_name(codec::ChannelClass c) {
  switch (c) {
    case codec::ChannelClass::RootPosition:
      return "root_position";
    case codec::ChannelClass::RootOrientation:
      return "root_orientation";
    case codec::ChannelClass::JointRotation:
      return "joint_rotation";
    case codec::ChannelClass::JointTranslation:
      return "joint_translation";
  }
  return "unknown";  // not reached: the decoder refuses other classes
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
  bool json = false, no_translations = false, quiet = false;
  unsigned threads = 0;
  stream::KeyedTargets targets;
  CLI::App app{"", "hanim encode"};
  setup_app(app,
            "usage: hanim encode IN.bvh|IN.wrl -o OUT.hms [--mode MODE] [--fps F] "
            "[--block-seconds S]\n"
            "                    [--tolerance-mm X] [--tolerance-deg X] [--rate B] "
            "[--no-joint-translations]\n"
            "                    [--clip NAME] [--threads N] [--quiet] [--json]",
            "Encodes motion (a BVH file, or a VRML world's interpolator animation) as a stream of\n"
            "packets: one channel definition, then one data packet per block.",
            "exit status: 0 written, 1 the input did not load or encode, 2 bad usage");
  app.add_option("INPUT", in, "the motion: IN.bvh or IN.wrl")->required()->type_name("");
  app.add_option("-o", out, "the stream file to write (.hms)")->required()->type_name("OUT.hms");
  auto* mode_opt =
      app.add_option("--mode", mode_name,
                     "raw | paper30 | paper15 | paper6 | paper30q | paper15q | paper6q | keyed\n"
                     "(default paper30): the 1998 method with 30, 15 or 6 frames per block;\n"
                     "'q' splines quaternions instead of axis/angle at the same bytes; keyed:\n"
                     "per-channel keys and steps, bit-packed (the default with the options\n"
                     "below)")
          ->type_name("MODE");
  auto* mm = app.add_option("--tolerance-mm", targets.tolerance_mm,
                            "keyed, error-bounded: no joint or End Site more than X mm off in\n"
                            "any frame (the figure scaled to 1.75 m, after forward kinematics)")
                 ->type_name("X")
                 ->check(positive_number());
  auto* deg = app.add_option("--tolerance-deg", targets.tolerance_deg,
                             "keyed: no joint rotation more than X degrees off (alone: the\n"
                             "bound; with --tolerance-mm or --rate: a cap)")
                  ->type_name("X")
                  ->check(positive_number());
  auto* rate = app.add_option("--rate", targets.rate_bytes_per_s,
                              "keyed, rate-controlled: at most B data bytes per second on the\n"
                              "wire (packet headers included; the definition packet is reported\n"
                              "apart), the lowest position error that fits, block by block")
                   ->type_name("B")
                   ->check(positive_number());
  app.add_flag("--no-joint-translations", no_translations,
               "keyed: do not stream moving non-root joint translations");
  app.add_option("--fps", fps,
                 "frame rate of the stream; the motion is resampled to it (default: the\n"
                 "mode's frames per block over --block-seconds, i.e. 30 for paper30)")
      ->type_name("F")
      ->check(positive_number(1000));
  app.add_option("--block-seconds", block_seconds, "block duration (default 1)")
      ->type_name("S")
      ->check(positive_number(1000));
  app.add_option("--clip", options.clip, "VRML: the TimeSensor to take")->type_name("NAME");
  app.add_option("--threads", threads,
                 "keyed: threads that encode blocks (default: one per core); the stream is\n"
                 "the same bytes whatever the number")
      ->type_name("N")
      ->check(CLI::Range(1u, 1024u));
  app.add_flag("--quiet", quiet,
               "no progress line (otherwise shown on a terminal when encoding takes over a\n"
               "second: blocks done, seconds of motion, time left)");
  app.add_flag("--json", json,
               "print the summary as JSON (frames, blocks, payload_bytes,\n"
               "packet_bytes, payload_bytes_per_s, data_bytes_per_s, bytes_per_s,\n"
               "clip_data_bytes_per_s: data bytes per second of motion, padding paid;\n"
               "encode_cpu_s: CPU seconds of the encoding alone, all threads;\n"
               "encode_wall_s: its wall-clock seconds; definition_bytes_v2: the\n"
               "definition packet in format version 2's layout;\n"
               "keyed: max_error_mm, missed_blocks)");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (no_translations) targets.joint_translations = false;
  const bool keyed_options = mm->count() || deg->count() || rate->count();
  const bool mode_given = mode_opt->count() > 0;
  if (keyed_options && !mode_given) mode_name = "keyed";
  auto mode = codec::mode_from_name(mode_name);
  if (!mode) return usage_error(app, "--mode: unknown mode '" + mode_name + "'");
  if (keyed_options && mode->method != codec::Method::Keyed)
    return usage_error(app, "--tolerance-mm, --tolerance-deg and --rate need --mode keyed");
  if (fps == 0) fps = mode->frames_per_block / block_seconds;
  const long frames_per_block = std::lround(fps * block_seconds);
  if (frames_per_block < 1 || frames_per_block > long(codec::kMaxFramesPerBlock))
    return usage_error(app, "--fps x --block-seconds must give 1.." +
                                std::to_string(codec::kMaxFramesPerBlock) + " frames");
  mode->frames_per_block = static_cast<std::uint16_t>(frames_per_block);
  options.frame_rate = fps;

  MotionFile m = load_motion(in, options);
  report(m.diagnostics);
  if (!m.ok) return 1;
  Clip clip = resample(m.clip, fps);
  const bool keyed = mode->method == codec::Method::Keyed;
  // The keyed modes measure millimetres on the figure scaled to 1.75 m along y, as eval does; a
  // skeleton whose rest pose is level (one joint, or all OFFSETs in one plane) has no such scale,
  // and the encoder would only answer "invalid argument".
  if (keyed) {
    BvhPoints points;
    std::vector<DVec3> rest;
    if (make_bvh_points(m.skeleton, points)) {
      rest.resize(points.points());
      bvh_rest_points(points, rest);
    }
    if (!rest.empty() && !(extent_along(rest, 1) > 1e-12)) {
      std::fprintf(stderr,
                   "hanim encode: %s: the rest pose has no height along y, so the keyed mode "
                   "has no millimetre scale; use a paper mode (--mode paper30) or raw\n",
                   in.c_str());
      return 1;
    }
  }
  const std::clock_t encode_start = std::clock();
  const auto wall_start = std::chrono::steady_clock::now();
  // Progress on a terminal only, and only once the work has taken a second: one line, redrawn.
  stream::KeyedRun run;
  run.threads = threads;
  ProgressLine line(quiet);
  if (line.enabled())
    run.progress = [&](const stream::EncodeProgress& p) { line.update("encoding", p); };
  auto enc = keyed ? stream::encode_clip_keyed(clip, m.skeleton, *mode, targets, run)
                   : stream::encode_clip(clip, *mode);
  line.finish();
  // CPU time of the encoding alone (loading and resampling excluded; every thread's), and its
  // wall-clock time.
  const double encode_cpu_s = double(std::clock() - encode_start) / CLOCKS_PER_SEC;
  const double encode_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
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
    Json j = {
        {"input", in},
        {"output", out},
        {"mode", mode_name},
        {"frames", clip.frame_count},
        {"frame_rate", fps},
        {"joints", clip.joint_count()},
        {"blocks", enc->blocks},
        {"payload_bytes", enc->data_sizes.payload_bytes},
        {"packet_bytes", enc->bytes.size()},
        {"definition_bytes", enc->definition_sizes.packet_bytes},
        {"definition_bytes_v2",
         codec::definition_packet_sizes(enc->definition, codec::kFormatVersion2).packet_bytes},
        {"payload_bytes_per_s", payload_rate},
        {"bytes_per_s", wire_rate},
        {"data_bytes_per_s", data_rate},
        {"clip_data_bytes_per_s", clip_data_rate},
        {"encode_cpu_s", encode_cpu_s},
        {"encode_wall_s", encode_wall_s}};
    if (keyed) {
      j["max_error_mm"] = enc->max_error_mm;
      j["missed_blocks"] = enc->missed_blocks;
    }
    print_json(j);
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
  int character = 0;
  CLI::App app{"", "hanim decode"};
  setup_app(
      app,
      "usage: hanim decode IN.hms (-o OUT.bvh --skeleton SOURCE.bvh|SOURCE.wrl | --json) "
      "[--character C]",
      "Decodes a stream. A stream carries joint names and rotations, not bone lengths, so BVH\n"
      "output takes the skeleton from the source file (the BVH, or the world whose humanoid the\n"
      "motion came from); the frame rate is the stream's. Damaged packets are reported and\n"
      "skipped.",
      "exit status: 0 decoded (damaged packets allowed), 1 nothing decodable, 2 bad usage");
  app.add_option("INPUT", in, "the stream file (IN.hms)")->required()->type_name("");
  auto* o =
      app.add_option("-o", out, "the BVH file to write (needs --skeleton)")->type_name("OUT.bvh");
  auto* sk = app.add_option("--skeleton", skeleton_path,
                            "the source the motion came from: a BVH, or a world whose\n"
                            "humanoid gives the bone lengths")
                 ->type_name("SOURCE");
  app.add_flag("--json", json,
               "print the frames instead: an object with joints, frame_rate and\n"
               "frames (root position, then axis-angle per joint)");
  app.add_option("--character", character,
                 "a stream of several characters (a scene): decode character C (default 0)")
      ->type_name("C")
      ->check(CLI::Range(0, 254));
  o->needs(sk);
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (!json && out.empty())
    return usage_error(app, "-o OUT.bvh --skeleton SOURCE or --json needed");
  std::vector<std::uint8_t> bytes;
  if (!read_bytes(in, bytes)) return 1;
  stream::DecodedStream d = stream::decode_stream(bytes, {}, std::uint8_t(character));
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
    Json frames = Json::array();
    std::vector<float> v(3 + 4 * c.joint_count());
    for (std::size_t f = 0; f < c.frame_count; ++f) {
      stream::clip_frame_values(c, f, v);
      Json row = Json::array();
      for (float x : v) row.push_back(double(x));
      frames.push_back(std::move(row));
    }
    print_json({{"joints", c.joint_names}, {"frame_rate", c.frame_rate}, {"frames", frames}});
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
                in.c_str(), out.c_str(), on.joint_count(), c.frame_count, c.frame_rate, d.blocks,
                d.errors.size());
  return 0;
}

int inspect_command(int argc, char** argv) {
  std::string in;
  bool json = false;
  CLI::App app{"", "hanim inspect"};
  setup_app(app, "usage: hanim inspect IN.hms [--json]",
            "Lists every packet: type, timestamp (s), size, the payload Table 1 counts, and the\n"
            "channel table of each definition. Damaged packets are flagged with their error code.\n"
            "A scene (several characters) lists each data packet's blocks, one per character:\n"
            "each block's size includes its share of the packet's own bytes (packet header,\n"
            "first frame, block count), so the blocks' sizes sum to the data packets' bytes.",
            "exit status: 0 read (damaged packets allowed), 1 unreadable, 2 bad usage");
  app.add_option("input", in, "IN.hms: the stream file")->required();
  app.add_flag("--json", json,
               "one object: {\"file\", \"packets\": [{type, timestamp, bytes,\n"
               "payload_bytes, ...}], \"errors\": [...]}; a scene's blocks also have\n"
               "character, block_bytes and shared_bytes (bytes is their sum); a\n"
               "definition's channels\n"
               "have id, name, type, class, compression and data_size (null when it\n"
               "varies per block: the keyed codings)");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  std::vector<std::uint8_t> bytes;
  if (!read_bytes(in, bytes)) return 1;
  codec::Decoder dec;
  dec.push(bytes);
  dec.finish();
  Json packet_list = Json::array();
  std::vector<std::string> errors;
  std::size_t packets = 0;
  // The events of a data packet not printed yet: its blocks, and errors among them.
  struct Pending {
    bool block = false;
    bool scene = false;  // a version 5 packet's
    bool named = false;  // of a stream of several characters: its character is said
    std::uint8_t character = 0;
    double t = 0;
    std::uint64_t first_frame = 0;
    std::size_t frames = 0, bytes = 0, payload_bytes = 0;
    std::string error;
  };
  std::vector<Pending> pending;
  // Prints them. A version 5 packet's own bytes (packet header, first frame, block count:
  // FORMAT.md 5.1), which no block holds, are shared out among its blocks (the first ones get the
  // remainder), so that the blocks' sizes sum to the data packets' bytes.
  const auto flush = [&] {
    std::size_t blocks = 0;
    for (const Pending& p : pending) blocks += p.block;
    const std::size_t own = codec::kPacketHeaderBytes + codec::kSceneDataHeaderBytes;
    std::size_t k = 0;
    for (const Pending& p : pending) {
      if (!p.block) {
        if (!json) std::printf("DAMAGED %s\n", p.error.c_str());
        continue;
      }
      const bool scene = p.scene;
      const std::size_t shared = scene ? own / blocks + (k < own % blocks ? 1 : 0) : 0;
      ++k;
      if (json) {
        packet_list.push_back({{"type", "data"},
                               {"timestamp", p.t},
                               {"bytes", p.bytes + shared},
                               {"payload_bytes", p.payload_bytes},
                               {"first_frame", p.first_frame},
                               {"frames", p.frames}});
        if (p.named) packet_list.back()["character"] = p.character;
        if (scene) {
          packet_list.back()["block_bytes"] = p.bytes;
          packet_list.back()["shared_bytes"] = shared;
        }
        continue;
      }
      if (p.named) std::printf("character %u: ", unsigned(p.character));
      std::printf("data t=%.3f s  frames %llu..%llu  %zu B", p.t,
                  static_cast<unsigned long long>(p.first_frame),
                  static_cast<unsigned long long>(p.first_frame + p.frames - 1), p.bytes + shared);
      if (scene)
        std::printf(" (block %zu + %zu shared of the packet's %zu; %zu payload)\n", p.bytes, shared,
                    own, p.payload_bytes);
      else
        std::printf(" (%zu payload)\n", p.payload_bytes);
    }
    pending.clear();
  };
  for (codec::DecodeEvent e; (e = dec.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Definition) {
      const codec::StreamDefinition& d = *dec.definition();
      // A scene's definitions are version 5's (FORMAT.md 4.3), two bytes longer than 4.2's.
      const codec::PacketSizes s =
          dec.character_count() > 1 ? codec::definition_packet_sizes(d, codec::kSceneFormatVersion)
                                    : codec::definition_packet_sizes(d);
      ++packets;
      if (json) {
        Json channels = Json::array();
        for (const codec::Channel& c : d.channels) {
          const std::size_t size = codec::channel_data_size(d, c);
          channels.push_back(
              {{"id", c.id},
               {"name", c.name},
               {"type", c.type == codec::ChannelType::SFVec3f ? "SFVec3f" : "SFRotation"},
               {"class", channel_class_name(c.channel_class)},
               {"compression", codec::compression_name(c.compression)},
               {"data_size", size == codec::kVariableDataSize ? Json() : Json(size)}});
        }
        packet_list.push_back({{"type", "channel_definition"},
                               {"timestamp", 0.0},
                               {"bytes", s.packet_bytes},
                               {"payload_bytes", s.payload_bytes},
                               {"id", d.id},
                               {"frame_rate", d.rate.fps()},
                               {"frames_per_block", d.frames_per_block},
                               {"channels", std::move(channels)}});
        if (dec.character_count() > 1) packet_list.back()["character"] = dec.character();
      } else {
        // A scene (several characters): whose definition, and (below) whose block.
        if (dec.character_count() > 1)
          std::printf("character %u of %zu: ", unsigned(dec.character()), dec.character_count());
        std::printf("definition %u: %zu channels, %g fps, %u frames/block, %zu B (%zu payload)\n",
                    unsigned(d.id), d.channels.size(), d.rate.fps(), unsigned(d.frames_per_block),
                    s.packet_bytes, s.payload_bytes);
        for (const codec::Channel& c : d.channels) {
          const std::size_t size = codec::channel_data_size(d, c);
          std::printf("  %4u %-24s %-10s %-17s %-22s %s\n", unsigned(c.id), c.name.c_str(),
                      c.type == codec::ChannelType::SFVec3f ? "SFVec3f" : "SFRotation",
                      channel_class_name(c.channel_class),
                      std::string(codec::compression_name(c.compression)).c_str(),
                      size == codec::kVariableDataSize
                          ? "varies per block"
                          : (std::to_string(size) + " B/block").c_str());
        }
      }
    } else if (e == codec::DecodeEvent::Block) {
      const codec::DecodedBlock& b = dec.block();
      const double t = dec.definition() ? b.first_frame / dec.definition()->rate.fps() : 0;
      if (b.last_in_packet) ++packets;  // a scene's packet holds a block per character
      // A scene's packet: its blocks are held until its last, to share out the packet's own
      // bytes among them.
      pending.push_back({true,
                         b.format_version >= codec::kFormatVersion5,
                         dec.character_count() > 1,
                         b.character,
                         t,
                         b.first_frame,
                         b.frame_count,
                         b.packet_bytes,
                         b.payload_bytes,
                         {}});
      if (b.last_in_packet) flush();
    } else if (e == codec::DecodeEvent::Error) {
      errors.push_back(error_text(dec.error()));
      if (pending.empty()) {
        if (!json) std::printf("DAMAGED %s\n", errors.back().c_str());
      } else {
        pending.push_back({false, false, false, 0, 0, 0, 0, 0, 0, errors.back()});
      }
    }
  }
  flush();  // a packet cut short: what came of it
  if (json) {
    print_json({{"file", in}, {"packets", std::move(packet_list)}, {"errors", errors}});
  } else {
    std::printf("%zu packets, %zu damaged, %zu bytes\n", packets, errors.size(), bytes.size());
  }
  return packets ? 0 : 1;
}

}  // namespace hanim::cli
