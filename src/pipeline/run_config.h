// pipeline: a run's whole configuration as JSON (OUT/config.json), read back by
// `matchloc run --config FILE` so that any run can be repeated exactly.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/run_output.h"

namespace matchloc {

// Every option of the request: input and how it is read, the matcher with its weights file and
// that file's SHA-256, device, the two-view, heuristic and mask options, the outputs (the
// trajectory's format, whether the matches are drawn).
// `weights_file`: the file the matcher actually loaded (empty for the classical matchers).
nlohmann::json run_config_json(const RunRequest& request, const std::string& weights_file);

// The request a config.json describes (the output folder and quiet flag are not part of it).
// Keys left out keep their defaults; an unknown key, a value of the wrong type or out of range is
// an InputError naming the file and the key. A weights SHA-256 that no longer matches its file
// is an InputError too: the run could not be repeated.
RunRequest read_run_config(const std::string& path);
// The same from parsed JSON, `where` naming its source in errors (e.g. a model's refiner.json,
// which records the stage-1 run its refiner was trained behind).
RunRequest run_config_from_json(const nlohmann::json& root, const std::string& where);

// MODEL/refiner.json: the file that describes a trained refiner (stage2/refine) and whose
// SHA-256 config.json records.
std::string refiner_description_file(const std::string& model_dir);

}  // namespace matchloc
