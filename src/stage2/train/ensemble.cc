#include "stage2/train/ensemble.h"

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "stage2/model/quaternion.h"
#include "stage2/train/trainer.h"

namespace matchloc::stage2 {

namespace fs = std::filesystem;

Eigen::Vector4d average_quaternions(const std::vector<Eigen::Vector4d>& quaternions,
                                    const std::vector<double>& weights) {
  if (quaternions.empty()) throw InputError("quaternion average", "no quaternions");
  if (!weights.empty() && weights.size() != quaternions.size())
    throw InputError("quaternion average", "as many weights as quaternions needed");
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < quaternions.size(); ++i) {
    const Eigen::Vector4d q = quaternions[i].normalized();
    M += (weights.empty() ? 1.0 : weights[i]) * q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(M);
  Eigen::Vector4d mean = solver.eigenvectors().col(3);  // eigenvalues ascending
  if (mean.dot(quaternions.front()) < 0) mean = -mean;
  return mean.normalized();
}

namespace {

// Input options of a member file without input_options.json beside it: from its channels.
InputOptions derived_input(const RefinerOptions& r) {
  InputOptions o;
  o.color = r.image_channels == 3;
  o.flow_validity_channel = true;
  if (r.in_channels != input_channels(o)) o.flow_validity_channel = false;
  return o;
}

}  // namespace

RefinerModel RefinerModel::load(const std::string& path, const std::string& device) {
  RefinerModel model;
  try {
    model.device_ = torch::Device(device);
  } catch (const std::exception&) {
    throw InputError(path, "\"" + device + "\" is not a torch device");
  }
  std::vector<fs::path> files;
  bool have_input = false;
  if (fs::is_directory(path)) {
    const fs::path list = fs::path(path) / "ensemble.json";
    if (!fs::exists(list)) throw InputError(path, "a folder without ensemble.json");
    try {
      const auto j = nlohmann::json::parse(read_text_file(list.string()));
      for (const auto& m : j.at("members")) files.push_back(fs::path(path) / m.get<std::string>());
      if (j.contains("input")) {
        model.input_ = InputOptions::from_json(j.at("input").dump(), list.string());
        have_input = true;
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(list.string(), std::string("bad ensemble list: ") + e.what());
    }
    if (files.empty()) throw InputError(list.string(), "lists no members");
  } else {
    files.push_back(path);
    const fs::path beside = fs::path(path).parent_path() / "input_options.json";
    if (fs::exists(beside)) {
      model.input_ = InputOptions::from_json(read_text_file(beside.string()), beside.string());
      have_input = true;
    }
  }
  for (const auto& f : files) {
    auto net = load_refiner(f.string());
    net->to(model.device_);
    net->eval();
    if (!have_input) {
      model.input_ = derived_input(net->options());
      have_input = true;
    }
    check_compatible(net->options(), model.input_);
    if (!model.networks_.empty() &&
        net->options().use_stage1_pose != model.networks_.front()->options().use_stage1_pose)
      throw InputError(f.string(), "members disagree on use_stage1_pose");
    model.networks_.push_back(net);
  }
  return model;
}

RefinedPose RefinerModel::predict(const torch::Tensor& inputs, const torch::Tensor& stage1_pose) {
  torch::InferenceMode guard;
  const auto x = inputs.to(device_, torch::kFloat32);
  const auto p = stage1_pose.defined() ? stage1_pose.to(device_, torch::kFloat32) : stage1_pose;
  std::vector<RefinedPose> outs;
  for (auto& net : networks_)
    outs.push_back(net->forward(x, net->options().use_stage1_pose ? p : torch::Tensor()));
  if (outs.size() == 1) return outs.front();
  torch::Tensor t = outs.front().t.to(torch::kCPU, torch::kFloat64).clone();
  for (std::size_t m = 1; m < outs.size(); ++m) t += outs[m].t.to(torch::kCPU, torch::kFloat64);
  t /= static_cast<double>(outs.size());
  const int64_t batch = x.size(0);
  auto q = torch::empty({batch, 4}, torch::kFloat64);
  std::vector<torch::Tensor> qs;
  for (const auto& o : outs) qs.push_back(o.q.to(torch::kCPU, torch::kFloat64).contiguous());
  for (int64_t b = 0; b < batch; ++b) {
    std::vector<Eigen::Vector4d> members;
    for (const auto& qm : qs) {
      const double* d = qm.data_ptr<double>() + 4 * b;
      members.emplace_back(d[0], d[1], d[2], d[3]);
    }
    const Eigen::Vector4d mean = average_quaternions(members);
    for (int i = 0; i < 4; ++i) q[b][i] = mean[i];
  }
  return {t.to(device_, torch::kFloat32), q.to(device_, torch::kFloat32)};
}

Pose RefinerModel::refine(const PairSample& sample) {
  const NetworkInput in = to_network_input(sample, input_);
  const RefinedPose out = predict(in.inputs.unsqueeze(0), in.stage1_pose.unsqueeze(0));
  const torch::Tensor pose = out.pose().to(torch::kCPU, torch::kFloat64).contiguous();
  PoseVector v;
  for (int i = 0; i < 7; ++i) v[i] = pose.data_ptr<double>()[i];
  return pose_from_pose_vector(v);
}

}  // namespace matchloc::stage2
