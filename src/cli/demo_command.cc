#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "synth/synth.h"

namespace matchloc::cli {

void add_demo_command(CLI::App& app) {
  auto synth_options = std::make_shared<synth::SynthOptions>();
  // Depth and flow are for training the refiner; the demo does not need them (flow alone is
  // ~2.4 MB a frame).
  synth_options->write_depth = false;
  synth_options->write_flow = false;
  auto request = std::make_shared<RunRequest>();
  auto flags = std::make_shared<RunFlags>();
  auto out = std::make_shared<std::string>("matchloc-demo");
  CLI::App* command = app.add_subcommand(
      "demo", "Render a synthetic sequence, estimate its trajectory and evaluate it");
  command->add_option("--out", *out, "Output folder")->capture_default_str();
  add_synth_flags(*command, *synth_options);
  add_run_flags(*command, *request, *flags);
  command->callback([=] {
    const std::filesystem::path root(*out);
    const std::string sequence_dir = (root / "sequence").string();
    std::cout << "1/2 rendering " << synth_options->frames << " frames into " << sequence_dir
              << std::endl;
    render_sequence(sequence_dir, *synth_options, request->quiet);
    std::cout << "2/2 estimating the trajectory with " << request->matcher << std::endl;
    parse_run_flags(*command, *flags, *request);
    request->input = sequence_dir;
    request->out_dir = (root / "run").string();
    run_and_print(*request);
  });
}

}  // namespace matchloc::cli
