#include <iostream>

#include "cli/commands.h"
#include "pipeline/progress.h"
#include "synth/synth.h"

namespace matchloc::cli {

void add_synth_flags(CLI::App& command, synth::SynthOptions& options) {
  command.add_option("--seed", options.seed, "Random seed; the same seed gives the same bytes")
      ->capture_default_str();
  command.add_option("--frames", options.frames, "Number of frames")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
}

void render_sequence(const std::string& out_dir, const synth::SynthOptions& options, bool quiet) {
  Progress progress("frames", static_cast<std::size_t>(options.frames), !quiet);
  synth::write_sequence(out_dir, options,
                        [&progress](std::size_t done, std::size_t) { progress.update(done); });
}

void add_synth_command(CLI::App& app) {
  auto options = std::make_shared<synth::SynthOptions>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* command = app.add_subcommand(
      "synth", "Render a low-frequency driving sequence with exact ground truth, depth and flow");
  command->add_option("--out", *out, "Output folder (generic folder format)")->required();
  add_synth_flags(*command, *options);
  command->add_flag("-q,--quiet", *quiet, "No progress on stderr");
  command->callback([=] {
    render_sequence(*out, *options, *quiet);
    std::cout << "wrote " << options->frames << " frames to " << *out << "\n";
  });
}

}  // namespace matchloc::cli
