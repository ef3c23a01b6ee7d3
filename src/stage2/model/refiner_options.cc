#include "stage2/model/refiner_options.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace matchloc::stage2 {
namespace {

const char* const kWhere = "refiner options";

bool is_resnet(const std::string& encoder) { return encoder.rfind("resnet", 0) == 0; }

}  // namespace

const std::vector<std::string>& known_encoder_names() {
  static const std::vector<std::string> names = {"resnet18", "resnet34", "efficientnet-b0"};
  return names;
}

std::string known_encoder_names_text() {
  std::string text;
  for (const auto& name : known_encoder_names()) text += (text.empty() ? "" : ", ") + name;
  return text;
}

void RefinerOptions::validate() const {
  const auto& names = known_encoder_names();
  if (std::find(names.begin(), names.end(), encoder) == names.end())
    throw InputError(
        kWhere, "encoder '" + encoder + "' is unknown (known: " + known_encoder_names_text() + ")");
  if (in_channels < 1) throw InputError(kWhere, "in_channels must be at least 1");
  if (image_channels < 1 || 2 * image_channels > in_channels)
    throw InputError(kWhere,
                     "image_channels must be at least 1 and two images must fit in "
                     "in_channels (" +
                         std::to_string(in_channels) + ")");
  if (stage1_pose_to_head && !use_stage1_pose)
    throw InputError(kWhere, "stage1_pose_to_head needs use_stage1_pose");
  for (int width : head_hidden)
    if (width < 1) throw InputError(kWhere, "head_hidden widths must be at least 1");
  if (encoder_init != "scratch" && encoder_init != "loftr")
    throw InputError(kWhere,
                     "encoder_init '" + encoder_init + "' is unknown (known: scratch, loftr)");
  if (encoder_init == "loftr" && !is_resnet(encoder))
    throw InputError(kWhere, "encoder_init 'loftr' needs a ResNet encoder, not '" + encoder + "'");
  if (encoder_init == "loftr" && encoder_init_weights.empty())
    throw InputError(kWhere, "encoder_init 'loftr' needs encoder_init_weights (a file)");
  if (!(stochastic_depth >= 0.0 && stochastic_depth < 1.0))
    throw InputError(kWhere, "stochastic_depth must be in [0, 1)");
}

std::string RefinerOptions::to_json() const {
  const nlohmann::json json = {{"encoder", encoder},
                               {"in_channels", in_channels},
                               {"image_channels", image_channels},
                               {"use_stage1_pose", use_stage1_pose},
                               {"stage1_pose_to_head", stage1_pose_to_head},
                               {"log_scalar_part", log_scalar_part},
                               {"head_hidden", head_hidden},
                               {"encoder_init", encoder_init},
                               {"encoder_init_weights", encoder_init_weights},
                               {"stochastic_depth", stochastic_depth}};
  return json.dump(2);
}

RefinerOptions RefinerOptions::from_json(const std::string& text, const std::string& where) {
  RefinerOptions options;
  try {
    const nlohmann::json json = nlohmann::json::parse(text);
    if (!json.is_object()) throw InputError(where, "refiner options are not a JSON object");
    for (const auto& [key, value] : json.items()) {
      if (key == "encoder")
        options.encoder = value.get<std::string>();
      else if (key == "in_channels")
        options.in_channels = value.get<int>();
      else if (key == "image_channels")
        options.image_channels = value.get<int>();
      else if (key == "use_stage1_pose")
        options.use_stage1_pose = value.get<bool>();
      else if (key == "stage1_pose_to_head")
        options.stage1_pose_to_head = value.get<bool>();
      else if (key == "log_scalar_part")
        options.log_scalar_part = value.get<bool>();
      else if (key == "head_hidden")
        options.head_hidden = value.get<std::vector<int>>();
      else if (key == "encoder_init")
        options.encoder_init = value.get<std::string>();
      else if (key == "encoder_init_weights")
        options.encoder_init_weights = value.get<std::string>();
      else if (key == "stochastic_depth")
        options.stochastic_depth = value.get<double>();
      else
        throw InputError(where, "unknown refiner option '" + key + "'");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("refiner options: ") + e.what());
  }
  try {
    options.validate();
  } catch (const InputError& e) {
    throw InputError(where, e.what());
  }
  return options;
}

void PoseLossOptions::validate() const {
  if (!(beta >= 0.0)) throw InputError("pose loss options", "beta must be >= 0");
  if (!(eps > 0.0 && eps < 1.0)) throw InputError("pose loss options", "eps must be in (0, 1)");
  if (!(relative_floor_m > 0.0))
    throw InputError("pose loss options", "relative_floor_m must be positive");
}

}  // namespace matchloc::stage2
