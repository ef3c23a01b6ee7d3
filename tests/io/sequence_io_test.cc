#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/error.h"
#include "io/image.h"
#include "io/sequence.h"
#include "io/trajectory_io.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::io {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 16, kHeight = 12;  // fixture images

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

void write_image(const fs::path& file, int width = kWidth, int height = kHeight) {
  fs::create_directories(file.parent_path());
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(height, width, CV_8UC1, cv::Scalar(128))));
}

#define EXPECT_INPUT_ERROR(statement, substring)                                   \
  do {                                                                             \
    const std::string message = testing::input_error([&] { statement; });          \
    EXPECT_NE(message.find(substring), std::string::npos)                          \
        << "message '" << message << "' does not contain '" << (substring) << "'"; \
  } while (0)

std::vector<Sequence> read(const fs::path& path, int every = 1, int phase = 0,
                           InputFormat format = InputFormat::automatic) {
  ReadOptions options;
  options.format = format;
  options.every = every;
  options.phase = phase;
  return read_sequences(path.string(), options);
}

// File contents and a part of the InputError message that reading them must raise.
using BadContents = std::vector<std::pair<std::string, std::string>>;

// Writes each case's contents to `file` and expects `read_input()` to fail with its message.
template <typename Read>
void expect_errors(const fs::path& file, const BadContents& cases, Read read_input) {
  for (const auto& [contents, message] : cases) {
    write_text(file, contents);
    EXPECT_INPUT_ERROR(read_input(), message);
  }
}

Sequence read_one(const fs::path& path, int every = 1, int phase = 0) {
  auto sequences = read(path, every, phase);
  EXPECT_EQ(sequences.size(), 1u);
  return sequences.front();
}

void expect_same_pose(const Pose& actual, const Pose& expected, double tolerance) {
  EXPECT_LE((actual.R - expected.R).cwiseAbs().maxCoeff(), tolerance);
  EXPECT_LE((actual.t - expected.t).cwiseAbs().maxCoeff(), tolerance);
}

Pose test_pose(int i) {
  return Pose::from_quaternion(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i + 0.1, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(1.5 * i, -0.25 * i * i, 0.125 + i));
}

// --- subsampling and format names -------------------------------------------------------------

TEST(Subsample, KeepsPhasePlusMultiplesOfEvery) {
  EXPECT_EQ(subsample_indices(10, 3, 1), (std::vector<std::size_t>{1, 4, 7}));
  EXPECT_EQ(subsample_indices(10, 1, 0).size(), 10u);
  EXPECT_TRUE(subsample_indices(2, 5, 4).empty());
}

TEST(Subsample, RejectsBadEveryAndPhase) {
  EXPECT_INPUT_ERROR(subsample_indices(10, 0, 0), "--every");
  EXPECT_INPUT_ERROR(subsample_indices(10, 3, 3), "--phase");
  EXPECT_INPUT_ERROR(subsample_indices(10, 3, -1), "--phase");
}

TEST(InputFormatName, ParsesKnownNamesAndRejectsOthers) {
  EXPECT_EQ(parse_input_format("auto"), InputFormat::automatic);
  EXPECT_EQ(parse_input_format("kitti"), InputFormat::kitti);
  EXPECT_EQ(parse_input_format("aisg"), InputFormat::aisg);
  EXPECT_INPUT_ERROR(parse_input_format("euroc"), "euroc");
}

TEST(DetectFormat, FromTheFilesPresent) {
  const fs::path dir = testing::temp_dir("io-detect");
  write_text(dir / "tum/rgb.txt", "");
  write_text(dir / "kitti/sequences/00/calib.txt", "");
  write_text(dir / "seq/calib.txt", "");
  write_text(dir / "seq/times.txt", "");
  write_text(dir / "folder/frames.csv", "");
  write_text(dir / "challenge.csv", "");
  EXPECT_EQ(detect_input_format((dir / "tum").string()), InputFormat::tum);
  EXPECT_EQ(detect_input_format((dir / "kitti").string()), InputFormat::kitti);
  EXPECT_EQ(detect_input_format((dir / "seq").string()), InputFormat::kitti);
  EXPECT_EQ(detect_input_format((dir / "folder").string()), InputFormat::folder);
  EXPECT_EQ(detect_input_format((dir / "challenge.csv").string()), InputFormat::aisg);
}

TEST(DetectFormat, ExplainsWhatItLookedFor) {
  const fs::path dir = testing::temp_dir("io-detect-bad");
  EXPECT_INPUT_ERROR(detect_input_format((dir / "absent").string()), "does not exist");
  fs::create_directories(dir / "empty");
  EXPECT_INPUT_ERROR(read(dir / "empty"), "folder is empty");
  write_text(dir / "other/notes.txt", "");
  const std::string message = testing::input_error([&] { read(dir / "other"); });
  for (const char* looked_for : {"rgb.txt", "calib.txt", "sequences/", "frames.csv", ".csv"}) {
    EXPECT_NE(message.find(looked_for), std::string::npos) << message;
  }
  write_text(dir / "poses.txt", "");
  EXPECT_INPUT_ERROR(read(dir / "poses.txt"), "poses.txt");
}

// --- images and camera files -----------------------------------------------------------------

TEST(LoadGray, ConvertsColourToOneChannel) {
  const fs::path file = testing::temp_dir("io-gray") / "red.png";
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(4, 6, CV_8UC3, cv::Scalar(0, 0, 255))));
  const cv::Mat gray = load_gray(file.string());
  EXPECT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.size(), cv::Size(6, 4));
  EXPECT_NEAR(gray.at<unsigned char>(0, 0), 0.299 * 255, 1.0);  // ITU-R 601 luma of red
}

TEST(LoadGray, RejectsMissingEmptyAndCorruptFiles) {
  const fs::path dir = testing::temp_dir("io-gray-bad");
  EXPECT_INPUT_ERROR(load_gray((dir / "absent.png").string()), "absent.png: image file is missing");
  write_text(dir / "empty.png", "");
  EXPECT_INPUT_ERROR(load_gray((dir / "empty.png").string()), "empty.png: image file is empty");
  write_text(dir / "corrupt.png", "\x89PNG but not really");
  EXPECT_INPUT_ERROR(load_gray((dir / "corrupt.png").string()), "corrupt.png: cannot decode");
}

TEST(CameraJson, RoundTripsEveryField) {
  Camera camera;
  camera.fx = 700.125;
  camera.fy = 701.5;
  camera.cx = 320.25;
  camera.cy = 240.75;
  camera.dist = {-0.1, 0.02, 1e-4, -2e-4, 0.003};
  camera.width = 640;
  camera.height = 480;
  camera.mount =
      CameraMount{1.65, Eigen::Vector3d(0.01, 0.99, 0.04), Eigen::Vector3d(0.0067, -0.0005, 0.001)};
  const std::string file = (testing::temp_dir("io-camera") / "camera.json").string();
  write_camera_json(file, camera);
  const Camera back = read_camera_json(file);
  EXPECT_EQ(back.K(), camera.K());
  EXPECT_EQ(back.dist, camera.dist);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  ASSERT_TRUE(back.mount);
  EXPECT_EQ(back.mount->height_m, 1.65);
  EXPECT_EQ(back.mount->down, camera.mount->down);
  EXPECT_TRUE(
      back.mount->reference_from_camera.isApprox(camera.mount->reference_from_camera, 1e-12));
  camera.mount.reset();  // no mount written, none read
  write_camera_json(file, camera);
  EXPECT_FALSE(read_camera_json(file).mount);
}

TEST(CameraJson, AcceptsTheChallengeKeys) {
  const fs::path dir = testing::temp_dir("io-camera-aisg");
  write_text(dir / "intrinsic_parameters.json",
             R"({"fx": 1000, "fy": 1001, "Cx": 512, "Cy": 384})");
  const Camera camera = read_camera_json(find_camera_file(dir.string()));
  EXPECT_EQ(camera.cx, 512);
  EXPECT_EQ(camera.cy, 384);
  EXPECT_FALSE(camera.has_distortion());
  EXPECT_EQ(camera.width, 0);
}

TEST(CameraJson, RejectsBadFiles) {
  const fs::path file = testing::temp_dir("io-camera-bad") / "camera.json";
  expect_errors(
      file,
      {{R"({"fx": 1, "fy": 1, "cx": 1})", "missing 'cy'"},
       {R"({"fx": "500", "fy": 1, "cx": 1, "cy": 1})", "'fx' must be a number"},
       {R"({"fx": -500, "fy": 500, "cx": 1, "cy": 1})", "focal length must be positive"},
       {R"({"fx": 500, "fy": 500, "cx": 1, "cy": 1, "k1": "x"})", "'k1' must be a number"},
       {R"({"fx": 500, "fy": 500, "cx": 1, "cy": 1, "width": 0, "height": 10})",
        "'width' must be a positive integer"},
       {R"({"fx": 500, "fy": 500, "cx": 1, "cy": 1e999})", "number overflow"},
       {R"({"fx": NaN})", "not valid JSON"},
       {"[500, 500, 1, 1]", "expected a JSON object"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"down": [0, 1, 0]}})",
        "'mount' needs 'height_m'"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"height_m": -1}})",
        "mount height must be a positive"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"height_m": 1, "down": [0, 1]}})",
        "'mount.down' must be an array of three numbers"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"height_m": 1, "down": [0, 0, 0]}})",
        "down vector must be finite and non-zero"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"height_m": 1,
            "reference_from_camera_deg": [0, 1]}})",
        "'mount.reference_from_camera_deg' must be an array of three numbers"},
       {R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "mount": {"height_m": 1,
            "reference_from_camera_deg": [0, 190, 0]}})",
        "reference rotation must be finite and under 180 degrees"}},
      [&] { return read_camera_json(file.string()); });
  fs::remove(file);
  EXPECT_INPUT_ERROR(find_camera_file(file.parent_path().string()),
                     "camera.json and intrinsic_parameters.json");
}

// --- generic folder ---------------------------------------------------------------------------

// A folder of `count` frames 0.7 s apart (irregular in the sub-second part), with ground truth.
Sequence folder_sequence(const fs::path& dir, int count) {
  Sequence sequence;
  sequence.camera.fx = sequence.camera.fy = 20;
  sequence.camera.cx = 8;
  sequence.camera.cy = 6;
  sequence.camera.dist = {0.01, -0.002, 0, 0, 0};
  sequence.ground_truth.emplace();
  for (int i = 0; i < count; ++i) {
    const std::string name = "f" + std::to_string(i) + ".png";
    write_image(dir / "images" / name);
    sequence.frames.push_back(
        {1.6e9 + 0.7 * i + 0.01 * i * i, (dir / "images" / name).string(), name});
    sequence.ground_truth->push_back(test_pose(i));
  }
  return sequence;
}

TEST(FolderFormat, ReadsBackWhatWasWritten) {
  const fs::path dir = testing::temp_dir("io-folder");
  const Sequence written = folder_sequence(dir, 5);
  write_folder_metadata(dir.string(), written);
  const Sequence back = read_one(dir);
  EXPECT_EQ(back.id, dir.filename().string());
  ASSERT_EQ(back.frames.size(), written.frames.size());
  for (std::size_t i = 0; i < back.frames.size(); ++i) {
    EXPECT_EQ(back.frames[i].timestamp, written.frames[i].timestamp);  // bit-identical
    EXPECT_EQ(back.frames[i].name, written.frames[i].name);
    EXPECT_TRUE(fs::equivalent(back.frames[i].image_path, written.frames[i].image_path));
  }
  EXPECT_EQ(back.camera.K(), written.camera.K());
  EXPECT_EQ(back.camera.dist, written.camera.dist);
  EXPECT_EQ(back.camera.width, kWidth);  // from the first image
  EXPECT_EQ(back.camera.height, kHeight);
  ASSERT_TRUE(back.ground_truth.has_value());
  for (std::size_t i = 0; i < back.frames.size(); ++i) {
    expect_same_pose((*back.ground_truth)[i], (*written.ground_truth)[i], 1e-12);
  }
}

TEST(FolderFormat, WithoutGroundTruthRemovesAStaleFile) {
  const fs::path dir = testing::temp_dir("io-folder-nogt");
  Sequence sequence = folder_sequence(dir, 3);
  write_folder_metadata(dir.string(), sequence);
  sequence.ground_truth.reset();
  write_folder_metadata(dir.string(), sequence);
  EXPECT_FALSE(fs::exists(dir / "groundtruth.txt"));
  EXPECT_FALSE(read_one(dir).ground_truth.has_value());
}

TEST(FolderFormat, EverySelectsFramesAndGroundTruthAlike) {
  const fs::path dir = testing::temp_dir("io-folder-every");
  const Sequence written = folder_sequence(dir, 7);
  write_folder_metadata(dir.string(), written);
  fs::remove(dir / "images/f0.png");  // skipped by --phase 1: not needed
  const Sequence back = read_one(dir, 3, 1);
  ASSERT_EQ(back.frames.size(), 2u);  // frames 1 and 4
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t original = 1 + 3 * k;
    EXPECT_EQ(back.frames[k].name, written.frames[original].name);
    EXPECT_EQ(back.frames[k].timestamp, written.frames[original].timestamp);
    expect_same_pose((*back.ground_truth)[k], (*written.ground_truth)[original], 1e-12);
  }
  EXPECT_INPUT_ERROR(read(dir, 3, 0), "f0.png");
  EXPECT_INPUT_ERROR(read(dir, 10, 7), "keeps none of its 7 frames");
}

class FolderBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::temp_dir("io-folder-bad");
    Sequence sequence = folder_sequence(dir_, 3);
    sequence.ground_truth.reset();
    write_folder_metadata(dir_.string(), sequence);
  }
  void write_frames(const std::string& rows) {
    write_text(dir_ / "frames.csv", "filename,timestamp\n" + rows);
  }
  fs::path dir_;
};

TEST_F(FolderBadInput, MissingFramesCsv) {
  fs::remove(dir_ / "frames.csv");
  EXPECT_INPUT_ERROR(read(dir_, 1, 0, InputFormat::folder), "frames.csv: missing");
}

TEST_F(FolderBadInput, FramesCsvProblemsNameTheFileAndLine) {
  expect_errors(
      dir_ / "frames.csv",
      {{"", "frames.csv: empty file"},
       {"filename,timestamp\n", "frames.csv: lists no frames"},
       {"name,time\nf0.png,1\n", "frames.csv: the header has no 'filename' column"},
       {"filename,timestamp\nf0.png,1.0\nf1.png,\n",
        "frames.csv:3: frame 'f1.png' has no timestamp"},
       {"filename,timestamp\nf0.png,1.0\nf1.png\n", "frames.csv:3: expected 2 fields, found 1"},
       {"filename,timestamp\nf0.png,1.0\nf1.png,nan\n",
        "frames.csv:3: timestamp 'nan' is not a finite number"},
       {"filename,timestamp\nf0.png,1.0\nf1.png,1.5s\n",
        "frames.csv:3: timestamp '1.5s' is not a number"},
       {"filename,timestamp\n,1.0\n", "frames.csv:2: row without a filename"},
       {"filename,timestamp\nf0.png,2.0\n# comment\nf1.png,1.0\n",
        "frames.csv:4: timestamp 1 is before the previous one (2)"},
       {"filename,timestamp\nf0.png,2.0\nf1.png,2.0\n", "frames.csv:3: duplicate timestamp 2"},
       {"filename,timestamp\nf0.png,1.0\ngone.png,2.0\n", "gone.png: image of frame 'gone.png'"}},
      [&] { return read(dir_); });
}

TEST_F(FolderBadInput, ImagesMissingFromFramesCsvAreIgnored) {
  write_frames("f1.png,5.0\n");
  const Sequence sequence = read_one(dir_);
  ASSERT_EQ(sequence.frames.size(), 1u);
  EXPECT_EQ(sequence.frames[0].name, "f1.png");
}

TEST_F(FolderBadInput, FramesCsvSavedBySpreadsheetsWithByteOrderMarkAndCrlf) {
  write_text(dir_ / "frames.csv",
             "\xEF\xBB\xBF"
             "filename,timestamp\r\nf0.png,1.0\r\nf1.png,+2.5\r\n");
  const Sequence sequence = read_one(dir_);
  ASSERT_EQ(sequence.frames.size(), 2u);
  EXPECT_EQ(sequence.frames[1].name, "f1.png");
  EXPECT_EQ(sequence.frames[1].timestamp, 2.5);
}

TEST_F(FolderBadInput, CorruptOrEmptyFirstImage) {
  write_text(dir_ / "images/f0.png", "");
  EXPECT_INPUT_ERROR(read(dir_), "f0.png: image file is empty");
  write_text(dir_ / "images/f0.png", "not a png");
  EXPECT_INPUT_ERROR(read(dir_), "f0.png: cannot decode image");
}

TEST_F(FolderBadInput, GroundTruthNotAtTheFrameTimes) {
  write_frames("f0.png,1.0\nf1.png,2.0\n");
  write_text(dir_ / "groundtruth.txt", "1.0 0 0 0 0 0 0 1\n2.00001 0 0 0 0 0 0 1\n");
  EXPECT_INPUT_ERROR(read(dir_), "groundtruth.txt: no pose within 1e-6 s of frame 'f1.png'");
}

TEST_F(FolderBadInput, NaNInGroundTruth) {
  write_frames("f0.png,1.0\n");
  write_text(dir_ / "groundtruth.txt", "1.0 0 nan 0 0 0 0 1\n");
  EXPECT_INPUT_ERROR(read(dir_), "groundtruth.txt: line 1: 'nan' is not a finite number");
}

TEST_F(FolderBadInput, CameraInconsistentWithTheImages) {
  write_text(dir_ / "camera.json",
             R"({"fx": 20, "fy": 20, "cx": 8, "cy": 6, "width": 640, "height": 480})");
  EXPECT_INPUT_ERROR(read(dir_), "camera.json: gives the image size 640x480 but");
  write_text(dir_ / "camera.json", R"({"fx": 20, "fy": 20, "cx": 80, "cy": 6})");
  EXPECT_INPUT_ERROR(read(dir_), "camera.json: principal point lies outside the image");
  fs::remove(dir_ / "camera.json");
  EXPECT_INPUT_ERROR(read(dir_), "no camera file");
}

// --- KITTI ------------------------------------------------------------------------------------

const char* kKittiCalib =
    "P0: 7.0e+02 0 6.0e+00 0 0 7.1e+02 5.0e+00 0 0 0 1 0\n"
    "P1: 7.0e+02 0 6.0e+00 -3.8e+02 0 7.1e+02 5.0e+00 0 0 0 1 0\n";

std::string kitti_pose_line(const Pose& pose) {
  std::ostringstream line;
  line.precision(17);
  for (int r = 0; r < 3; ++r) {
    line << pose.R(r, 0) << ' ' << pose.R(r, 1) << ' ' << pose.R(r, 2) << ' ' << pose.t(r) << ' ';
  }
  return line.str() + "\n";
}

// root/sequences/03 with `stamps` timestamps, images for `images`, root/poses/03.txt.
fs::path kitti_fixture(const std::string& name, int stamps, const std::vector<int>& images) {
  const fs::path root = testing::temp_dir(name);
  const fs::path dir = root / "sequences/03";
  write_text(dir / "calib.txt", kKittiCalib);
  std::string times, poses;
  for (int i = 0; i < stamps; ++i) {
    times += std::to_string(0.1 * i) + "\n";
    poses += kitti_pose_line(test_pose(i));
  }
  write_text(dir / "times.txt", times);
  write_text(root / "poses/03.txt", poses);
  for (int i : images) {
    char file[16];
    std::snprintf(file, sizeof file, "%06d.png", i);
    write_image(dir / "image_0" / file);
  }
  return root;
}

TEST(KittiFormat, EndsAtTheLastImageAndTakesPosesByIndex) {
  const fs::path root = kitti_fixture("io-kitti", 12, {0, 1, 2, 3, 4, 5, 6, 7});
  for (const fs::path& input : {root, root / "sequences", root / "sequences/03"}) {
    const Sequence sequence = read_one(input);
    EXPECT_EQ(sequence.id, "03");
    ASSERT_EQ(sequence.frames.size(), 8u) << input;
    EXPECT_EQ(sequence.frames[7].name, "000007.png");
    EXPECT_DOUBLE_EQ(sequence.frames[7].timestamp, 0.7);
    ASSERT_TRUE(sequence.ground_truth.has_value());
    expect_same_pose(sequence.ground_truth->at(7), test_pose(7), 1e-15);
    EXPECT_EQ(sequence.camera.fx, 700);
    EXPECT_EQ(sequence.camera.fy, 710);
    EXPECT_EQ(sequence.camera.cx, 6);
    EXPECT_EQ(sequence.camera.cy, 5);
    EXPECT_EQ(sequence.camera.width, kWidth);
  }
  fs::remove(root / "poses/03.txt");
  EXPECT_FALSE(read_one(root).ground_truth.has_value());
}

TEST(KittiFormat, FramesThatEverySkipsNeedNoImage) {
  const fs::path root = kitti_fixture("io-kitti-every", 12, {1, 4, 7, 9});
  const Sequence sequence = read_one(root, 3, 1);
  ASSERT_EQ(sequence.frames.size(), 3u);  // 1, 4, 7: frame 10 lies beyond the last image
  EXPECT_EQ(sequence.frames[2].name, "000007.png");
  expect_same_pose(sequence.ground_truth->at(2), test_pose(7), 1e-15);
  EXPECT_INPUT_ERROR(read(root, 3, 0), "000000.png: image of frame '000000.png'");
  fs::remove(root / "sequences/03/image_0/000004.png");
  EXPECT_INPUT_ERROR(read(root, 3, 1), "000004.png: image of frame '000004.png'");
}

TEST(KittiFormat, RejectsInconsistentFiles) {
  const fs::path root = kitti_fixture("io-kitti-bad", 4, {0, 1, 2});
  const fs::path dir = root / "sequences/03";
  write_image(dir / "image_0/000004.png");
  EXPECT_INPUT_ERROR(read(root), "000004.png: has no timestamp");
  fs::remove(dir / "image_0/000004.png");

  write_text(root / "poses/03.txt", kitti_pose_line(test_pose(0)));
  EXPECT_INPUT_ERROR(read(root), "03.txt: has 1 poses but times.txt has 4 timestamps");
  write_text(root / "poses/03.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_INPUT_ERROR(read(root), "03.txt: line 1: 'nan' is not a finite number");
  fs::remove(root / "poses/03.txt");

  const auto read_root = [&] { return read(root); };
  expect_errors(dir / "times.txt",
                {{"0\n0.2\n0.1\n0.3\n", "times.txt:3: timestamp 0.1 is before"},
                 {"0\n0.1\n\n0.1\n0.3\n", "times.txt:4: duplicate timestamp 0.1"},
                 {"0\n0.1\ninf\n0.3\n", "times.txt:3: timestamp 'inf' is not a finite number"},
                 {"\n", "times.txt: holds no timestamps"}},
                read_root);
  write_text(dir / "times.txt", "0\n0.1\n0.2\n0.3\n");
  expect_errors(
      dir / "calib.txt",
      {{"P1: 1 0 0 0 0 1 0 0 0 0 1 0\n", "calib.txt: no P0 line"},
       {"P0: 700 0 6 0 0 700 5 0 0 0 1\n", "calib.txt:1: P0 needs 12 numbers"},
       {"P0: 0 0 6 0 0 700 5 0 0 0 1 0\n", "calib.txt: focal length must be positive"},
       {"P0: 700 0 6 0 0 700 500 0 0 0 1 0\n", "calib.txt: principal point lies outside"}},
      read_root);
  write_text(dir / "calib.txt", kKittiCalib);

  fs::remove_all(dir / "image_0");
  fs::create_directories(dir / "image_0");
  EXPECT_INPUT_ERROR(read(root), "image_0: no images");
}

TEST(KittiFormat, AskForOneOfSeveralSequences) {
  const fs::path root = kitti_fixture("io-kitti-several", 3, {0, 1, 2});
  fs::copy(root / "sequences/03", root / "sequences/05", fs::copy_options::recursive);
  EXPECT_INPUT_ERROR(read(root), "holds several KITTI sequences (03, 05)");
  EXPECT_EQ(read_one(root / "sequences/05").id, "05");
  EXPECT_INPUT_ERROR(read(root / "poses", 1, 0, InputFormat::kitti),
                     "not a KITTI odometry sequence");
}

// --- TUM RGB-D --------------------------------------------------------------------------------

// Ground truth at 100 Hz from t = 10 to 11 s: translation (t, 0, 0), rotation t - 10 rad about z.
fs::path tum_fixture(const std::string& name, const std::vector<double>& frame_stamps) {
  const fs::path dir = testing::temp_dir(name);
  std::string rgb = "# color images\n# timestamp filename\n";
  for (double stamp : frame_stamps) {
    const std::string file = "rgb/" + std::to_string(stamp) + ".png";
    rgb += std::to_string(stamp) + " " + file + "\n";
    write_image(dir / file);
  }
  write_text(dir / "rgb.txt", rgb);
  std::ostringstream truth;
  truth.precision(17);
  truth << "# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i <= 100; ++i) {
    const double t = 10 + 0.01 * i;
    truth << t << ' ' << t << " 0 0 0 0 " << std::sin((t - 10) / 2) << ' ' << std::cos((t - 10) / 2)
          << '\n';
  }
  write_text(dir / "groundtruth.txt", truth.str());
  write_text(dir / "camera.json", R"({"fx": 20, "fy": 20, "cx": 8, "cy": 6})");
  return dir;
}

TEST(TumFormat, InterpolatesGroundTruthAndTakesTheNearestAtTheEnds) {
  const std::vector<double> stamps = {9.95, 10.123, 10.5, 11.08};
  const Sequence sequence = read_one(tum_fixture("io-tum", stamps));
  ASSERT_EQ(sequence.frames.size(), 4u);
  EXPECT_EQ(sequence.frames[1].name, "rgb/10.123000.png");
  EXPECT_EQ(sequence.frames[1].timestamp, 10.123);
  ASSERT_TRUE(sequence.ground_truth.has_value());
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const double expected = std::clamp(stamps[i], 10.0, 11.0);  // before / after: nearest pose
    const Pose& pose = sequence.ground_truth->at(i);
    EXPECT_NEAR(pose.t.x(), expected, 1e-9) << i;
    EXPECT_NEAR(rotation_angle(pose.R), expected - 10, 1e-9) << i;
    EXPECT_NEAR(pose.R(1, 0), std::sin(expected - 10), 1e-9) << i;
  }
}

TEST(TumFormat, WithoutGroundTruth) {
  const fs::path dir = tum_fixture("io-tum-nogt", {10.2, 10.4});
  fs::remove(dir / "groundtruth.txt");
  EXPECT_FALSE(read_one(dir).ground_truth.has_value());
}

TEST(TumFormat, RejectsBadInput) {
  const fs::path dir = tum_fixture("io-tum-bad", {10.2, 11.5});
  EXPECT_INPUT_ERROR(read(dir),
                     "groundtruth.txt: no pose within 0.1 s of frame 'rgb/11.500000.png'");
  EXPECT_EQ(read_one(dir, 2, 0).frames.size(), 1u);  // the frame without a pose is not kept
  expect_errors(
      dir / "rgb.txt",
      {{"10.2 rgb/10.200000.png\n10.1 rgb/11.500000.png\n", "rgb.txt:2: timestamp 10.1 is before"},
       {"10.2\n", "rgb.txt:1: expected 'timestamp filename'"},
       {"# nothing\n", "rgb.txt: lists no frames"},
       {"10.2 rgb/gone.png\n", "gone.png: image of frame 'rgb/gone.png'"},
       // Found by fuzz_tum_rgb: a name too long for the file system threw filesystem_error.
       {"10.2 " + std::string(300, 'n') + ".png\n", "is missing"}},
      [&] { return read(dir); });
  write_text(dir / "rgb.txt", "10.2 rgb/10.200000.png\n");
  fs::remove(dir / "camera.json");
  EXPECT_INPUT_ERROR(read(dir), "no camera file");
}

// --- AISG-SLA challenge CSV ------------------------------------------------------------------

TEST(AisgFormat, OneSequencePerTrajectoryWithPoseColumnsAsGroundTruth) {
  const fs::path dir = testing::temp_dir("io-aisg");
  write_text(dir / "intrinsic_parameters.json", R"({"fx": 20, "fy": 20, "Cx": 8, "Cy": 6})");
  write_image(dir / "images/a0.jpg");
  write_image(dir / "images/a1.jpg");
  write_image(dir / "7/b0.jpg");
  write_image(dir / "b1.jpg");
  write_text(dir / "poses.csv",
             "Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch,Yaw\n"
             "a0.jpg,3,100.0,1,2,3,10,20,30\n"
             "b0.jpg,7,50.5,4,5,6,-5,0,90\n"
             "a1.jpg,3,101.0,1.5,2,3,10,20,40\n"
             "b1.jpg,7,51.5,4,6,6,-5,1,90\n");
  const auto sequences = read(dir / "poses.csv");
  ASSERT_EQ(sequences.size(), 2u);
  EXPECT_EQ(sequences[0].id, "3");
  EXPECT_EQ(sequences[1].id, "7");
  EXPECT_TRUE(fs::equivalent(sequences[0].frames[1].image_path, dir / "images/a1.jpg"));
  EXPECT_TRUE(fs::equivalent(sequences[1].frames[0].image_path, dir / "7/b0.jpg"));
  EXPECT_TRUE(fs::equivalent(sequences[1].frames[1].image_path, dir / "b1.jpg"));
  EXPECT_EQ(sequences[1].frames[1].timestamp, 51.5);
  EXPECT_EQ(sequences[1].camera.cx, 8);
  ASSERT_TRUE(sequences[1].ground_truth.has_value());
  expect_same_pose(sequences[1].ground_truth->at(0), pose_from_aisg(4, 5, 6, -5, 0, 90), 1e-15);
  expect_same_pose(sequences[0].ground_truth->at(1), pose_from_aisg(1.5, 2, 3, 10, 20, 40), 1e-15);

  const auto second_only = read(dir / "poses.csv", 2, 1);
  EXPECT_EQ(second_only[0].frames.front().name, "a1.jpg");
  expect_same_pose(second_only[1].ground_truth->front(), pose_from_aisg(4, 6, 6, -5, 1, 90), 1e-15);
}

TEST(AisgFormat, TestCsvWithoutPoses) {
  const fs::path dir = testing::temp_dir("io-aisg-test");
  write_text(dir / "camera.json", R"({"fx": 20, "fy": 20, "cx": 8, "cy": 6})");
  write_image(dir / "x.png");
  write_image(dir / "y.png");
  write_text(dir / "test.csv", "Filename,TrajectoryId,Timestamp\nx.png,1,0.5\ny.png,1,1.25\n");
  const Sequence sequence = read_one(dir / "test.csv");
  EXPECT_EQ(sequence.frames.size(), 2u);
  EXPECT_FALSE(sequence.ground_truth.has_value());
}

TEST(AisgFormat, RejectsBadInput) {
  const fs::path dir = testing::temp_dir("io-aisg-bad");
  write_text(dir / "camera.json", R"({"fx": 20, "fy": 20, "cx": 8, "cy": 6})");
  write_image(dir / "x.png");
  const std::string header = "Filename,TrajectoryId,Timestamp\n";
  expect_errors(
      dir / "test.csv",
      {{header + "x.png,1,0.5\nz.png,1,1.25\n",
        "z.png: image of frame 'z.png' of trajectory 1 is missing (also looked in images/ and 1/)"},
       {header + "x.png,1,0.5\nx.png,2,0.1\nx.png,1,0.5\n", "test.csv:4: duplicate timestamp 0.5"},
       {header + "x.png,1,\n", "test.csv:2: frame 'x.png' has no timestamp"},
       // Found by fuzz_aisg_csv: a name too long for the file system threw filesystem_error.
       {header + std::string(300, 'n') + ".png,1,0.5\n", "is missing (also looked in images/"},
       {header + "x.png,,1\n", "test.csv:2: row without a Filename or TrajectoryId"},
       {"Filename,Timestamp\nx.png,1\n", "the header has no 'TrajectoryId' column"},
       {header, "test.csv: lists no frames"},
       {"Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch,Yaw\n"
        "x.png,1,0.5,0,0,nan,0,0,0\n",
        "test.csv: line 2: 'nan' is not a finite number"}},
      [&] { return read(dir / "test.csv"); });
}

// --- real data from ../shared ------------------------------------------------------------------

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(SharedKitti, OneHertzPhasesCoverAllPairs) {
  MATCHLOC_REQUIRE_SHARED("data/kitti");
  const fs::path root = testing::shared_path("data/kitti");
  const auto times = lines_of(root / "sequences/07/times.txt");
  const auto poses = lines_of(root / "poses/07.txt");
  std::size_t pairs = 0;
  for (int phase = 0; phase < 10; ++phase) {
    const Sequence sequence = read_one(root, 10, phase);
    // 160 images (000000-000159) at 10 Hz: 16 frames, 15 pairs i -> i+10 per phase.
    EXPECT_EQ(sequence.frames.size(), 16u) << "phase " << phase;
    pairs += sequence.frames.size() - 1;
    for (std::size_t k = 0; k < sequence.frames.size(); ++k) {
      const std::size_t index = static_cast<std::size_t>(phase) + 10 * k;
      EXPECT_EQ(sequence.frames[k].timestamp, std::stod(times.at(index)));
    }
    EXPECT_EQ(sequence.ground_truth->size(), sequence.frames.size());
  }
  EXPECT_EQ(pairs, 150u);

  const Sequence sequence = read_one(root / "sequences/07", 10, 0);
  EXPECT_EQ(sequence.frames[1].name, "000010.png");
  std::istringstream line10(poses.at(10));
  Eigen::Matrix<double, 3, 4> expected;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) line10 >> expected(r, c);
  }
  EXPECT_EQ(sequence.ground_truth->at(1).R, expected.leftCols<3>());
  EXPECT_EQ(sequence.ground_truth->at(1).t, expected.col(3));
  EXPECT_DOUBLE_EQ(sequence.camera.fx, 707.0912);
  EXPECT_DOUBLE_EQ(sequence.camera.cy, 183.1104);
  EXPECT_EQ(sequence.camera.width, 1226);
  EXPECT_EQ(sequence.camera.height, 370);
}

TEST(SharedTum, SeventeenFramesWithGroundTruth) {
  MATCHLOC_REQUIRE_SHARED("data/tum");
  const fs::path dir = testing::shared_path("data/tum");
  const Sequence sequence = read_one(dir);
  ASSERT_EQ(sequence.frames.size(), 17u);
  EXPECT_EQ(sequence.frames.front().timestamp, 1341847980.722988);
  ASSERT_TRUE(sequence.ground_truth.has_value());
  // The first frame is 67 ms before the ground truth starts: it takes the first pose.
  const Trajectory truth = read_trajectories((dir / "groundtruth.txt").string()).front();
  expect_same_pose(sequence.ground_truth->front(), truth.poses.front(), 1e-12);
  // The others lie between poses 10 ms apart: within the motion of one mocap interval.
  for (std::size_t i = 1; i < sequence.frames.size(); ++i) {
    const auto after =
        std::upper_bound(truth.stamps.begin(), truth.stamps.end(), sequence.frames[i].timestamp);
    ASSERT_NE(after, truth.stamps.end());
    const Pose& next = truth.poses[static_cast<std::size_t>(after - truth.stamps.begin())];
    EXPECT_LT((sequence.ground_truth->at(i).t - next.t).norm(), 0.01) << i;
    EXPECT_LT(rotation_angle(sequence.ground_truth->at(i).R.transpose() * next.R), 0.01) << i;
  }
  EXPECT_EQ(sequence.camera.fx, 535.4);
  EXPECT_EQ(sequence.camera.width, 640);
  EXPECT_EQ(sequence.camera.height, 480);
}

}  // namespace
}  // namespace matchloc::io
