#include "stage2/refine/refiner_model.h"

#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.h"
#include "io/sha256.h"
#include "pipeline/run_config.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "matchloc-refiner/1";

// Every key of `object` must be one of `known` (so that a misspelt key is not silently ignored).
void check_keys(const json& object, const std::set<std::string>& known, const std::string& where,
                const std::string& path) {
  if (!object.is_object()) throw InputError(where, "'" + path + "' must be a JSON object");
  for (const auto& item : object.items())
    if (!known.count(item.key()))
      throw InputError(where, "'" + path + item.key() + "' is not a known key");
}

DensifyOptions densify_from_json(const json& j, const std::string& where, const std::string& path) {
  check_keys(j, {"cell_px", "smooth_cells", "max_distance_px"}, where, path);
  DensifyOptions d;
  d.cell_px = j.at("cell_px").get<int>();
  d.smooth_cells = j.at("smooth_cells").get<double>();
  d.max_distance_px = j.at("max_distance_px").get<double>();
  return d;
}

}  // namespace

PairInputOptions pair_input_options_from_json(const json& j, const std::string& where) {
  PairInputOptions o;
  try {
    check_keys(j, {"depth", "flow", "size", "steps", "triangulation", "flow_densify"}, where,
               "inputs.");
    o.depth = j.at("depth").get<std::string>();
    o.flow = j.at("flow").get<std::string>();
    const auto size = j.at("size").get<std::vector<int>>();
    if (size.size() != 2) throw InputError(where, "'inputs.size' must be [width, height]");
    o.size = {size[0], size[1]};
    o.steps = j.at("steps").get<std::vector<int>>();
    const json& t = j.at("triangulation");
    check_keys(t, {"max_reprojection_px", "min_parallax_deg", "densify"}, where,
               "inputs.triangulation.");
    o.triangulation.points.max_reprojection_px = t.at("max_reprojection_px").get<double>();
    o.triangulation.points.min_parallax_deg = t.at("min_parallax_deg").get<double>();
    o.triangulation.densify =
        densify_from_json(t.at("densify"), where, "inputs.triangulation.densify.");
    o.flow_densify = densify_from_json(j.at("flow_densify"), where, "inputs.flow_densify.");
  } catch (const json::exception& e) {
    throw InputError(where, std::string("the refiner's inputs: ") + e.what());
  }
  try {
    o.validate();
  } catch (const InputError& e) {
    throw InputError(where, e.what());
  }
  return o;
}

void write_refiner_description(const std::string& dir, RefinerDescription d) {
  json weights = json::array();
  for (auto& [file, sha256] : d.weights) {
    sha256 = io::sha256_of_file((fs::path(dir) / file).string());
    weights.push_back({{"file", file}, {"sha256", sha256}});
  }
  const json root = {{"format", kFormat},           {"model", d.model},   {"weights", weights},
                     {"inputs", to_json(d.inputs)}, {"stage1", d.stage1}, {"training", d.training}};
  const std::string path = refiner_description_file(dir);
  std::ofstream out(path);
  out << root.dump(2) << "\n";
  if (!out) throw InputError(path, "cannot be written");
}

RefinerDescription read_refiner_description(const std::string& dir) {
  const std::string path = refiner_description_file(dir);
  std::ifstream in(path);
  if (!in)
    throw InputError(path, "cannot be read: is '" + dir + "' a model that matchloc train wrote?");
  RefinerDescription d;
  try {
    const json root = json::parse(in);
    check_keys(root, {"format", "model", "weights", "inputs", "stage1", "training"}, path, "");
    if (root.at("format").get<std::string>() != kFormat)
      throw InputError(path, "'format' is not " + std::string(kFormat));
    d.model = root.at("model").get<std::string>();
    for (const json& w : root.at("weights")) {
      check_keys(w, {"file", "sha256"}, path, "weights[].");
      d.weights.emplace_back(w.at("file").get<std::string>(), w.at("sha256").get<std::string>());
    }
    d.inputs = pair_input_options_from_json(root.at("inputs"), path);
    d.stage1 = root.at("stage1");
    d.training = root.at("training");
  } catch (const json::exception& e) {
    throw InputError(path, std::string("is not a refiner description: ") + e.what());
  }
  for (const auto& [file, sha256] : d.weights) {
    const std::string weights = (fs::path(dir) / file).string();
    if (!fs::exists(weights)) throw InputError(path, "names '" + file + "', which is missing");
    if (io::sha256_of_file(weights) != sha256)
      throw InputError(path, "'" + file + "' no longer has the SHA-256 " + sha256);
  }
  return d;
}

}  // namespace matchloc::stage2
