#include "stage2/inputs/cache.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "io/sequence.h"
#include "pipeline/run_config.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;
constexpr char kMagic[8] = {'M', 'L', 'P', 'A', 'I', 'R', '1', '\0'};
constexpr int kFormatVersion = 1;
// Raised whenever a change to stage 1's code moves the poses that the same options give, so
// that older caches are rebuilt instead of training a refiner on another stage 1's poses
// (2: the planar seed, the implausible and turned-forwards poses, no recent speed over a long
// gap).
constexpr int kStage1Revision = 2;

std::uint64_t fnv1a(const char* data, std::size_t size,
                    std::uint64_t hash = 1469598103934665603ull) {
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string hex(std::uint64_t v) {
  std::ostringstream out;
  out << std::hex;
  out.width(16);
  out.fill('0');
  out << v;
  return out.str();
}

nlohmann::json pose_json(const Pose& p) {
  nlohmann::json R = nlohmann::json::array(), t = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.push_back(p.R(r, c));
    t.push_back(p.t(r));
  }
  return {{"R", R}, {"t", t}};
}

Pose pose_of(const nlohmann::json& j) {
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = j.at("R").at(3 * r + c).get<double>();
    p.t(r) = j.at("t").at(r).get<double>();
  }
  return p;
}

nlohmann::json camera_json(const Camera& c) {
  return {{"fx", c.fx},     {"fy", c.fy},       {"cx", c.cx},        {"cy", c.cy},
          {"dist", c.dist}, {"width", c.width}, {"height", c.height}};
}

Camera camera_of(const nlohmann::json& j) {
  Camera c;
  c.fx = j.at("fx").get<double>();
  c.fy = j.at("fy").get<double>();
  c.cx = j.at("cx").get<double>();
  c.cy = j.at("cy").get<double>();
  c.dist = j.at("dist").get<std::array<double, 5>>();
  c.width = j.at("width").get<int>();
  c.height = j.at("height").get<int>();
  return c;
}

PosePath parse_path(const std::string& name) {
  for (PosePath p :
       {PosePath::essential, PosePath::stationary, PosePath::no_overlap, PosePath::degenerate})
    if (to_string(p) == name) return p;
  throw std::runtime_error("unknown pose path '" + name + "'");
}

struct Field {
  const char* name;
  cv::Mat PairSample::*mat;
};
constexpr Field kFields[] = {{"image_a", &PairSample::image_a},
                             {"image_b", &PairSample::image_b},
                             {"depth_a", &PairSample::depth_a},
                             {"depth_b", &PairSample::depth_b},
                             {"flow", &PairSample::flow}};

void put_u64(std::ostream& out, std::uint64_t v) {
  char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  out.write(b, 8);
}

std::uint64_t get_u64(const char* b) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[i])) << (8 * i);
  return v;
}

}  // namespace

void write_pair_input(const std::string& path, const PairInput& input) {
  const PairSample& s = input.sample;
  nlohmann::json tensors = nlohmann::json::object();
  std::string data;
  for (const Field& f : kFields) {
    const cv::Mat m = (s.*f.mat).isContinuous() ? s.*f.mat : (s.*f.mat).clone();
    const std::size_t bytes = m.total() * m.elemSize();
    tensors[f.name] = {{"type", m.type()},
                       {"rows", m.rows},
                       {"cols", m.cols},
                       {"offset", data.size()},
                       {"bytes", bytes}};
    data.append(reinterpret_cast<const char*>(m.data), bytes);
  }
  const nlohmann::json header = {{"version", kFormatVersion},
                                 {"from", input.from},
                                 {"to", input.to},
                                 {"step", input.step},
                                 {"path", to_string(input.path)},
                                 {"dt", s.dt},
                                 {"camera", camera_json(s.camera)},
                                 {"target", pose_json(s.target)},
                                 {"stage1", pose_json(s.stage1)},
                                 {"tensors", tensors},
                                 {"data_bytes", data.size()},
                                 {"data_fnv1a", hex(fnv1a(data.data(), data.size()))}};
  const std::string text = header.dump();
  const std::string temporary = path + ".part";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot write the cache file");
    out.write(kMagic, 8);
    put_u64(out, text.size());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) throw InputError(path, "cannot write the cache file");
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) throw InputError(path, "cannot write the cache file: " + ec.message());
}

PairInput read_pair_input(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the cache file");
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < 16 || std::memcmp(file.data(), kMagic, 8) != 0)
    throw InputError(path, "not a matchloc pair file (bad magic or truncated)");
  const std::uint64_t header_size = get_u64(file.data() + 8);
  if (header_size > file.size() - 16) throw InputError(path, "truncated header");
  PairInput input;
  try {
    const nlohmann::json h = nlohmann::json::parse(file.substr(16, header_size));
    if (h.at("version").get<int>() != kFormatVersion) throw std::runtime_error("another version");
    const std::size_t begin = 16 + header_size;
    const std::size_t data_bytes = h.at("data_bytes").get<std::size_t>();
    if (file.size() - begin != data_bytes)
      throw std::runtime_error("data is " + std::to_string(file.size() - begin) + " bytes, " +
                               std::to_string(data_bytes) + " expected (truncated?)");
    const char* data = file.data() + begin;
    if (hex(fnv1a(data, data_bytes)) != h.at("data_fnv1a").get<std::string>())
      throw std::runtime_error("the data's hash does not match");
    input.from = h.at("from").get<std::size_t>();
    input.to = h.at("to").get<std::size_t>();
    input.step = h.at("step").get<int>();
    input.path = parse_path(h.at("path").get<std::string>());
    PairSample& s = input.sample;
    s.dt = h.at("dt").get<double>();
    s.camera = camera_of(h.at("camera"));
    s.target = pose_of(h.at("target"));
    s.stage1 = pose_of(h.at("stage1"));
    for (const Field& f : kFields) {
      const nlohmann::json& t = h.at("tensors").at(f.name);
      const int type = t.at("type").get<int>(), rows = t.at("rows").get<int>(),
                cols = t.at("cols").get<int>();
      const std::size_t offset = t.at("offset").get<std::size_t>(),
                        bytes = t.at("bytes").get<std::size_t>();
      if (rows < 0 || cols < 0 || type < 0 || type > CV_64FC4)
        throw std::runtime_error(std::string(f.name) + ": bad shape or type");
      cv::Mat m(rows, cols, type);
      if (m.total() * m.elemSize() != bytes || offset > data_bytes || bytes > data_bytes - offset)
        throw std::runtime_error(std::string(f.name) + ": size disagrees with its shape");
      std::memcpy(m.data, data + offset, bytes);
      s.*f.mat = m;
    }
    validate(s, path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, std::string("corrupt pair file: ") + e.what());
  }
  return input;
}

nlohmann::json cache_key_json(const io::Sequence& sequence, const Matcher& matcher,
                              const OdometryOptions& odometry, const PairInputOptions& options,
                              const nlohmann::json& matcher_options) {
  RunRequest request;
  request.input = sequence.source;
  request.matcher = matcher.name();
  request.odometry = odometry;
  nlohmann::json config = run_config_json(request, matcher.weights_file());
  nlohmann::json frames = nlohmann::json::array();
  for (const io::Frame& f : sequence.frames) frames.push_back({f.name, f.timestamp});
  nlohmann::json stage1 = {{"revision", kStage1Revision}};
  // Everything that moves a stage-1 pose: the window's bundle adjustment and the scale carried
  // through it change the later pairs' poses too.
  for (const char* key : {"two_view", "heuristics", "scale", "bundle", "mount", "mask",
                          "gap_threshold_s", "window_frames"})
    if (config.contains(key)) stage1[key] = config[key];
  return {{"version", kFormatVersion},
          {"sequence",
           {{"source", sequence.source},
            {"id", sequence.id},
            {"camera", io::camera_json_text(sequence.camera)},  // its mount too
            {"frames", frames},
            {"ground_truth", sequence.ground_truth.has_value()}}},
          {"matcher",
           {{"name", matcher.name()},
            {"weights", config["matcher"]["weights"]},
            {"weights_sha256", config["matcher"]["weights_sha256"]},
            {"options", matcher_options}}},
          {"stage1", stage1},
          {"inputs", to_json(options)}};
}

std::string cache_key(const nlohmann::json& key_json) {
  const std::string text = key_json.dump();
  return hex(fnv1a(text.data(), text.size()));
}

CachedInputs load_or_build(const io::Sequence& sequence, const Matcher& matcher,
                           const OdometryOptions& odometry, const PairInputOptions& options,
                           const std::string& cache_dir, const InputProgress& progress,
                           const nlohmann::json& matcher_options) {
  options.validate();
  odometry.validate();
  const nlohmann::json key = cache_key_json(sequence, matcher, odometry, options, matcher_options);
  CachedInputs out;
  const fs::path dir = fs::path(cache_dir) / cache_key(key);
  out.dir = dir.string();
  const fs::path index = dir / "index.json";
  if (fs::exists(index)) {
    try {
      std::ifstream in(index);
      const nlohmann::json j = nlohmann::json::parse(in);
      std::ifstream key_in(dir / "key.json");
      if (nlohmann::json::parse(key_in) != key) throw InputError(index.string(), "another key");
      for (const auto& name : j.at("pairs"))
        out.pairs.push_back(read_pair_input((dir / name.get<std::string>()).string()));
      return out;
    } catch (const std::exception& e) {
      out.pairs.clear();
      out.warnings.push_back(std::string(e.what()) + " (the cached inputs are rebuilt)");
    }
  }
  PairInputs built = build_pair_inputs(sequence, matcher, odometry, options, progress);
  out.built = true;
  for (std::string& w : built.warnings) out.warnings.push_back(std::move(w));
  std::error_code ec;
  fs::remove(index, ec);
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "cannot create the cache folder: " + ec.message());
  {
    std::ofstream key_out(dir / "key.json");
    key_out << key.dump(2) << "\n";
    if (!key_out) throw InputError((dir / "key.json").string(), "cannot write");
  }
  nlohmann::json names = nlohmann::json::array();
  for (const PairInput& p : built.pairs) {
    const std::string name =
        "pair_" + std::to_string(p.from) + "_" + std::to_string(p.to) + ".mlpair";
    write_pair_input((dir / name).string(), p);
    names.push_back(name);
  }
  {
    const fs::path temporary = dir / "index.json.part";
    std::ofstream index_out(temporary);
    index_out << nlohmann::json{{"pairs", names}}.dump(2) << "\n";
    if (!index_out) throw InputError(index.string(), "cannot write");
    index_out.close();
    fs::rename(temporary, index, ec);
    if (ec) throw InputError(index.string(), "cannot write: " + ec.message());
  }
  out.pairs = std::move(built.pairs);
  return out;
}

}  // namespace matchloc::stage2
