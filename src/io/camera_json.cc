// camera.json and the challenge's intrinsic_parameters.json.
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "io/sequence.h"

namespace matchloc::io {
namespace {

// The first of `keys` that is present (the challenge spells the principal point Cx, Cy).
std::optional<double> number_at(const nlohmann::json& json, const std::string& path,
                                std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    const auto it = json.find(key);
    if (it == json.end()) continue;
    if (!it->is_number()) throw InputError(path, std::string("'") + key + "' must be a number");
    return it->get<double>();
  }
  return std::nullopt;
}

double required_number(const nlohmann::json& json, const std::string& path,
                       std::initializer_list<const char*> keys) {
  if (auto value = number_at(json, path, keys)) return *value;
  throw InputError(
      path, std::string("missing '") + *keys.begin() + "' (camera files need fx, fy, cx, cy)");
}

int optional_size(const nlohmann::json& json, const std::string& path, const char* key) {
  const auto it = json.find(key);
  if (it == json.end()) return 0;
  const long long value = it->is_number_integer() ? it->get<long long>() : 0;
  if (value <= 0 || value > std::numeric_limits<int>::max()) {
    throw InputError(path, std::string("'") + key + "' must be a positive integer (pixels)");
  }
  return static_cast<int>(value);
}

constexpr std::array<const char*, 5> kDistortionKeys = {"k1", "k2", "p1", "p2", "k3"};

}  // namespace

Camera read_camera_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open camera file");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // syntax errors, number overflow
    throw InputError(path, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!json.is_object()) throw InputError(path, "expected a JSON object with fx, fy, cx, cy");

  Camera camera;
  camera.fx = required_number(json, path, {"fx"});
  camera.fy = required_number(json, path, {"fy"});
  camera.cx = required_number(json, path, {"cx", "Cx"});
  camera.cy = required_number(json, path, {"cy", "Cy"});
  for (std::size_t i = 0; i < kDistortionKeys.size(); ++i) {
    camera.dist[i] = number_at(json, path, {kDistortionKeys[i]}).value_or(0.0);
  }
  camera.width = optional_size(json, path, "width");
  camera.height = optional_size(json, path, "height");
  camera.validate(path);
  return camera;
}

void write_camera_json(const std::string& path, const Camera& camera) {
  nlohmann::json json = {
      {"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy}};
  for (std::size_t i = 0; i < kDistortionKeys.size(); ++i)
    json[kDistortionKeys[i]] = camera.dist[i];
  if (camera.width > 0 && camera.height > 0) {
    json["width"] = camera.width;
    json["height"] = camera.height;
  }
  std::ofstream out(path);
  out << json.dump(2) << '\n';
  if (!out) throw InputError(path, "cannot write camera file");
}

std::string find_camera_file(const std::string& dir) {
  for (const char* name : {"camera.json", "intrinsic_parameters.json"}) {
    const auto candidate = std::filesystem::path(dir) / name;
    if (std::filesystem::is_regular_file(candidate)) return candidate.string();
  }
  throw InputError(dir, "no camera file: looked for camera.json and intrinsic_parameters.json");
}

}  // namespace matchloc::io
