// camera.json and the challenge's intrinsic_parameters.json.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "core/pose.h"
#include "io/sequence.h"
#include "io/text.h"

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

// mount[key] as three numbers, where it is there.
std::optional<Eigen::Vector3d> vector_at(const nlohmann::json& mount, const std::string& path,
                                         const char* key) {
  const auto it = mount.find(key);
  if (it == mount.end()) return std::nullopt;
  if (!it->is_array() || it->size() != 3 ||
      !std::all_of(it->begin(), it->end(), [](const auto& v) { return v.is_number(); }))
    throw InputError(path, std::string("'mount.") + key + "' must be an array of three numbers");
  return Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
}

// "mount": {"height_m": 1.65, "down": [0, 1, 0], "reference_from_camera_deg": [0.38, 0, 0]};
// down defaults to +y, the reference rotation (a rotation vector in degrees) to none.
CameraMount read_mount(const nlohmann::json& json, const std::string& path) {
  if (!json.is_object()) throw InputError(path, "'mount' must be an object with height_m");
  CameraMount mount;
  const std::optional<double> height = number_at(json, path, {"height_m"});
  if (!height) throw InputError(path, "'mount' needs 'height_m' (metres above the road)");
  mount.height_m = *height;
  if (const auto down = vector_at(json, path, "down")) mount.down = *down;
  if (const auto reference = vector_at(json, path, "reference_from_camera_deg"))
    mount.reference_from_camera = *reference * (kPi / 180);
  return mount;
}

constexpr std::array<const char*, 5> kDistortionKeys = {"k1", "k2", "p1", "p2", "k3"};

}  // namespace

Camera read_camera_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open camera file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_camera_json(text, path);
}

Camera parse_camera_json(const std::string& text, const std::string& path) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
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
  if (const auto it = json.find("mount"); it != json.end()) camera.mount = read_mount(*it, path);
  camera.validate(path);
  return camera;
}

std::string camera_json_text(const Camera& camera) {
  nlohmann::json json = {
      {"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy}};
  for (std::size_t i = 0; i < kDistortionKeys.size(); ++i)
    json[kDistortionKeys[i]] = camera.dist[i];
  if (camera.width > 0 && camera.height > 0) {
    json["width"] = camera.width;
    json["height"] = camera.height;
  }
  if (camera.mount) {
    const Eigen::Vector3d& d = camera.mount->down;
    json["mount"] = {{"height_m", camera.mount->height_m}, {"down", {d.x(), d.y(), d.z()}}};
    if (!camera.mount->reference_from_camera.isZero(0)) {
      const Eigen::Vector3d r = camera.mount->reference_from_camera * (180 / kPi);
      json["mount"]["reference_from_camera_deg"] = {r.x(), r.y(), r.z()};
    }
  }
  return json.dump(2) + '\n';
}

void write_camera_json(const std::string& path, const Camera& camera) {
  std::ofstream out(path);
  out << camera_json_text(camera);
  if (!out) throw InputError(path, "cannot write camera file");
}

Camera parse_camera_flag(const std::string& text) {
  if (std::filesystem::path(text).extension() == ".json") return read_camera_json(text);
  const std::vector<std::string_view> fields = split(text, ',');
  if (fields.size() != 4 && fields.size() != 9) {
    throw InputError("--camera", "'" + text +
                                     "' must be fx,fy,cx,cy or fx,fy,cx,cy,k1,k2,p1,p2,k3 (" +
                                     std::to_string(fields.size()) + " values given)");
  }
  std::vector<double> values;
  for (const std::string_view field : fields) values.push_back(parse_number(field, "--camera", ""));
  Camera camera;
  camera.fx = values[0];
  camera.fy = values[1];
  camera.cx = values[2];
  camera.cy = values[3];
  for (std::size_t i = 4; i < values.size(); ++i) camera.dist[i - 4] = values[i];
  camera.validate("--camera");
  return camera;
}

std::string to_string(const Camera& camera) {
  std::string text = format_number(camera.fx) + "," + format_number(camera.fy) + "," +
                     format_number(camera.cx) + "," + format_number(camera.cy);
  for (const double d : camera.dist) text += "," + format_number(d);
  return text;
}

std::string find_camera_file(const std::string& dir) {
  for (const char* name : {"camera.json", "intrinsic_parameters.json"}) {
    const auto candidate = std::filesystem::path(dir) / name;
    if (std::filesystem::is_regular_file(candidate)) return candidate.string();
  }
  throw InputError(dir, "no camera file: looked for camera.json and intrinsic_parameters.json");
}

}  // namespace matchloc::io
