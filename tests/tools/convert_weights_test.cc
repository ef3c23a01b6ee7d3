// tools/convert_weights.py run on the original checkpoints of ../shared/models: its output must
// equal the shipped safetensors tensor for tensor, and bad files must give exit status 2 with a
// message naming the file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/safetensors.h"
#include "support/shared_data.h"

namespace matchloc {
namespace {

namespace fs = std::filesystem;
using testing::shared_path;
using testing::temp_dir;

constexpr const char* kPython = "/usr/bin/python3";
constexpr int kNoTorch = 3;  // the tool's exit status when PyTorch is missing
// A plain state dict: the quickest checkpoint to convert.
constexpr const char* kAliked = "models/aliked-t16/aliked-t16.pth";

struct ToolRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Runs the converter with these arguments (no quotes in them), its output captured in dir.
ToolRun run_converter(const std::vector<std::string>& arguments, const fs::path& dir) {
  const fs::path log = dir / "converter.log";
  std::string command = std::string(kPython) + " '" + MATCHLOC_CONVERT_WEIGHTS + "'";
  for (const std::string& argument : arguments) command += " '" + argument + "'";
  command += " > '" + log.string() + "' 2>&1";
  const int raw = std::system(command.c_str());
  ToolRun run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  run.output = text.str();
  return run;
}

#define SKIP_WITHOUT_TORCH(run)                                                              \
  do {                                                                                       \
    if ((run).status == kNoTorch) GTEST_SKIP() << "skipped: " << kPython << " has no torch"; \
  } while (0)

// Compares bit patterns, so that equal means identical (also for -0 and NaN).
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Names, shapes, dtypes and values equal. The shipped I8 x 2^e files store the same floats as
// the checkpoint, so their decoded values must equal the converter's F32 values exactly.
void expect_same_tensors(const io::SafetensorsFile& converted, const io::SafetensorsFile& shipped) {
  ASSERT_EQ(converted.names(), shipped.names());
  int compared_values = 0;
  for (const std::string& name : shipped.names()) {
    const io::StoredTensor& ours = converted.tensor(name);
    const io::StoredTensor& theirs = shipped.tensor(name);
    EXPECT_EQ(ours.shape, theirs.shape) << name;
    EXPECT_EQ(ours.dtype, theirs.scaled_int8 ? "F32" : theirs.dtype) << name;
    if (theirs.is_floating()) {
      EXPECT_TRUE(same_bits(converted.read_floats(name), shipped.read_floats(name))) << name;
    } else {
      EXPECT_EQ(converted.read_integers(name), shipped.read_integers(name)) << name;
    }
    compared_values += static_cast<int>(theirs.element_count());
  }
  std::printf("compared %zu tensors, %d values\n", shipped.names().size(), compared_values);
}

class ConvertWeights : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPython)) GTEST_SKIP() << "skipped: no " << kPython;
  }
};

struct ShippedModel {
  std::string checkpoint;   // under ../shared/models
  std::string safetensors;  // the same weights as shipped
};

class ConvertsShippedCheckpoint : public ConvertWeights,
                                  public ::testing::WithParamInterface<ShippedModel> {};

TEST_P(ConvertsShippedCheckpoint, OutputEqualsShippedSafetensors) {
  const ShippedModel& model = GetParam();
  MATCHLOC_REQUIRE_SHARED("models/" + model.checkpoint);
  const fs::path dir = temp_dir("convert-weights");
  const fs::path output = dir / "converted.safetensors";
  const ToolRun run = run_converter({shared_path("models/" + model.checkpoint), output}, dir);
  SKIP_WITHOUT_TORCH(run);
  ASSERT_EQ(run.status, 0) << run.output;

  const io::SafetensorsFile converted(output.string());
  expect_same_tensors(converted, io::SafetensorsFile(shared_path("models/" + model.safetensors)));
  EXPECT_EQ(converted.metadata().at("source"), fs::path(model.checkpoint).filename().string());
}

// LoFTR's is a training checkpoint (model_state_dict beside the optimiser), ALIKED's plain state
// dicts, RAFT's saved from nn.DataParallel (every name starts with "module.").
INSTANTIATE_TEST_SUITE_P(
    Models, ConvertsShippedCheckpoint,
    ::testing::Values(
        ShippedModel{"coarse-loftr/LoFTR_teacher.pt", "coarse-loftr/coarse_loftr.safetensors"},
        ShippedModel{"aliked-t16/aliked-t16.pth", "aliked-t16/aliked-t16.safetensors"},
        ShippedModel{"aliked-n16/aliked-n16.pth", "aliked-n16/aliked-n16.safetensors"},
        ShippedModel{"raft-small/raft_small_random.pth",
                     "raft-small/raft_small_random_q8.safetensors"}),
    [](const ::testing::TestParamInfo<ShippedModel>& info) {
      std::string name = fs::path(info.param.checkpoint).stem().string();
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

TEST_F(ConvertWeights, DropsAndStripsWhatItIsAskedTo) {
  MATCHLOC_REQUIRE_SHARED(kAliked);
  const fs::path dir = temp_dir("convert-weights-options");
  const fs::path output = dir / "converted.safetensors";
  const ToolRun run = run_converter(
      {shared_path(kAliked), output, "--drop", "score_head.*", "--prefix", "desc_head."}, dir);
  SKIP_WITHOUT_TORCH(run);
  ASSERT_EQ(run.status, 0) << run.output;

  const io::SafetensorsFile shipped(shared_path("models/aliked-t16/aliked-t16.safetensors"));
  std::vector<std::string> expected;
  for (const std::string& name : shipped.names()) {
    if (name.rfind("score_head.", 0) == 0) continue;
    const std::string prefix = "desc_head.";
    expected.push_back(name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name);
  }
  std::sort(expected.begin(), expected.end());
  const io::SafetensorsFile converted(output.string());
  EXPECT_EQ(converted.names(), expected);
  EXPECT_EQ(converted.read_floats("agg_weights"), shipped.read_floats("desc_head.agg_weights"));
}

// Exit status 2 and a message naming the file, and no output file left behind.
void expect_rejected(const std::vector<std::string>& arguments, const fs::path& dir,
                     const std::string& problem) {
  const fs::path output = dir / "out.safetensors";
  std::vector<std::string> all = {arguments[0], output.string()};
  all.insert(all.end(), arguments.begin() + 1, arguments.end());
  const ToolRun run = run_converter(all, dir);
  if (run.status == kNoTorch) GTEST_SKIP() << "skipped: " << kPython << " has no torch";
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find(arguments[0]), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(problem), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(output));
}

TEST_F(ConvertWeights, RejectsAFileThatIsNotACheckpoint) {
  const fs::path dir = temp_dir("convert-weights-text");
  const fs::path text = dir / "weights.pth";
  std::ofstream(text) << "these are not weights\n";
  expect_rejected({text.string()}, dir, "not a readable PyTorch checkpoint");
}

TEST_F(ConvertWeights, RejectsATruncatedCheckpoint) {
  MATCHLOC_REQUIRE_SHARED(kAliked);
  const fs::path dir = temp_dir("convert-weights-truncated");
  const fs::path truncated = dir / "aliked-t16.pth";
  fs::copy_file(shared_path(kAliked), truncated);
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  expect_rejected({truncated.string()}, dir, "not a readable PyTorch checkpoint");
}

// torch.save's legacy format is a series of plain pickles (magic number, protocol, system
// information, the object, its storage keys): written without torch, so this test stays quick.
TEST_F(ConvertWeights, RejectsACheckpointWithoutTensors) {
  const fs::path dir = temp_dir("convert-weights-no-tensors");
  const fs::path checkpoint = dir / "run.ckpt";
  const std::string save =
      std::string(kPython) + " -c \"import pickle; f = open('" + checkpoint.string() +
      "', 'wb'); [pickle.dump(x, f, protocol=2) for x in (0x1950a86a20f9469cfc6c, 1001, "
      "{'protocol_version': 1001, 'little_endian': True, 'type_sizes': {'short': 2, 'int': 4, "
      "'long': 4}}, {'epoch': 3, 'config': {'lr': 0.1}}, [])]\"";
  ASSERT_EQ(std::system(save.c_str()), 0);
  expect_rejected({checkpoint.string()}, dir, "no state dict found");
}

TEST_F(ConvertWeights, RejectsADropThatMatchesNothing) {
  MATCHLOC_REQUIRE_SHARED(kAliked);
  expect_rejected({shared_path(kAliked).string(), "--drop", "fine_matcher.*"},
                  temp_dir("convert-weights-drop"), "no tensor name matches --drop");
}

}  // namespace
}  // namespace matchloc
