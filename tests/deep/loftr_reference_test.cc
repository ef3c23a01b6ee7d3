// The LoFTR port against the original Python models: every tensor of
// ../shared/refvectors/coarse-loftr (Kolkir's trained student) and
// ../shared/refvectors/loftr-outdoor-random (zju3dv's outdoor configuration, random weights),
// within the tolerances their READMEs state, and strict loading of both weight layouts.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "deep/loftr/loftr_net.h"
#include "deep/runtime.h"
#include "matching/allocator.h"
#include "support/npy.h"
#include "support/shared_data.h"

namespace matchloc::deep::loftr {
namespace {

using testing::shared_path;

torch::Tensor reference(const std::string& model, const std::string& name) {
  const testing::NpyArray array =
      testing::read_npy(shared_path("refvectors/" + model + "/" + name));
  return torch::tensor(array.values, torch::kFloat64).view(array.shape);
}

// Max |ours - theirs|; infinite when the shapes differ.
double max_abs(const torch::Tensor& ours, const torch::Tensor& theirs) {
  if (ours.sizes() != theirs.sizes()) return INFINITY;
  return (ours.to(torch::kFloat64) - theirs).abs().max().item<double>();
}

bool same(const torch::Tensor& ours, const torch::Tensor& theirs) {
  return max_abs(ours, theirs) == 0.0;
}

void expect_within(const char* name, const torch::Tensor& ours, const torch::Tensor& theirs,
                   double bound) {
  const double difference = max_abs(ours, theirs);
  std::printf("  %-20s max |difference| %.3g (bound %.2g)\n", name, difference, bound);
  EXPECT_LE(difference, bound) << name;
}

std::string weights_of(const std::string& model) {
  return model == "coarse-loftr"
             ? shared_path("models/coarse-loftr/coarse_loftr.safetensors").string()
             : shared_path("models/loftr-outdoor-random/loftr_outdoor_random_q8.safetensors")
                   .string();
}

// One run of the network from the reference images, every stage kept.
struct ModelRun {
  Net::Features backbone;
  torch::Tensor pe0, pe1, tr0, tr1, sim, conf;
  CoarseMatches matches;
  std::pair<int64_t, int64_t> grid;
};

ModelRun run_model(const Net& net, const std::string& model) {
  c10::InferenceMode inference;
  ModelRun r;
  const torch::Tensor images =
      torch::cat({reference(model, "image0.npy"), reference(model, "image1.npy")}, 0)
          .to(torch::kFloat32);
  r.backbone = net.backbone(images);
  r.pe0 = net.add_position_encoding(r.backbone.coarse.slice(0, 0, 1));
  r.pe1 = net.add_position_encoding(r.backbone.coarse.slice(0, 1, 2));
  r.tr0 = Net::tokens(r.pe0);
  r.tr1 = Net::tokens(r.pe1);
  net.transform(r.tr0, r.tr1);
  r.sim = net.similarity(r.tr0, r.tr1);
  r.conf = net.dual_softmax(r.sim);
  r.grid = {r.backbone.coarse.size(2), r.backbone.coarse.size(3)};
  r.matches = Net::match_coarse(r.conf, r.grid, r.grid, 0.2);
  return r;
}

// The backbone's coarse map, the positional encoding and the coarse transformer.
void expect_coarse_stages_within(const ModelRun& r, const std::string& model, double bound) {
  expect_within("feat_c", r.backbone.coarse, reference(model, "feat_c.npy"), bound);
  expect_within("feat_c0_pe", r.pe0, reference(model, "feat_c0_pe.npy"), bound);
  expect_within("feat_c1_pe", r.pe1, reference(model, "feat_c1_pe.npy"), bound);
  expect_within("feat_c0_tr", r.tr0, reference(model, "feat_c0_tr.npy"), bound);
  expect_within("feat_c1_tr", r.tr1, reference(model, "feat_c1_tr.npy"), bound);
}

// Keypoints of tokens, (x, y) = (token % w, token / w) * stride.
torch::Tensor keypoints(const torch::Tensor& tokens, int64_t width, int64_t stride) {
  return torch::stack({tokens.remainder(width), tokens.div(width, "floor")}, 1)
             .to(torch::kFloat64) *
         static_cast<double>(stride);
}

class LoftrReference : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    set_torch_threads(2);
    keep_freed_memory_for_reuse();
  }
};

TEST_F(LoftrReference, CoarseStudentReproducesTheOriginal) {
  MATCHLOC_REQUIRE_SHARED("refvectors/coarse-loftr/index.json");
  const std::string model = "coarse-loftr";
  const auto ref = [&](const std::string& name) { return reference(model, name); };
  const Net net(NetConfig::coarse_student(), weights_of(model));
  const ModelRun r = run_model(net, model);

  expect_coarse_stages_within(r, model, 5e-5);
  expect_within("sim_matrix", r.sim, ref("sim_matrix.npy"), 5e-5);
  expect_within("conf_matrix", r.conf, ref("conf_matrix.npy"), 2e-5);

  // The original LoFTR rule: identical matches.
  EXPECT_TRUE(same(r.matches.i, ref("i_ids.npy")));
  EXPECT_TRUE(same(r.matches.j, ref("j_ids.npy")));
  const int64_t width = r.grid.second, stride = net.config().coarse_stride();
  EXPECT_TRUE(same(keypoints(r.matches.i, width, stride), ref("mkpts0_c.npy")));
  EXPECT_TRUE(same(keypoints(r.matches.j, width, stride), ref("mkpts1_c.npy")));
  expect_within("mconf", r.matches.conf, ref("mconf.npy"), 2e-5);

  // The repository demo's rule (conf > 0.01, row-major): identical away from the threshold.
  const torch::Tensor original_conf = ref("conf_matrix.npy")[0];
  const torch::Tensor cell0 = ref("demo_mkpts0.npy") / static_cast<double>(stride);
  const torch::Tensor cell1 = ref("demo_mkpts1.npy") / static_cast<double>(stride);
  const torch::Tensor demo_i = (cell0.select(1, 1) * width + cell0.select(1, 0)).to(torch::kInt64);
  const torch::Tensor demo_j = (cell1.select(1, 1) * width + cell1.select(1, 0)).to(torch::kInt64);
  const torch::Tensor ours = r.conf[0].gt(0.01).nonzero();
  const auto clear = [&](const torch::Tensor& i, const torch::Tensor& j) {
    return (original_conf.index({i, j}) - 0.01).abs().gt(2e-5);
  };
  const torch::Tensor ours_clear = clear(ours.select(1, 0), ours.select(1, 1));
  const torch::Tensor theirs_clear = clear(demo_i, demo_j);
  EXPECT_TRUE(same(ours.select(1, 0).index({ours_clear}), demo_i.index({theirs_clear})));
  EXPECT_TRUE(same(ours.select(1, 1).index({ours_clear}), demo_j.index({theirs_clear})));
  expect_within("demo_mconf", r.conf[0].index({demo_i, demo_j}), ref("demo_mconf.npy"), 2e-5);
  std::printf("  demo matches: ours %lld, original %lld\n", static_cast<long long>(ours.size(0)),
              static_cast<long long>(demo_i.size(0)));
}

TEST_F(LoftrReference, OutdoorModelReproducesTheOriginal) {
  MATCHLOC_REQUIRE_SHARED("refvectors/loftr-outdoor-random/index.json");
  const std::string model = "loftr-outdoor-random";
  const auto ref = [&](const std::string& name) { return reference(model, name); };
  const Net net(NetConfig::outdoor(), weights_of(model));
  const ModelRun r = run_model(net, model);

  expect_coarse_stages_within(r, model, 2e-4);
  expect_within("feat_f_ch0_15", r.backbone.fine.slice(1, 0, 16), ref("feat_f_ch0_15.npy"), 3e-4);
  expect_within("conf_matrix", r.conf, ref("conf_matrix.npy"), 2e-4);

  const int64_t width = r.grid.second, stride = net.config().coarse_stride();
  const torch::Tensor fine0 = r.backbone.fine.slice(0, 0, 1),
                      fine1 = r.backbone.fine.slice(0, 1, 2);
  c10::InferenceMode inference;
  // End to end: the model's own coarse matches, then the fine level.
  EXPECT_TRUE(same(torch::zeros_like(r.matches.i), ref("e2e_b_ids.npy")));
  EXPECT_TRUE(same(r.matches.i, ref("e2e_i_ids.npy")));
  EXPECT_TRUE(same(r.matches.j, ref("e2e_j_ids.npy")));
  const torch::Tensor mkpts0_c = keypoints(r.matches.i, width, stride);
  const torch::Tensor mkpts1_c = keypoints(r.matches.j, width, stride);
  EXPECT_TRUE(same(mkpts0_c, ref("e2e_mkpts0_c.npy")));
  EXPECT_TRUE(same(mkpts1_c, ref("e2e_mkpts1_c.npy")));
  EXPECT_TRUE(same(mkpts0_c, ref("e2e_mkpts0_f.npy")));
  expect_within("e2e_mconf", r.matches.conf, ref("e2e_mconf.npy"), 2e-4);
  FineWindows e2e = net.fine_preprocess(fine0, fine1, r.tr0, r.tr1, r.matches.i, r.matches.j);
  net.fine_transform(e2e);
  const torch::Tensor e2e_expectation = net.fine_expectation(e2e);
  expect_within("e2e_expec_f", e2e_expectation, ref("e2e_expec_f.npy"), 1.5e-3);
  expect_within("e2e_mkpts1_f", mkpts1_c + net.fine_offset_px(e2e_expectation),
                ref("e2e_mkpts1_f.npy"), 6e-3);

  // The fine level on the injected coarse matches (ids from the files).
  const torch::Tensor i = ref("inj_i_ids.npy").to(torch::kInt64);
  const torch::Tensor j = ref("inj_j_ids.npy").to(torch::kInt64);
  ASSERT_TRUE(same(ref("inj_b_ids.npy"), torch::zeros_like(i)));
  EXPECT_TRUE(same(keypoints(i, width, stride), ref("inj_mkpts0_c.npy")));
  expect_within("inj_mconf", r.conf[0].index({i, j}), ref("inj_mconf.npy"), 2e-4);
  FineWindows windows = net.fine_preprocess(fine0, fine1, r.tr0, r.tr1, i, j);
  expect_within("inj_feat_f0_unfold", windows.f0, ref("inj_feat_f0_unfold.npy"), 7e-4);
  expect_within("inj_feat_f1_unfold", windows.f1, ref("inj_feat_f1_unfold.npy"), 7e-4);
  net.fine_transform(windows);
  expect_within("inj_feat_f0_tr", windows.f0, ref("inj_feat_f0_tr.npy"), 7e-4);
  expect_within("inj_feat_f1_tr", windows.f1, ref("inj_feat_f1_tr.npy"), 7e-4);
  const torch::Tensor expectation = net.fine_expectation(windows);
  expect_within("inj_expec_f", expectation, ref("inj_expec_f.npy"), 1.5e-3);
  expect_within("inj_mkpts1_f", ref("inj_mkpts1_c.npy") + net.fine_offset_px(expectation),
                ref("inj_mkpts1_f.npy"), 6e-3);
  EXPECT_TRUE(same(ref("inj_mkpts0_c.npy"), ref("inj_mkpts0_f.npy")));
}

// keys.txt of loftr-outdoor-random: name, shape ("128x1x7x7" or "scalar"), dtype.
struct KeyEntry {
  std::vector<int64_t> shape;
  bool integer = false;
};

std::map<std::string, KeyEntry> outdoor_keys() {
  std::ifstream in(shared_path("models/loftr-outdoor-random/keys.txt"));
  std::map<std::string, KeyEntry> keys;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, shape, dtype;
    fields >> name >> shape >> dtype;
    KeyEntry entry;
    entry.integer = dtype == "int64";
    if (shape != "scalar") {
      std::istringstream dims(shape);
      for (std::string dim; std::getline(dims, dim, 'x');) entry.shape.push_back(std::stoll(dim));
    }
    keys[name] = entry;
  }
  return keys;
}

// A safetensors file holding zeros under the given keys (floats as I8 with exponent 0).
std::string write_zero_weights(const std::map<std::string, KeyEntry>& keys,
                               const std::string& tag) {
  nlohmann::json header = nlohmann::json::object();
  nlohmann::json metadata = nlohmann::json::object();
  std::size_t size = 0;
  for (const auto& [name, entry] : keys) {
    int64_t count = 1;
    for (int64_t dim : entry.shape) count *= dim;
    const std::size_t bytes = static_cast<std::size_t>(count) * (entry.integer ? 8 : 1);
    header[name] = {{"dtype", entry.integer ? "I64" : "I8"},
                    {"shape", entry.shape},
                    {"data_offsets", {size, size + bytes}}};
    if (!entry.integer) metadata["exp2." + name] = "0";
    size += bytes;
  }
  header["__metadata__"] = metadata;
  const std::string text = header.dump();
  const uint64_t length = text.size();
  const auto path = (testing::temp_dir("loftr-keys-" + tag) / "outdoor_ds.safetensors").string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&length), 8);
  out << text << std::string(size, '\0');
  return path;
}

std::string load_error(const NetConfig& config, const std::string& path) {
  try {
    Net net(config, path);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST_F(LoftrReference, OutdoorModelTakesExactlyTheOfficialCheckpointKeys) {
  MATCHLOC_REQUIRE_SHARED("models/loftr-outdoor-random/keys.txt");
  std::map<std::string, KeyEntry> keys = outdoor_keys();
  ASSERT_EQ(keys.size(), 211u);
  // Loading is strict both ways (every tensor taken with its shape, none left over), so a file
  // of exactly these keys loads only if the model's key set is keys.txt.
  EXPECT_EQ(load_error(NetConfig::outdoor(), write_zero_weights(keys, "exact")), "");
  std::map<std::string, KeyEntry> missing = keys;
  missing.erase("backbone.bn1.running_var");
  const std::string missing_error =
      load_error(NetConfig::outdoor(), write_zero_weights(missing, "missing"));
  EXPECT_NE(missing_error.find("backbone.bn1.running_var"), std::string::npos) << missing_error;
}

TEST_F(LoftrReference, WrongOrTruncatedWeightsNameTheFile) {
  MATCHLOC_REQUIRE_SHARED("models/coarse-loftr/coarse_loftr.safetensors");
  MATCHLOC_REQUIRE_SHARED("models/loftr-outdoor-random/loftr_outdoor_random_q8.safetensors");
  const std::string coarse = weights_of("coarse-loftr"),
                    outdoor = weights_of("loftr-outdoor-random");
  const std::string full_with_coarse = load_error(NetConfig::outdoor(), coarse);
  EXPECT_NE(full_with_coarse.find(coarse), std::string::npos) << full_with_coarse;
  const std::string coarse_with_full = load_error(NetConfig::coarse_student(), outdoor);
  EXPECT_NE(coarse_with_full.find(outdoor), std::string::npos) << coarse_with_full;

  const auto truncated =
      (testing::temp_dir("loftr-truncated") / "coarse_loftr.safetensors").string();
  std::filesystem::copy_file(coarse, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(coarse) / 2);
  const std::string truncated_error = load_error(NetConfig::coarse_student(), truncated);
  EXPECT_NE(truncated_error.find(truncated), std::string::npos) << truncated_error;
}

}  // namespace
}  // namespace matchloc::deep::loftr
