#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <optional>
#include <random>
#include <regex>

#include "cli/commands.h"
#include "core/error.h"
#include "io/sequence.h"
#include "pipeline/run_config.h"
#include "stage2/refine/refiner_library.h"
#include "stage2/refine/refiner_model.h"

namespace matchloc::cli {
namespace {

namespace fs = std::filesystem;

struct TrainFlags {
  std::vector<std::string> train, val;
  std::string preset = "quick";
  std::string cache = "matchloc-cache";
  int ensemble = 1;
  uint64_t seed = 0;
  bool resume = false;
  int epochs = 0;            // 0: the preset's
  double learning_rate = 0;  // 0: the preset's
  bool no_augment = false;
  bool absolute_loss = false;
  bool second_stage_only = false;
  std::string encoder;
  stage2::PairInputOptions inputs;  // the given ones replace the preset's
  std::string size;
};

double parse_positive(const std::string& text, const std::string& spec, const char* problem) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value) || !(value > 0)) throw InputError(spec, problem);
  return value;
}

// "PATH[@frames=A:B][@every=N][@camera-height=H]": the input read as `run` reads it, only frames
// A:B, with @every=N each of its N phases as a sequence of its own (all the pairs N frames apart),
// and with @camera-height=H its camera H metres above the road (over camera.json's mount), so
// that inputs from different vehicles train one ground-plane stage 1.
std::vector<io::Sequence> read_training_input(const std::string& spec, io::ReadOptions read) {
  static const std::regex suffix("@(frames|every|camera-height)=([^@]*)$");
  std::string path = spec;
  int every = 0;
  std::optional<double> camera_height;
  std::smatch m;
  while (std::regex_search(path, m, suffix)) {
    if (m[1] == "frames") {
      read.frames = io::parse_frame_range(m[2], spec);
    } else if (m[1] == "camera-height") {
      camera_height = parse_positive(m[2], spec, "@camera-height= needs a height in metres");
    } else {
      try {
        every = std::stoi(m[2]);
      } catch (const std::exception&) {
        every = 0;
      }
      if (every < 1) throw InputError(spec, "@every= needs a positive number of frames");
    }
    path = path.substr(0, static_cast<std::size_t>(m.position(0)));
  }
  std::vector<io::Sequence> out;
  for (int phase = 0; phase < std::max(every, 1); ++phase) {
    if (every > 0) {
      read.every = every;
      read.phase = phase;
    }
    for (io::Sequence& s : io::read_sequences(path, read)) {
      if (!s.ground_truth) throw InputError(path, "has no ground truth: training needs it");
      if (every > 0) s.id += "@every=" + std::to_string(every) + "@phase=" + std::to_string(phase);
      if (camera_height) {
        CameraMount mount = s.camera.mount.value_or(CameraMount{});
        mount.height_m = *camera_height;
        s.camera.mount = mount;
      }
      out.push_back(std::move(s));
    }
  }
  return out;
}

// Path length over time of the sequences' ground truth (m/s): the speed prior a refiner trained
// on them is compared with, and the stage-1 speed it refines by default.
double mean_speed(const std::vector<io::Sequence>& sequences) {
  double length = 0, duration = 0;
  for (const io::Sequence& s : sequences)
    for (std::size_t i = 1; i < s.frames.size(); ++i) {
      length += ((*s.ground_truth)[i].t - (*s.ground_truth)[i - 1].t).norm();
      duration += s.frames[i].timestamp - s.frames[i - 1].timestamp;
    }
  if (!(duration > 0)) throw InputError("--train", "the training sequences span no time");
  return length / duration;
}

// Without --val: whole sequences held back, chosen by the seed.
std::vector<io::Sequence> hold_back(std::vector<io::Sequence>& train, double share, uint64_t seed) {
  if (train.size() < 2 || share <= 0) return {};
  const std::size_t count = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(share * static_cast<double>(train.size()))));
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(seed));
  order.resize(std::min(count, train.size() - 1));
  std::sort(order.begin(), order.end());
  std::vector<io::Sequence> val, kept;
  for (std::size_t i = 0; i < train.size(); ++i)
    (std::binary_search(order.begin(), order.end(), i) ? val : kept).push_back(std::move(train[i]));
  train = std::move(kept);
  return val;
}

std::vector<stage2::PairSample> samples_of(const std::vector<io::Sequence>& sequences,
                                           const Matcher& matcher, const RunRequest& request,
                                           const stage2::PairInputOptions& inputs,
                                           const std::string& cache, nlohmann::json& record) {
  std::vector<stage2::PairSample> samples;
  for (const io::Sequence& sequence : sequences) {
    stage2::CachedInputs cached = cached_inputs(sequence, matcher, request, inputs, cache);
    for (stage2::PairInput& pair : cached.pairs) samples.push_back(std::move(pair.sample));
    record.push_back({{"id", sequence.id},
                      {"source", sequence.source},
                      {"pairs", cached.pairs.size()},
                      {"inputs", cached.dir}});
  }
  return samples;
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto request = std::make_shared<RunRequest>();
  auto flags = std::make_shared<RunFlags>();
  auto train = std::make_shared<TrainFlags>();
  CLI::App* command = app.add_subcommand(
      "train", "Train the stage-2 refiner on sequences with ground truth (writes MODEL/)");
  command
      ->add_option("--train", train->train,
                   "Training input, as run reads it; PATH@frames=A:B takes frames A:B, "
                   "PATH@every=N each of its N phases, PATH@camera-height=H puts its camera H m "
                   "above the road")
      ->required();
  command->add_option("--val", train->val,
                      "Validation input (default: a share of the training sequences)");
  command->add_option("-o,--out", request->out_dir, "Model folder")->required();
  command->add_option("--preset", train->preset, "quick (2 cores, ~20 min), full, smoke")
      ->capture_default_str();
  command->add_option("--ensemble", train->ensemble, "Members (seeds seed, seed+1, ...)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--seed", train->seed, "Random seed")->capture_default_str();
  command->add_flag("--resume", train->resume, "Continue an interrupted training in MODEL/");
  command->add_option("--cache", train->cache, "Folder of the cached inputs (matchloc features)")
      ->capture_default_str();
  command->add_option("--epochs", train->epochs, "Epochs (default: the preset's)")
      ->check(CLI::PositiveNumber);
  command->add_option("--lr", train->learning_rate, "Peak learning rate (default: the preset's)")
      ->check(CLI::PositiveNumber);
  command->add_option("--encoder", train->encoder,
                      "resnet18, resnet34, efficientnet-b0 (default: the preset's)");
  command->add_flag("--no-augment", train->no_augment, "Train without augmentations");
  command->add_flag("--absolute-loss", train->absolute_loss,
                    "The translation's loss in metres, as the paper (default: relative to the "
                    "true length, at least 1 m)");
  add_input_flags(*command, train->inputs, train->size);
  command->add_flag("--second-stage-only", train->second_stage_only,
                    "The network alone: no stage-1 pose in or added to its output");
  command->add_option("--format", flags->format, "Input format: auto, folder, kitti, tum, aisg")
      ->capture_default_str();
  command->add_option("--frames", flags->frames,
                      "Only frames A:B of every input (B excluded; @frames= overrides)");
  add_run_flags(*command, *request, *flags);
  command->callback([command, request, flags, train] {
    const auto given = [&command](const char* name) { return command->count(name) > 0; };
    const bool speed_given = given("--speed") || given("--scale-source");
    parse_run_flags(*command, *flags, *request);
    stage2::TrainPreset preset = stage2::train_preset(train->preset);
    if (train->epochs > 0) preset.epochs = train->epochs;
    if (train->learning_rate > 0) preset.learning_rate = train->learning_rate;
    if (!train->encoder.empty()) preset.encoder = train->encoder;
    if (train->no_augment) preset.augment = false;
    if (train->absolute_loss) preset.relative_translation = false;
    if (train->second_stage_only) preset.use_stage1_pose = false;
    if (given("--depth")) preset.inputs.depth = train->inputs.depth;
    if (given("--flow")) preset.inputs.flow = train->inputs.flow;
    if (given("--steps")) preset.inputs.steps = train->inputs.steps;
    if (given("--size")) preset.inputs.size = parse_size(train->size);
    preset.validate();
    // Before the long work: the library must be there.
    const stage2::RefinerRegistry& registry = stage2::refiner_registry("train");

    std::vector<io::Sequence> train_sequences, val_sequences;
    for (const std::string& spec : train->train)
      for (io::Sequence& s : read_training_input(spec, request->read))
        train_sequences.push_back(std::move(s));
    for (const std::string& spec : train->val)
      for (io::Sequence& s : read_training_input(spec, request->read))
        val_sequences.push_back(std::move(s));
    if (train->val.empty())
      val_sequences = hold_back(train_sequences, preset.val_share, train->seed);

    // The stage-1 translation the refiner corrects: by default the training data's mean speed.
    const double speed = mean_speed(train_sequences);
    if (!speed_given) {
      request->odometry.heuristics.scale_source = ScaleSource::speed;
      request->odometry.heuristics.speed_mps = speed;
    }
    request->odometry.validate();
    std::cerr << "train: " << train_sequences.size() << " sequences, " << val_sequences.size()
              << " for validation; mean speed " << speed << " m/s; stage 1 " << request->matcher
              << " with " << to_string(request->odometry.heuristics.scale_source) << " scale\n";

    const std::unique_ptr<Matcher> matcher =
        make_matcher(request->matcher, request->matcher_options);
    nlohmann::json record = {
        {"preset", preset.name},         {"encoder", preset.encoder},
        {"epochs", preset.epochs},       {"learning_rate", preset.learning_rate},
        {"augment", preset.augment},     {"use_stage1_pose", preset.use_stage1_pose},
        {"beta", preset.beta},           {"relative_translation", preset.relative_translation},
        {"ensemble", train->ensemble},   {"seed", train->seed},
        {"mean_speed_mps", speed},       {"train", nlohmann::json::array()},
        {"val", nlohmann::json::array()}};
    stage2::TrainJob job;
    job.train = samples_of(train_sequences, *matcher, *request, preset.inputs, train->cache,
                           record["train"]);
    job.val =
        samples_of(val_sequences, *matcher, *request, preset.inputs, train->cache, record["val"]);
    job.preset = preset;
    job.ensemble = train->ensemble;
    job.seed = train->seed;
    job.resume = train->resume;
    job.device = request->matcher_options.device;
    job.out_dir = request->out_dir;
    job.progress = !request->quiet;
    fs::create_directories(request->out_dir);
    const stage2::TrainSummary summary = registry.train(job);
    if (!summary.completed) throw std::runtime_error("training stopped before its last epoch");

    RunRequest stage1 = *request;
    stage1.input.clear();
    stage1.read = {};
    stage2::RefinerDescription description;
    description.stage1 = run_config_json(stage1, matcher->weights_file());
    description.inputs = preset.inputs;
    description.model = summary.model;
    for (const std::string& file : summary.weight_files) description.weights.emplace_back(file, "");
    record["final_train_loss"] = summary.final_train_loss;
    record["best_val_loss"] = summary.best_val_loss;
    description.training = record;
    stage2::write_refiner_description(request->out_dir, std::move(description));
    std::cout << "trained on " << job.train.size() << " pairs (" << job.val.size()
              << " for validation); wrote " << refiner_description_file(request->out_dir) << "\n";
  });
}

}  // namespace matchloc::cli
