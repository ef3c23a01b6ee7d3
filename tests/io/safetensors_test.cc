#include "io/safetensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::io {
namespace {

using testing::temp_dir;

// Writes a safetensors file from a header and raw data, so each test states exactly what it reads.
std::string write_file(const std::string& name, const nlohmann::json& header,
                       const std::string& data, int64_t header_length_change = 0) {
  const std::string text = header.dump();
  const uint64_t length = text.size() + header_length_change;
  const auto path = (temp_dir("safetensors-" + name) / "weights.safetensors").string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&length), 8);
  out << text << data;
  return path;
}

template <typename T>
std::string raw(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

TEST(Safetensors, ReadsFloatsIntegersAndScaledInt8) {
  const std::vector<float> weight = {1.5f, -2.f, 0.25f, 3.f, 4.f, -5.f};
  const std::vector<int8_t> quantised = {-128, -1, 0, 1, 127};
  const std::vector<int64_t> counter = {42};
  const std::string data = raw(weight) + raw(quantised) + raw(counter);
  nlohmann::json header = {
      {"__metadata__", {{"exp2.q", "-3"}, {"source", "test"}}},
      {"w", {{"dtype", "F32"}, {"shape", {2, 3}}, {"data_offsets", {0, 24}}}},
      {"q", {{"dtype", "I8"}, {"shape", {5}}, {"data_offsets", {24, 29}}}},
      {"n", {{"dtype", "I64"}, {"shape", nlohmann::json::array()}, {"data_offsets", {29, 37}}}}};
  const SafetensorsFile file(write_file("good", header, data));

  EXPECT_EQ(file.names(), (std::vector<std::string>{"n", "q", "w"}));
  EXPECT_EQ(file.tensor("w").shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(file.read_floats("w"), weight);
  EXPECT_EQ(file.read_floats("q"), (std::vector<float>{-16.f, -0.125f, 0.f, 0.125f, 15.875f}));
  EXPECT_EQ(file.read_integers("n"), std::vector<int64_t>{42});
  EXPECT_EQ(file.tensor("n").element_count(), 1);
  EXPECT_EQ(file.metadata().at("source"), "test");
  EXPECT_THROW(file.read_floats("n"), InputError);
  EXPECT_THROW(file.read_integers("w"), InputError);
  EXPECT_THROW(file.tensor("absent"), InputError);
}

TEST(Safetensors, ConvertsHalfAndBfloat) {
  const std::vector<uint16_t> half = {0x3c00, 0xc000, 0x0001, 0x7bff};  // 1, -2, 2^-24, 65504
  const std::vector<uint16_t> bfloat = {0x3f80, 0xc0a0};                // 1, -5
  nlohmann::json header = {{"h", {{"dtype", "F16"}, {"shape", {4}}, {"data_offsets", {0, 8}}}},
                           {"b", {{"dtype", "BF16"}, {"shape", {2}}, {"data_offsets", {8, 12}}}}};
  const SafetensorsFile file(write_file("half", header, raw(half) + raw(bfloat)));
  EXPECT_EQ(file.read_floats("h"), (std::vector<float>{1.f, -2.f, std::ldexp(1.f, -24), 65504.f}));
  EXPECT_EQ(file.read_floats("b"), (std::vector<float>{1.f, -5.f}));
}

// Every corruption gets an InputError that names the file and says what is wrong.
void expect_rejected(const std::string& path, const std::string& problem) {
  testing::expect_input_error([&] { SafetensorsFile file(path); }, {path, problem});
}

TEST(Safetensors, RejectsBrokenFiles) {
  const std::string four_floats = raw(std::vector<float>{1, 2, 3, 4});
  const nlohmann::json good = {
      {"w", {{"dtype", "F32"}, {"shape", {4}}, {"data_offsets", {0, 16}}}}};
  expect_rejected(write_file("truncated", good, four_floats.substr(0, 10)), "outside");
  expect_rejected(write_file("long-header", good, four_floats, 100), "runs past the end");
  expect_rejected(write_file("not-json", good, four_floats, -3), "not valid JSON");
  nlohmann::json wrong_size = good;
  wrong_size["w"]["shape"] = {5};
  expect_rejected(write_file("wrong-size", wrong_size, four_floats), "does not match its shape");
  nlohmann::json wrong_dtype = good;
  wrong_dtype["w"]["dtype"] = "F128";
  expect_rejected(write_file("dtype", wrong_dtype, four_floats), "unsupported dtype F128");
  nlohmann::json no_offsets = good;
  no_offsets["w"].erase("data_offsets");
  expect_rejected(write_file("no-offsets", no_offsets, four_floats), "data_offsets");
  nlohmann::json overlap = good;
  overlap["v"] = {{"dtype", "F32"}, {"shape", {2}}, {"data_offsets", {8, 16}}};
  expect_rejected(write_file("overlap", overlap, four_floats), "share data bytes");
  nlohmann::json bad_exponent = {
      {"__metadata__", {{"exp2.q", "half"}}},
      {"q", {{"dtype", "I8"}, {"shape", {1}}, {"data_offsets", {0, 1}}}}};
  expect_rejected(write_file("exponent", bad_exponent, "x"), "exponent 'half'");
  // Inputs that crashed fuzz/safetensors_fuzzer.cc: extents whose element count overflows
  // (undefined behaviour) or, times the dtype's size, wraps to the range's 0 bytes, which the
  // reader took for a match (then read_floats asked for 2^62 floats).
  const auto empty_range = [&](std::initializer_list<uint64_t> shape) {
    nlohmann::json header = good;
    header["w"]["shape"] = shape;
    header["w"]["data_offsets"] = {0, 0};
    return header;
  };
  expect_rejected(
      write_file("overflowing", empty_range({uint64_t{1} << 32, uint64_t{1} << 32}), four_floats),
      "does not match its shape");
  expect_rejected(write_file("wrapping", empty_range({uint64_t{1} << 62}), four_floats),
                  "does not match its shape");
  expect_rejected(write_file("empty-but-huge",
                             empty_range({uint64_t{1} << 40, uint64_t{1} << 40, 0}), four_floats),
                  "does not match its shape");
  expect_rejected((temp_dir("safetensors-missing") / "none.safetensors").string(), "cannot open");
  const auto tiny = (temp_dir("safetensors-tiny") / "tiny.safetensors").string();
  std::ofstream(tiny) << "abc";
  expect_rejected(tiny, "too short");
}

// Names and shapes of a shipped file equal its keys.txt; the int8 file decodes to multiples of
// its scale with at least one value at the int8 limit (how the file was made: e =
// ceil(log2(max/127))).
TEST(Safetensors, ShippedFilesMatchTheirKeyLists) {
  MATCHLOC_REQUIRE_SHARED("models/raft-small/keys.txt");
  for (const std::string model : {"raft-small", "coarse-loftr"}) {
    const std::string file_name =
        model == "raft-small" ? "raft_small_random_q8.safetensors" : "coarse_loftr.safetensors";
    const SafetensorsFile file(testing::shared_path("models/" + model + "/" + file_name).string());
    std::ifstream keys(testing::shared_path("models/" + model + "/keys.txt"));
    std::string line;
    std::size_t listed = 0;
    while (std::getline(keys, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      std::string name, shape;
      fields >> name >> shape;
      ++listed;
      ASSERT_TRUE(file.contains(name)) << model << ": " << name;
      std::string stored;
      for (int64_t extent : file.tensor(name).shape)
        stored += (stored.empty() ? "" : "x") + std::to_string(extent);
      EXPECT_EQ(stored.empty() ? "" : stored, shape == "[]" || shape == "scalar" ? "" : shape)
          << model << ": " << name;
    }
    EXPECT_EQ(listed, file.names().size()) << model;
  }
  const SafetensorsFile raft(
      testing::shared_path("models/raft-small/raft_small_random_q8.safetensors").string());
  const StoredTensor& conv = raft.tensor("fnet.conv1.weight");
  ASSERT_TRUE(conv.scaled_int8);
  const std::vector<float> values = raft.read_floats("fnet.conv1.weight");
  const float scale = std::ldexp(1.f, conv.exp2);
  float largest = 0;
  for (float v : values) {
    EXPECT_EQ(v / scale, std::round(v / scale));
    largest = std::max(largest, std::abs(v));
  }
  EXPECT_GE(largest / scale, 64.f);
  EXPECT_LE(largest / scale, 128.f);
}

}  // namespace
}  // namespace matchloc::io
