#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "core/error.h"
#include "io/sequence.h"
#include "pipeline/progress.h"
#include "stage2/inputs/cache.h"

namespace matchloc::cli {
namespace {

struct FeatureFlags {
  std::string size = "416x128";
  std::string cache = "matchloc-cache";
};

}  // namespace

cv::Size parse_size(const std::string& text) {
  int width = 0, height = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> width >> x >> height) || x != 'x' || width < 32 || height < 32 || !in.eof())
    throw InputError("--size", "'" + text + "' is not WIDTHxHEIGHT of at least 32x32");
  return {width, height};
}

void add_input_flags(CLI::App& command, stage2::PairInputOptions& inputs, std::string& size) {
  command.add_option("--depth", inputs.depth, "Depth source: none, triangulated, midas")
      ->capture_default_str();
  command.add_option("--flow", inputs.flow, "Flow source: matches, dis, raft")
      ->capture_default_str();
  command.add_option("--size", size, "Network input size WIDTHxHEIGHT")->capture_default_str();
  command
      .add_option("--steps", inputs.steps,
                  "Pairs i -> i+k for each k (train: default the preset's)")
      ->delimiter(',')
      ->capture_default_str();
}

stage2::CachedInputs cached_inputs(const io::Sequence& sequence, const Matcher& matcher,
                                   const RunRequest& request,
                                   const stage2::PairInputOptions& inputs,
                                   const std::string& cache_dir) {
  Progress progress("pairs " + sequence.id, sequence.frames.size() - 1, !request.quiet);
  stage2::CachedInputs cached =
      stage2::load_or_build(sequence, matcher, request.odometry, inputs, cache_dir,
                            [&progress](std::size_t done, std::size_t) { progress.update(done); });
  progress.finish();
  for (const std::string& warning : cached.warnings) std::cerr << "warning: " << warning << "\n";
  return cached;
}

void add_features_command(CLI::App& app) {
  auto request = std::make_shared<RunRequest>();
  auto flags = std::make_shared<RunFlags>();
  auto feature_flags = std::make_shared<FeatureFlags>();
  auto inputs = std::make_shared<stage2::PairInputOptions>();
  CLI::App* command = app.add_subcommand(
      "features",
      "Compute the refiner's inputs of every pair (stage 1, depths, flow), cached on disk");
  command
      ->add_option("input", request->input, "Folder, KITTI sequence, TUM folder or challenge CSV")
      ->required();
  command->add_option("--format", flags->format, "Input format: auto, folder, kitti, tum, aisg")
      ->capture_default_str();
  command->add_option("--frames", flags->frames,
                      "Only frames A:B of the input (B excluded; either end may be left out)");
  add_source_flags(*command, *request, *flags);
  command->add_option("--cache", feature_flags->cache, "Cache folder")->capture_default_str();
  add_input_flags(*command, *inputs, feature_flags->size);
  add_run_flags(*command, *request, *flags);
  command->callback([command, request, flags, feature_flags, inputs] {
    parse_run_flags(*command, *flags, *request);
    inputs->size = parse_size(feature_flags->size);
    inputs->validate();
    const std::unique_ptr<Matcher> matcher =
        make_matcher(request->matcher, request->matcher_options);
    const std::vector<io::Sequence> sequences = io::read_sequences(request->input, request->read);
    for (const io::Sequence& sequence : sequences) {
      const stage2::CachedInputs cached =
          cached_inputs(sequence, *matcher, *request, *inputs, feature_flags->cache);
      std::cout << sequence.id << ": " << cached.pairs.size() << " pairs "
                << (cached.built ? "computed into " : "read from ") << cached.dir << "\n";
    }
  });
}

}  // namespace matchloc::cli
