// stage2/refine: a trained refiner's folder as `matchloc train -o MODEL` writes it: the
// trainer's files (one member's .safetensors or ensemble.json with member-k/) and
// MODEL/refiner.json, which says what the model expects: the stage-1 run it was trained behind
// (matcher, weights, scale source and speed: `run --refiner` uses them unless told otherwise),
// its inputs (depth and flow sources, size), its weight files with their SHA-256 and what it was
// trained on.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "stage2/inputs/pair_inputs.h"

namespace matchloc::stage2 {

struct RefinerDescription {
  nlohmann::json stage1;    // run_config_json of the stage-1 run (pipeline/run_config.h)
  PairInputOptions inputs;  // how its inputs were made
  std::string model;        // relative to the folder: what RefinerRegistry::load reads
  std::vector<std::pair<std::string, std::string>> weights;  // relative file, SHA-256
  nlohmann::json training;  // free-form record: sequences, preset, seed, mean speed, pairs
};

// Writes dir/refiner.json (weights' SHA-256 computed here from the files).
void write_refiner_description(const std::string& dir, RefinerDescription description);
// InputError naming the file: missing, malformed, unknown keys, a weight file missing or whose
// SHA-256 changed.
RefinerDescription read_refiner_description(const std::string& dir);

// PairInputOptions from to_json's output; InputError(where, key) for unknown keys or values.
PairInputOptions pair_input_options_from_json(const nlohmann::json& json, const std::string& where);

}  // namespace matchloc::stage2
