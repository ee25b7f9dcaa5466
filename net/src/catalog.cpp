#include "hanim/net/catalog.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/core/file.hpp"
#include "hanim/hanim/eval.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/keyed.hpp"

namespace hanim::net {

namespace fs = std::filesystem;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Regular files only: a FIFO given as a stream must not hang `hanim serve` at start.
bool read_file(const std::string& path, std::vector<std::uint8_t>& out,
               std::string* why = nullptr) {
  std::string error;
  const bool ok = core::read_regular_file(path, out, error) == core::ReadFileStatus::Ok;
  if (!ok && why) *why = error;
  return ok;
}

// "polar8-nodes-cubic x15, raw x2": the channel table in one line.
std::string compression_summary(const codec::StreamDefinition& d) {
  std::map<std::string, int> n;
  for (const codec::Channel& c : d.channels)
    ++n[std::string(codec::compression_name(c.compression))];
  std::string s;
  for (const auto& [k, v] : n) s += (s.empty() ? "" : ", ") + k + " x" + std::to_string(v);
  return s;
}

// Fills the measured fields of `info` from a stream's bytes.
bool describe(const std::vector<std::uint8_t>& bytes, Representation& info, PacketIndex& index,
              std::string& error) {
  index = index_packets(bytes);
  if (!index.complete || index.packets.empty() || !index.packets[0].definition) {
    error = "not a well-formed stream (a definition first, whole packets)";
    return false;
  }
  // The first slice: the definition, or every character's (format version 5), read as a
  // decoder reads them (each packet's layout is its version's).
  const PacketRef& p = index.packets[0];
  codec::Decoder decoder;
  decoder.push(std::span(bytes).subspan(p.offset, p.size));
  decoder.finish();
  codec::StreamDefinition all;  // every character's channels, for the summary
  std::optional<codec::StreamDefinition> def;
  for (codec::DecodeEvent e; (e = decoder.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Error) def.reset();
    if (e != codec::DecodeEvent::Definition) break;
    if (!def) def = *decoder.definition();
    const auto& ch = decoder.definition()->channels;
    all.channels.insert(all.channels.end(), ch.begin(), ch.end());
  }
  if (!def) {
    error = "bad channel definition";
    return false;
  }
  info.characters = std::uint32_t(std::max<std::size_t>(1, decoder.character_count()));
  info.frames_per_block = def->frames_per_block;
  info.frame_rate = def->rate.fps();
  info.block_seconds = def->frames_per_block / info.frame_rate;
  info.channels = std::uint32_t(all.channels.size());
  info.compression = compression_summary(all);
  info.bytes = bytes.size();
  info.blocks = 0;
  std::uint64_t end = 0;
  for (const PacketRef& q : index.packets)
    if (!q.definition)
      ++info.blocks, end = std::max<std::uint64_t>(end, q.first_frame + q.frame_count);
  const double seconds = std::max(1.0, double(info.blocks)) * info.block_seconds;
  info.bytes_per_s = bytes.size() / seconds;
  (void)end;
  return true;
}

double position_error_mm(const std::vector<std::uint8_t>& bytes, const BvhSkeleton& skeleton,
                         const BvhDocument& reference) {
  stream::DecodedStream d = stream::decode_stream(bytes);
  Clip on;
  if (!stream::clip_on_skeleton(d.clip, skeleton, on, d.position_joint, d.translated_joints))
    return -1;
  BvhDocument doc;
  std::vector<Diagnostic> ds;
  if (!clip_to_bvh(on, skeleton, doc, ds)) return -1;
  MotionError e;
  std::string msg;
  if (!compare_motion(reference, doc, EvalOptions{}, e, msg)) return -1;
  return e.position_mm.max;
}

bool load_packed(const std::string& dir, StoredStream& out, std::string& error) {
  std::vector<std::uint8_t> text;
  if (!read_file(dir + "/manifest.json", text)) {
    error = "no manifest.json";
    return false;
  }
  ManifestError why;
  auto m = parse_manifest(std::string_view(reinterpret_cast<const char*>(text.data()), text.size()),
                          why);
  if (!m) {
    error = "manifest.json is not a manifest: " + why.message;
    return false;
  }
  for (const Representation& r : m->representations) {
    StoredRepresentation rep;
    rep.info = r;
    if (!safe_name(r.id) || !safe_name(r.url) || !read_file(dir + "/" + r.url, rep.bytes)) {
      error = "cannot read representation " + r.url;
      return false;
    }
    if (!describe(rep.bytes, rep.info, rep.index, error)) return false;
    rep.info.url = r.id;
    out.reps.push_back(std::move(rep));
  }
  std::vector<std::uint8_t> skel;
  if (read_file(dir + "/skeleton.bvh", skel)) out.skeleton_bvh.assign(skel.begin(), skel.end());
  out.duration_s = m->duration_s;
  return true;
}

}  // namespace

std::vector<RepresentationSpec> default_representations() {
  return {{"raw", "raw", 0, 0},
          {"paper30", "paper30", 0, 0},
          {"paper15", "paper15", 0, 0},
          {"keyed-10mm", "keyed", 10, 0},
          {"keyed-600", "keyed", 0, 600}};
}

std::vector<RepresentationSpec> live_representations() {
  return {{"raw", "raw", 0, 0},
          {"paper30", "paper30", 0, 0},
          {"paper15", "paper15", 0, 0},
          {"paper6", "paper6", 0, 0}};
}

std::string skeleton_bvh_text(const BvhSkeleton& skeleton, double frame_time) {
  BvhDocument doc;
  doc.skeleton = skeleton;
  doc.frame_time = frame_time;
  doc.frame_count = 1;
  doc.values.assign(skeleton.channel_count(), 0.0);
  return write_bvh(doc);
}

namespace {
bool load_one(const std::string& path, const std::vector<RepresentationSpec>& specs,
              double max_seconds, double loop_seconds, StoredStream& out, std::string& error,
              const std::function<void(const StoreProgress&)>& progress);
}  // namespace

bool load_stored_stream(const std::string& path, const std::vector<RepresentationSpec>& specs,
                        double max_seconds, StoredStream& out, std::string& error,
                        const std::function<void(const StoreProgress&)>& progress) {
  return load_one(path, specs, max_seconds, 0, out, error, progress);
}

namespace {
bool load_one(const std::string& path, const std::vector<RepresentationSpec>& specs,
              double max_seconds, double loop_seconds, StoredStream& out, std::string& error,
              const std::function<void(const StoreProgress&)>& progress) {
  out = {};
  out.name = stream_name_from_path(path);
  if (!safe_name(out.name)) {
    error = "no usable stream name in the path";
    return false;
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) return load_packed(path, out, error);
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".hms") == 0) {
    StoredRepresentation rep;
    std::string why;
    if (!read_file(path, rep.bytes, &why)) {
      error = "cannot read file: " + why;
      return false;
    }
    if (!describe(rep.bytes, rep.info, rep.index, error)) return false;
    rep.info.id = rep.info.url = rep.info.mode = "hms";
    out.duration_s = rep.info.blocks * rep.info.block_seconds;
    out.reps.push_back(std::move(rep));
    return true;
  }
  MotionFile m = load_motion(path);
  if (!m.ok) {
    error = m.diagnostics.empty() ? "cannot load motion" : format(m.diagnostics.front());
    return false;
  }
  Clip clip = resample(m.clip, 30);
  if (loop_seconds > 0 && clip.frame_count > 0) {
    // Played over and over to loop_seconds (then cut to it below).
    const Clip once = clip;
    while (double(clip.frame_count) < loop_seconds * 30) {
      clip.root_translation.insert(clip.root_translation.end(), once.root_translation.begin(),
                                   once.root_translation.end());
      clip.rotations.insert(clip.rotations.end(), once.rotations.begin(), once.rotations.end());
      clip.translations.insert(clip.translations.end(), once.translations.begin(),
                               once.translations.end());
      clip.frame_count += once.frame_count;
    }
    max_seconds = max_seconds > 0 ? std::min(max_seconds, loop_seconds) : loop_seconds;
  }
  if (max_seconds > 0 && clip.frame_count > std::size_t(max_seconds * 30)) {
    const std::size_t n = std::max<std::size_t>(1, std::size_t(max_seconds * 30));
    const std::size_t j = clip.joint_count();
    clip.frame_count = n;
    clip.root_translation.resize(n);
    clip.rotations.resize(n * j);
    if (!clip.translations.empty()) clip.translations.resize(n * j);
  }
  BvhDocument reference;
  std::vector<Diagnostic> ds;
  const bool have_reference = clip_to_bvh(clip, m.skeleton, reference, ds);
  out.skeleton_bvh = skeleton_bvh_text(m.skeleton, 1.0 / 30);
  StoreProgress step;
  step.reps = specs.size();
  for (const RepresentationSpec& spec : specs) {
    step.id = spec.id;
    auto mode = codec::mode_from_name(spec.mode);
    if (!mode || !safe_name(spec.id)) {
      error = "unknown mode " + spec.mode;
      return false;
    }
    const bool keyed = mode->method == codec::Method::Keyed;
    stream::KeyedTargets t;
    t.tolerance_mm = spec.tolerance_mm;
    t.rate_bytes_per_s = spec.rate_bytes_per_s;
    stream::KeyedRun run;
    if (progress)
      run.progress = [&](const stream::EncodeProgress& p) {
        step.blocks = p;
        progress(step);
      };
    auto enc = keyed ? stream::encode_clip_keyed(clip, m.skeleton, *mode, t, run)
                     : stream::encode_clip(clip, *mode);
    if (!enc) {
      error = spec.id + ": " + std::string(codec::message_text(enc.error()));
      return false;
    }
    StoredRepresentation rep;
    rep.bytes = std::move(enc->bytes);
    if (!describe(rep.bytes, rep.info, rep.index, error)) return false;
    rep.info.id = rep.info.url = spec.id;
    rep.info.mode = spec.mode;
    if (spec.tolerance_mm > 0)
      rep.info.target = "tolerance_mm=" + std::to_string(int(spec.tolerance_mm));
    if (spec.rate_bytes_per_s > 0)
      rep.info.target = "rate=" + std::to_string(int(spec.rate_bytes_per_s));
    rep.info.max_error_mm =
        have_reference ? position_error_mm(rep.bytes, m.skeleton, reference) : -1;
    out.duration_s = rep.info.blocks * rep.info.block_seconds;
    out.reps.push_back(std::move(rep));
    if (progress) {
      step.blocks.blocks_done = step.blocks.blocks_total = out.reps.back().info.blocks;
      step.blocks.motion_seconds_done = step.blocks.motion_seconds_total = out.duration_s;
      progress(step);
    }
    ++step.rep;
  }
  return true;
}
}  // namespace

bool load_stored_scene(const std::vector<std::string>& paths,
                       const std::vector<RepresentationSpec>& specs, double max_seconds,
                       double loop_seconds, StoredStream& out, std::string& error,
                       const std::function<void(const StoreProgress&)>& progress) {
  if (paths.size() == 1)
    return load_one(paths[0], specs, max_seconds, loop_seconds, out, error, progress);
  out = {};
  if (paths.empty() || paths.size() > codec::kMaxCharacters) {
    error = "a scene has 1 to " + std::to_string(codec::kMaxCharacters) + " clips";
    return false;
  }
  std::vector<StoredStream> clips(paths.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::error_code ec;
    const bool motion =
        !fs::is_directory(paths[i], ec) &&
        !(paths[i].size() > 4 && paths[i].compare(paths[i].size() - 4, 4, ".hms") == 0);
    if (!motion) {
      error = paths[i] + ": a scene is made of motion files (BVH or VRML), not streams";
      return false;
    }
    if (!load_one(paths[i], specs, max_seconds, loop_seconds, clips[i], error, progress)) {
      error = paths[i] + ": " + error;
      return false;
    }
  }
  out.name = clips[0].name + "-scene";
  if (out.name.size() > 64 || !safe_name(out.name)) out.name = "scene";
  out.skeleton_bvh = clips[0].skeleton_bvh;
  for (const StoredStream& c : clips) {
    out.duration_s = std::max(out.duration_s, c.duration_s);
    out.skeletons_bvh.push_back(c.skeleton_bvh);
  }
  for (std::size_t r = 0; r < specs.size(); ++r) {
    std::vector<std::vector<std::uint8_t>> streams;
    double worst = 0;
    for (const StoredStream& c : clips) {
      streams.push_back(c.reps[r].bytes);
      const double e = c.reps[r].info.max_error_mm;
      worst = worst < 0 || e < 0 ? -1 : std::max(worst, e);
    }
    auto joined = codec::join_streams(streams);
    if (!joined) {
      error = specs[r].id + ": the clips do not join into one stream: " +
              std::string(codec::message_text(joined.error()));
      return false;
    }
    StoredRepresentation rep;
    rep.bytes = std::move(joined->bytes);
    if (!describe(rep.bytes, rep.info, rep.index, error)) return false;
    const Representation& first = clips[0].reps[r].info;
    rep.info.id = rep.info.url = first.id;
    rep.info.mode = first.mode;
    rep.info.target = first.target;
    rep.info.max_error_mm = worst;  // the worst character's
    out.reps.push_back(std::move(rep));
  }
  return true;
}

Manifest stored_manifest(const StoredStream& s, std::uint32_t lead_blocks,
                         const std::string& url_suffix) {
  Manifest m;
  m.name = s.name;
  m.duration_s = s.duration_s;
  m.lead_blocks = lead_blocks;
  if (!s.skeleton_bvh.empty()) m.skeleton_url = "skeleton.bvh";
  for (const StoredRepresentation& r : s.reps) {
    m.representations.push_back(r.info);
    m.representations.back().url = r.info.id + url_suffix;
  }
  return m;
}

bool write_packed(const StoredStream& s, const std::string& dir, std::string& error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  auto put = [&](const std::string& name, const void* data, std::size_t n) {
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(n));
    if (!f) error = "cannot write " + dir + "/" + name;
    return bool(f);
  };
  for (const StoredRepresentation& r : s.reps)
    if (!put(r.info.id + ".hms", r.bytes.data(), r.bytes.size())) return false;
  if (!s.skeleton_bvh.empty() && !put("skeleton.bvh", s.skeleton_bvh.data(), s.skeleton_bvh.size()))
    return false;
  // A scene: character i's skeleton as skeleton-I.bvh too.
  for (std::size_t i = 0; i < s.skeletons_bvh.size(); ++i)
    if (!s.skeletons_bvh[i].empty() && !put("skeleton-" + std::to_string(i) + ".bvh",
                                            s.skeletons_bvh[i].data(), s.skeletons_bvh[i].size()))
      return false;
  const std::string json = manifest_to_json(stored_manifest(s, 2, ".hms"));
  return put("manifest.json", json.data(), json.size());
}

// ---- LiveStream

LiveStream::LiveStream(std::string name, const Clip& shape, const BvhSkeleton& skeleton,
                       std::vector<RepresentationSpec> specs, std::size_t history_blocks)
    : name_(std::move(name)), history_(std::max<std::size_t>(history_blocks, 2)) {
  frame_rate_ = shape.frame_rate;
  epoch_ = std::uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count());
  skeleton_bvh_ = skeleton_bvh_text(skeleton, 1.0 / frame_rate_);
  values_per_frame_ = 3 + 4 * shape.joint_count();
  for (RepresentationSpec& spec : specs) {
    auto mode = codec::mode_from_name(spec.mode);
    if (!mode || mode->method == codec::Method::Keyed) continue;
    // Blocks stay one second long at any frame rate; paper6 keeps its 6 frames (0.2 s at 30).
    if (mode->frames_per_block == 30)
      mode->frames_per_block = std::uint16_t(std::lround(frame_rate_));
    auto def = codec::make_definition(*mode, stream::frame_rate_for(frame_rate_),
                                      stream::clip_channels(shape));
    if (!def) continue;
    auto enc = codec::Encoder::create(*def);
    if (!enc) continue;
    Rep r;
    r.spec = spec;
    r.encoder = std::make_unique<codec::Encoder>(std::move(*enc));
    r.encoder->write_definition(r.definition);
    r.info.id = r.info.url = spec.id;
    r.info.mode = spec.mode;
    r.info.frames_per_block = def->frames_per_block;
    r.info.frame_rate = def->rate.fps();
    r.info.block_seconds = def->frames_per_block / r.info.frame_rate;
    r.info.channels = std::uint32_t(def->channels.size());
    r.info.compression = compression_summary(*def);
    // Known before any frame arrives: every data packet of these modes has the same size.
    r.info.bytes_per_s = codec::data_packet_sizes(*def).packet_bytes / r.info.block_seconds;
    reps_.push_back(std::move(r));
  }
}

LiveStream::~LiveStream() {
  stop();
}

bool LiveStream::push_frame(std::span<const float> values) {
  if (values.size() != values_per_frame_) return false;
  for (float v : values)
    if (!std::isfinite(v)) return false;
  const std::int64_t t = now_ns();
  std::lock_guard<std::mutex> lock(mu_);
  if (ended_) return false;
  bool block_done = false;
  for (Rep& r : reps_) {
    if (r.encoder->definition().frames_per_block &&
        frames_in_ % r.encoder->definition().frames_per_block == 0)
      r.block_start_ns = t;
    std::vector<std::uint8_t> bytes;
    auto sizes = r.encoder->add_frame(values, bytes);
    if (!sizes) return false;
    if (!sizes->packet_bytes) continue;
    const std::uint64_t fpb = r.encoder->definition().frames_per_block;
    const std::uint64_t first = frames_in_ + 1 - fpb;
    r.blocks.push_back({first / fpb, first, fpb, r.block_start_ns, std::move(bytes)});
    while (r.blocks.size() > history_) r.blocks.pop_front();
    block_done = true;
  }
  ++frames_in_;
  // Readers wait for whole blocks: waking every one of them on every frame (30 times a second
  // each) was most of the server's CPU with hundreds of live clients.
  if (block_done) cv_.notify_all();
  return true;
}

void LiveStream::finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (ended_) return;
  for (Rep& r : reps_) {
    std::vector<std::uint8_t> bytes;
    auto sizes = r.encoder->flush(bytes);
    if (sizes && sizes->packet_bytes) {
      const std::uint64_t fpb = r.encoder->definition().frames_per_block;
      const std::uint64_t first = frames_in_ - frames_in_ % fpb;
      r.blocks.push_back(
          {first / fpb, first, frames_in_ - first, r.block_start_ns, std::move(bytes)});
    }
  }
  ended_ = true;
  cv_.notify_all();
}

void LiveStream::start_replay(const Clip& clip) {
  stop();
  stop_ = false;
  replay_ = std::thread([this, clip] {
    std::vector<float> v(values_per_frame_);
    if (clip.frame_count == 0 || 3 + 4 * clip.joint_count() != values_per_frame_) return;
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t f = 0; !stop_; ++f) {
      // Frame f "arrives" at f / fps: sleep until then, so a slow push does not drift the clock.
      std::this_thread::sleep_until(start +
                                    std::chrono::nanoseconds(std::int64_t(f * 1e9 / frame_rate_)));
      if (stop_) break;
      stream::clip_frame_values(clip, std::size_t(f % clip.frame_count), v);
      // The clip's frames have the stream's size and were checked finite when it was read.
      (void)push_frame(v);
    }
  });
}

void LiveStream::stop() {
  stop_ = true;
  if (replay_.joinable()) replay_.join();
  cv_.notify_all();
}

Manifest LiveStream::manifest(std::uint32_t lead_blocks) const {
  Manifest m;
  m.name = name_;
  m.live = true;
  m.lead_blocks = lead_blocks;
  m.skeleton_url = "skeleton.bvh";
  std::lock_guard<std::mutex> lock(mu_);
  for (const Rep& r : reps_) {
    m.representations.push_back(r.info);
    if (!r.blocks.empty()) {
      m.representations.back().live_edge = std::int64_t(r.blocks.back().seq);
      m.representations.back().oldest_block = std::int64_t(r.blocks.front().seq);
    }
  }
  return m;
}

int LiveStream::find(const std::string& id) const {
  for (std::size_t i = 0; i < reps_.size(); ++i)
    if (reps_[i].info.id == id) return int(i);
  return -1;
}

std::uint64_t LiveStream::read(int rep, std::uint64_t from_frame,
                               std::vector<std::uint8_t>& definition,
                               std::vector<std::vector<std::uint8_t>>& out, int timeout_ms,
                               bool& ended) {
  std::unique_lock<std::mutex> lock(mu_);
  Rep& r = reps_.at(std::size_t(rep));
  definition = r.definition;
  auto available = [&] {
    if (r.blocks.empty()) return false;
    if (from_frame == ~std::uint64_t(0)) return true;
    return r.blocks.back().first_frame >= from_frame;
  };
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
               [&] { return available() || ended_ || stop_; });
  ended = (ended_ || stop_) && !available();
  if (!available()) return from_frame;
  std::uint64_t next = from_frame;
  if (from_frame == ~std::uint64_t(0)) next = r.blocks.back().first_frame;
  for (const Block& b : r.blocks) {
    if (b.first_frame < next) continue;
    out.push_back(b.bytes);
    next = b.first_frame + b.frames;
  }
  if (ended_ && r.blocks.back().first_frame < next) ended = true;
  return next;
}

LiveStream::BlockStatus LiveStream::block(int rep, std::uint64_t seq,
                                          std::vector<std::uint8_t>& out, std::int64_t& edge,
                                          std::int64_t& oldest) const {
  out.clear();
  std::lock_guard<std::mutex> lock(mu_);
  const Rep& r = reps_.at(std::size_t(rep));
  edge = r.blocks.empty() ? -1 : std::int64_t(r.blocks.back().seq);
  oldest = r.blocks.empty() ? -1 : std::int64_t(r.blocks.front().seq);
  // Only a finished stream has ended: a stopped replay is a server going away (a restart), and a
  // block route must not tell caches and clients that the stream is over.
  if (r.blocks.empty() || seq > r.blocks.back().seq)
    return ended_ ? BlockStatus::Ended : BlockStatus::NotYet;
  if (seq < r.blocks.front().seq) return BlockStatus::Gone;
  // Numbers are consecutive in the deque (one block per frames_per_block frames).
  const Block& b = r.blocks[std::size_t(seq - r.blocks.front().seq)];
  if (b.seq != seq) return BlockStatus::Gone;  // not expected: the numbering is dense
  out = b.bytes;
  return BlockStatus::Ok;
}

std::vector<std::uint8_t> LiveStream::definition(int rep) const {
  std::lock_guard<std::mutex> lock(mu_);
  return reps_.at(std::size_t(rep)).definition;
}

std::int64_t LiveStream::entered_ns(int rep, std::uint64_t first_frame) const {
  std::lock_guard<std::mutex> lock(mu_);
  for (const Block& b : reps_.at(std::size_t(rep)).blocks)
    if (b.first_frame == first_frame) return b.entered_ns;
  return 0;
}

}  // namespace hanim::net
