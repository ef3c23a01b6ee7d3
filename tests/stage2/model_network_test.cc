// The refiner's encoders (shapes, torchvision names), its composition with the stage-1 pose
// (untrained = base pose, second-stage-only, log scalar part), the LoFTR initialisation and the
// saved weights file.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstring>

#include "io/safetensors.h"
#include "stage2/model/encoders.h"
#include "stage2/model/loftr_init.h"
#include "stage2/model/refiner_network.h"
#include "stage2/model/safetensors_writer.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::stage2 {
namespace {

using matchloc::testing::expect_input_error;

const char* const kLoftr = "models/coarse-loftr/coarse_loftr.safetensors";

// Random stage-1 poses [B, 7] with unit quaternions (w, x, y, z), w of either sign.
torch::Tensor random_poses(int64_t batch) {
  torch::Tensor q = torch::randn({batch, 4});
  q = q / q.norm(2, 1, true);
  return torch::cat({torch::randn({batch, 3}), q}, 1);
}

torch::Tensor parameter(torch::nn::Module& module, const std::string& name) {
  return module.named_parameters(true)[name];
}

// Sets the head's last layer (zero when untrained) to the given bias and a zero weight.
void set_head_bias(RefinerNetwork& network, const std::vector<float>& bias) {
  const std::string last = "head." + std::to_string(2 * network.options().head_hidden.size());
  torch::NoGradGuard no_grad;
  parameter(network, last + ".bias").copy_(torch::tensor(bias));
}

TEST(Stage2ModelEncoder, OutputShapesForNineChannels) {
  torch::manual_seed(1);
  const torch::Tensor input = torch::randn({2, 9, 128, 416});
  for (const auto& [name, features] : std::vector<std::pair<std::string, int64_t>>{
           {"resnet18", 512}, {"resnet34", 512}, {"efficientnet-b0", 1280}}) {
    auto encoder = make_encoder(name, 9);
    EXPECT_EQ(encoder->feature_size(), features) << name;
    EXPECT_EQ(encoder->forward(input).sizes(), torch::IntArrayRef({2, features})) << name;
    RefinerOptions options;
    options.encoder = name;
    RefinerNetwork network(options);
    const RefinedPose pose = network.forward(input, random_poses(2));
    EXPECT_EQ(pose.t.sizes(), torch::IntArrayRef({2, 3})) << name;
    EXPECT_EQ(pose.q.sizes(), torch::IntArrayRef({2, 4})) << name;
    EXPECT_EQ(pose.pose().sizes(), torch::IntArrayRef({2, 7})) << name;
  }
  expect_input_error([] { make_encoder("resnet50", 9); },
                     {"resnet50", "resnet18, resnet34, efficientnet-b0"});
}

TEST(Stage2ModelEncoder, TorchvisionParameterNames) {
  auto resnet18 = make_encoder("resnet18", 9);
  const auto params = resnet18->named_parameters(true);
  const auto buffers = resnet18->named_buffers(true);
  EXPECT_EQ(params["conv1.weight"].sizes(), torch::IntArrayRef({64, 9, 7, 7}));
  EXPECT_EQ(params["layer2.0.downsample.0.weight"].sizes(), torch::IntArrayRef({128, 64, 1, 1}));
  EXPECT_EQ(params["layer4.1.bn2.bias"].sizes(), torch::IntArrayRef({512}));
  EXPECT_TRUE(buffers.contains("layer3.0.downsample.1.running_var"));
  EXPECT_FALSE(params.contains("layer1.0.downsample.0.weight"));
  // torchvision's resnet18 has 62 parameters (without its fc); resnet34 110.
  EXPECT_EQ(params.size(), 60u);
  EXPECT_EQ(make_encoder("resnet34", 3)->named_parameters(true).size(), 108u);

  auto efficientnet = make_encoder("efficientnet-b0", 9);
  const auto effnet = efficientnet->named_parameters(true);
  EXPECT_EQ(effnet["features.0.0.weight"].sizes(), torch::IntArrayRef({32, 9, 3, 3}));
  EXPECT_EQ(effnet["features.1.0.block.0.0.weight"].sizes(), torch::IntArrayRef({32, 1, 3, 3}));
  EXPECT_EQ(effnet["features.1.0.block.1.fc1.weight"].sizes(), torch::IntArrayRef({8, 32, 1, 1}));
  EXPECT_EQ(effnet["features.2.0.block.0.0.weight"].sizes(), torch::IntArrayRef({96, 16, 1, 1}));
  EXPECT_EQ(effnet["features.3.0.block.1.0.weight"].sizes(), torch::IntArrayRef({144, 1, 5, 5}));
  EXPECT_EQ(effnet["features.7.0.block.3.0.weight"].sizes(), torch::IntArrayRef({320, 1152, 1, 1}));
  EXPECT_EQ(effnet["features.8.0.weight"].sizes(), torch::IntArrayRef({1280, 320, 1, 1}));
  // torchvision's efficientnet_b0 features: 211 parameter tensors.
  EXPECT_EQ(effnet.size(), 211u);
}

TEST(Stage2ModelRefiner, UntrainedReturnsTheStage1Pose) {
  torch::manual_seed(2);
  const torch::Tensor input = torch::randn({3, 9, 64, 96});
  torch::Tensor base = random_poses(3);
  for (bool log_scalar : {false, true}) {
    RefinerOptions options;
    options.log_scalar_part = log_scalar;
    RefinerNetwork network(options);
    const RefinedPose pose = network.forward(input, base);
    EXPECT_LT((pose.t - base.slice(1, 0, 3)).abs().max().item<double>(), 1e-6);
    // The same rotation: q = +-q_base (the log-scalar mode takes w >= 0).
    const torch::Tensor dot = (pose.q * base.slice(1, 3, 7)).sum(1).abs();
    EXPECT_LT((dot - 1).abs().max().item<double>(), 1e-6) << log_scalar;
    if (log_scalar) {
      EXPECT_TRUE((pose.q.select(1, 0) >= 0).all().item<bool>());
    } else {
      EXPECT_LT((pose.q - base.slice(1, 3, 7)).abs().max().item<double>(), 1e-6);
    }
  }
}

TEST(Stage2ModelRefiner, ComposesTheHeadOutputWithTheBase) {
  torch::manual_seed(3);
  const torch::Tensor input = torch::randn({2, 9, 64, 96});
  torch::Tensor base = random_poses(2);
  base.select(1, 3).abs_();  // w_base > 0: both modes keep the base quaternion's sign
  const std::vector<float> bias = {0.5f, -1, 2, 0.25f, 0.1f, -0.2f, 0.3f};
  const torch::Tensor t_cnn = torch::tensor(std::vector<float>(bias.begin(), bias.begin() + 3));
  const torch::Tensor q_cnn = torch::tensor(std::vector<float>(bias.begin() + 3, bias.end()));
  for (bool log_scalar : {false, true}) {
    RefinerOptions options;
    options.log_scalar_part = log_scalar;
    RefinerNetwork network(options);
    set_head_bias(network, bias);
    const RefinedPose pose = network.forward(input, base);
    EXPECT_TRUE(torch::allclose(pose.t, base.slice(1, 0, 3) + t_cnn));
    torch::Tensor q = base.slice(1, 3, 7) + q_cnn;
    if (log_scalar)  // w = exp(log(w_base) + w_cnn)
      q.select(1, 0).copy_((base.select(1, 3).log() + q_cnn[0]).exp());
    EXPECT_TRUE(torch::allclose(pose.q, q / q.norm(2, 1, true), 1e-5, 1e-6)) << log_scalar;
  }
}

TEST(Stage2ModelRefiner, SecondStageOnlyMode) {
  torch::manual_seed(4);
  RefinerOptions options;
  options.use_stage1_pose = false;
  options.stage1_pose_to_head = false;
  options.encoder = "efficientnet-b0";
  const torch::Tensor input = torch::randn({2, 9, 64, 96});
  for (bool log_scalar : {false, true}) {
    options.log_scalar_part = log_scalar;
    RefinerNetwork network(options);
    const RefinedPose untrained = network.forward(input);
    EXPECT_EQ(untrained.t.abs().max().item<double>(), 0.0);
    EXPECT_TRUE(
        torch::allclose(untrained.q, torch::tensor({1.0f, 0.0f, 0.0f, 0.0f}).expand({2, 4})));
    set_head_bias(network, {1, 2, 3, -0.5f, 0.2f, 0, 0});
    const RefinedPose pose = network.forward(input);
    EXPECT_TRUE(torch::allclose(pose.t, torch::tensor({1.0f, 2.0f, 3.0f}).expand({2, 3})));
    // t_base = 0, q_base = identity: q = normalize(1 + w_cnn, x) or normalize(exp(w_cnn), x).
    const float w = log_scalar ? std::exp(-0.5f) : 0.5f;
    const float norm = std::sqrt(w * w + 0.04f);
    EXPECT_TRUE(
        torch::allclose(pose.q, torch::tensor({w / norm, 0.2f / norm, 0.0f, 0.0f}).expand({2, 4})))
        << log_scalar;
    expect_input_error([&] { network.forward(input, random_poses(2)); }, {"second-stage-only"});
  }
  RefinerNetwork full{RefinerOptions()};
  expect_input_error([&] { full.forward(input); }, {"stage-1 pose"});
  expect_input_error(
      [&] {
        full.forward(torch::randn({2, 7, 64, 96}), random_poses(2));
      },
      {"[B, 9, H, W]"});
}

TEST(Stage2ModelRefiner, SaveLoadGivesTheSameOutputsBitForBit) {
  torch::manual_seed(5);
  RefinerOptions options;
  options.head_hidden = {32};
  options.log_scalar_part = true;
  auto network = make_refiner(options);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : network->parameters()) p.add_(0.01 * torch::randn_like(p));
  }
  const torch::Tensor input = torch::randn({2, 9, 64, 96});
  const torch::Tensor base = random_poses(2);
  network->forward(input, base);  // training mode: moves the BatchNorm running statistics
  const auto path =
      (matchloc::testing::temp_dir("stage2-model-save") / "refiner.safetensors").string();
  save_refiner(*network, path);
  auto loaded = load_refiner(path);
  EXPECT_EQ(loaded->options().to_json(), options.to_json());
  network->eval();
  loaded->eval();
  const RefinedPose ours = network->forward(input, base), theirs = loaded->forward(input, base);
  EXPECT_TRUE(torch::equal(ours.t, theirs.t));
  EXPECT_TRUE(torch::equal(ours.q, theirs.q));
  EXPECT_EQ(loaded->named_buffers(true)["encoder.bn1.num_batches_tracked"].item<int64_t>(), 1);

  // Strict: a file without one tensor, or with an extra one, or without options.
  const io::SafetensorsFile file(path);
  auto rewrite = [&](const std::string& drop, bool extra, bool with_options) {
    std::vector<TensorToWrite> tensors;
    for (const std::string& name : file.names()) {
      if (name == drop) continue;
      const io::StoredTensor& stored = file.tensor(name);
      std::vector<unsigned char> bytes(stored.end - stored.begin);
      if (stored.dtype == "F32") {
        const std::vector<float> values = file.read_floats(name);
        std::memcpy(bytes.data(), values.data(), bytes.size());
      }
      tensors.push_back({name, stored.dtype, stored.shape, bytes});
    }
    if (extra) tensors.push_back({"head.9.weight", "F32", {1}, std::vector<unsigned char>(4)});
    const std::string copy = path + ".copy.safetensors";
    write_safetensors(copy, tensors,
                      with_options ? file.metadata() : std::map<std::string, std::string>{});
    return copy;
  };
  expect_input_error([&] { load_refiner(rewrite("head.2.bias", false, true)); },
                     {"has no tensor 'head.2.bias'"});
  expect_input_error([&] { load_refiner(rewrite("", true, true)); }, {"1 tensors the refiner"});
  expect_input_error([&] { load_refiner(rewrite("", false, false)); }, {"refiner_options"});
}

TEST(Stage2ModelRefiner, LoftrInitCopiesTheBackboneLayers) {
  MATCHLOC_REQUIRE_SHARED(kLoftr);
  const std::string weights = matchloc::testing::shared_path(kLoftr).string();
  const io::SafetensorsFile file(weights);
  auto theirs = [&](const std::string& name) {
    std::vector<float> values = file.read_floats("backbone." + name);
    return torch::from_blob(values.data(), file.tensor("backbone." + name).shape, torch::kFloat32)
        .clone();
  };
  for (const std::string encoder : {"resnet18", "resnet34"}) {
    RefinerOptions options;
    options.encoder = encoder;
    options.encoder_init = "loftr";
    options.encoder_init_weights = weights;
    auto network = make_refiner(options);
    const auto ours = network->encoder().named_parameters(true);
    const auto buffers = network->encoder().named_buffers(true);
    // conv1: LoFTR's grayscale filters spread over image a's channels 0..2 (out 0..7) and image
    // b's 3..5 (out 8..15); the extra inputs 6..8 get zero.
    const torch::Tensor conv1 = ours["conv1.weight"];
    EXPECT_TRUE(
        torch::allclose(conv1.slice(0, 0, 8).slice(1, 0, 3).sum(1, true), theirs("conv1.weight")));
    EXPECT_TRUE(
        torch::allclose(conv1.slice(0, 8, 16).slice(1, 3, 6).sum(1, true), theirs("conv1.weight")));
    EXPECT_EQ(conv1.slice(0, 0, 16).slice(1, 6, 9).abs().max().item<float>(), 0.0f);
    EXPECT_TRUE(
        torch::equal(buffers["bn1.running_var"].slice(0, 8, 16), theirs("bn1.running_var")));
    for (const std::string name :
         {"layer1.0.conv1.weight", "layer2.0.conv1.weight", "layer2.0.downsample.0.weight",
          "layer3.1.conv2.weight", "layer4.0.conv1.weight", "layer4.1.conv2.weight"}) {
      const torch::Tensor file_tensor = theirs(name);
      const int64_t out = file_tensor.size(0), in = file_tensor.size(1);
      const torch::Tensor our = ours[name];
      EXPECT_TRUE(torch::equal(our.slice(0, 0, out).slice(1, 0, in), file_tensor)) << name;
      EXPECT_TRUE(torch::equal(our.slice(0, out, 2 * out).slice(1, in, 2 * in), file_tensor))
          << name;
      // Nothing else feeds the mapped channels.
      torch::Tensor others = our.slice(0, 0, 2 * out).clone();
      others.slice(0, 0, out).slice(1, 0, in).zero_();
      others.slice(0, out, 2 * out).slice(1, in, 2 * in).zero_();
      EXPECT_EQ(others.abs().max().item<float>(), 0.0f) << name;
    }
    for (const std::string name : {"layer2.1.bn2.weight", "layer3.0.downsample.1.bias"})
      EXPECT_TRUE(torch::equal(ours[name].slice(0, 0, theirs(name).size(0)), theirs(name))) << name;
    EXPECT_TRUE(torch::equal(buffers["layer4.1.bn1.running_mean"].slice(0, 32, 64),
                             theirs("layer4.1.bn1.running_mean")));
  }
  auto efficientnet = make_encoder("efficientnet-b0", 9);
  expect_input_error([&] { init_encoder_from_loftr(*efficientnet, weights, 3); },
                     {"no counterpart", "not a ResNet"});
}

// Not a timed test: run with --gtest_also_run_disabled_tests to print the forward times.
}  // namespace
}  // namespace matchloc::stage2
