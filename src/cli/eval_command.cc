#include <iostream>

#include "cli/commands.h"
#include "eval/report.h"

namespace matchloc::cli {

void add_eval_command(CLI::App& app) {
  auto options = std::make_shared<eval::EvalOptions>();
  auto gt = std::make_shared<std::string>();
  auto pred = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* command =
      app.add_subcommand("eval", "Challenge metric (R_r, R_t) and evo's APE/RPE of a trajectory");
  command->add_option("--gt", *gt, "Ground truth: TUM, KITTI or challenge CSV")->required();
  command->add_option("--pred", *pred, "Estimate, same choice of formats")->required();
  command->add_flag("--json", *json, "Print JSON instead of a table");
  command->callback([=] {
    const eval::EvalReport report = eval::evaluate_files(*gt, *pred, *options);
    if (*json) {
      std::cout << eval::to_json(report).dump(2) << "\n";
    } else {
      std::cout << eval::format_table(report) << "\n";
    }
  });
}

}  // namespace matchloc::cli
