// Inputs without frames.csv: a plain folder of images (natural order, timestamps from --fps,
// file names or EXIF; the camera from --camera, camera.json or EXIF) and a video file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/exif.h"
#include "io/sequence.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::io {
namespace {

namespace fs = std::filesystem;

cv::Mat texture(int seed, int width = 64, int height = 48) {
  cv::Mat image(height, width, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  return image;
}

void write_png(const fs::path& file, int seed = 1) {
  fs::create_directories(file.parent_path());
  ASSERT_TRUE(cv::imwrite(file.string(), texture(seed)));
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

// Little-endian helpers for the EXIF block below.
void put16(std::string& s, int v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& s, std::uint32_t v) {
  put16(s, static_cast<int>(v & 0xffff));
  put16(s, static_cast<int>(v >> 16));
}
void entry(std::string& s, int tag, int type, std::uint32_t count, std::uint32_t value) {
  put16(s, tag);
  put16(s, type);
  put32(s, count);
  put32(s, value);
}

// A JPEG with an APP1 EXIF block written by hand (TIFF little-endian: IFD0 pointing to an Exif
// IFD with DateTimeOriginal, SubSecTimeOriginal and FocalLengthIn35mmFilm), independent of the
// library that reads it.
void write_jpeg_with_exif(const fs::path& file, const std::string& date_time,
                          const std::string& subsec, int focal_35mm, int seed = 1) {
  std::string tiff = "II";
  put16(tiff, 42);
  put32(tiff, 8);
  put16(tiff, 1);                 // IFD0 at 8: one entry
  entry(tiff, 0x8769, 4, 1, 26);  // ExifIFDPointer, LONG -> 8 + 2 + 12 + 4
  put32(tiff, 0);
  put16(tiff, 3);                     // Exif IFD at 26: three entries, sorted by tag
  entry(tiff, 0x9003, 2, 20, 68);     // DateTimeOriginal, ASCII, at 26 + 2 + 36 + 4
  std::string subsec_value = subsec;  // up to 3 characters + NUL: stored in the entry
  subsec_value.resize(4, '\0');
  put16(tiff, 0x9291);
  put16(tiff, 2);
  put32(tiff, static_cast<std::uint32_t>(subsec.size() + 1));
  tiff += subsec_value;
  entry(tiff, 0xA405, 3, 1, static_cast<std::uint32_t>(focal_35mm));  // SHORT, in place
  put32(tiff, 0);
  tiff += date_time;
  tiff += '\0';
  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", texture(seed), jpeg));
  const std::string app1 = std::string("Exif\0\0", 6) + tiff;
  const std::size_t length = app1.size() + 2;
  std::string bytes(jpeg.begin(), jpeg.begin() + 2);  // SOI
  bytes += "\xff\xe1";
  bytes += static_cast<char>(length >> 8);
  bytes += static_cast<char>(length & 0xff);
  bytes += app1;
  bytes.append(jpeg.begin() + 2, jpeg.end());
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << bytes;
}

Sequence read_one(const fs::path& path, ReadOptions options = {}) {
  std::vector<Sequence> sequences = read_sequences(path.string(), options);
  EXPECT_EQ(sequences.size(), 1u);
  return sequences.front();
}

std::vector<std::string> names(const Sequence& sequence) {
  std::vector<std::string> out;
  for (const Frame& frame : sequence.frames) out.push_back(frame.name);
  return out;
}

TEST(NaturalOrder, DigitRunsCompareByValue) {
  std::vector<std::string> files = {"frame_10.png", "frame_9.png",   "frame_1.png",
                                    "a.png",        "frame_010.png", "frame_2.jpg"};
  std::sort(files.begin(), files.end(), natural_less);
  EXPECT_EQ(files, (std::vector<std::string>{"a.png", "frame_1.png", "frame_2.jpg", "frame_9.png",
                                             "frame_10.png", "frame_010.png"}));
  EXPECT_FALSE(natural_less("x.png", "x.png"));
}

TEST(StampFromFileName, LastNumberInSecondsOrUnixTime) {
  const auto stamp = [](const std::string& name) { return stamp_from_file_name(name).value(); };
  EXPECT_DOUBLE_EQ(stamp("000123.png"), 123);
  EXPECT_DOUBLE_EQ(stamp("frame_12.5.jpg"), 12.5);
  EXPECT_DOUBLE_EQ(stamp("cam2_frame_0007.jpeg"), 7);
  EXPECT_NEAR(stamp("1341847980.722988.png"), 1341847980.722988, 1e-6);
  EXPECT_NEAR(stamp("1700000000123.jpg"), 1700000000.123, 1e-6);           // ms
  EXPECT_NEAR(stamp("1700000000123456.png"), 1700000000.123456, 1e-6);     // us
  EXPECT_NEAR(stamp("1700000000123456789.png"), 1700000000.123457, 1e-6);  // ns
  EXPECT_FALSE(stamp_from_file_name("cover.png").has_value());
}

TEST(Exif, TimeAndFocalConversions) {
  // 2023-05-12T10:15:30Z is 1683886530 s after the epoch.
  EXPECT_DOUBLE_EQ(exif_time_seconds("2023:05:12 10:15:30", "25").value(), 1683886530.25);
  EXPECT_DOUBLE_EQ(exif_time_seconds("2023:05:12 10:15:30", "").value(), 1683886530);
  EXPECT_FALSE(exif_time_seconds("0000:00:00 00:00:00", "").has_value());
  EXPECT_FALSE(exif_time_seconds("2023-05-12 10:15:30", "").has_value());
  EXPECT_FALSE(exif_time_seconds("2023:05:12 10:15:30", "2x").has_value());
  // A 3:2 image: 36 mm equivalent spans the width.
  EXPECT_NEAR(focal_px_from_35mm(36, 3000, 2000), 3000, 1e-9);
  EXPECT_NEAR(focal_px_from_35mm(28, 1920, 1080), 28 * std::hypot(1920, 1080) / std::hypot(36, 24),
              1e-9);
}

TEST(Exif, ReadsTheTagsOfAJpeg) {
  const fs::path file = testing::temp_dir("io-exif") / "photo.jpg";
  write_jpeg_with_exif(file, "2023:05:12 10:15:30", "125", 28);
  const ExifInfo info = read_exif(file.string());
  ASSERT_TRUE(info.time_s.has_value());
  EXPECT_DOUBLE_EQ(*info.time_s, 1683886530.125);
  EXPECT_EQ(info.focal_35mm, 28.0);
  write_png(file.parent_path() / "plain.png");
  EXPECT_FALSE(read_exif((file.parent_path() / "plain.png").string()).time_s.has_value());
}

TEST(ImageFolder, TimestampsFromFpsElseFromTheFileNames) {
  const fs::path dir = testing::temp_dir("io-images-stamps");
  for (const char* name : {"frame_10.png", "frame_2.png", "frame_1.png"}) write_png(dir / name);
  ReadOptions options;
  options.camera = parse_camera_flag("50,50,32,24");
  EXPECT_EQ(detect_input_format(dir.string()), InputFormat::images);
  const Sequence named = read_one(dir, options);
  EXPECT_EQ(names(named), (std::vector<std::string>{"frame_1.png", "frame_2.png", "frame_10.png"}));
  EXPECT_EQ(named.stamps_from, StampSource::file_names);
  EXPECT_DOUBLE_EQ(named.frames[2].timestamp, 10);
  EXPECT_EQ(named.camera_from, CameraSource::flag);
  EXPECT_EQ(named.camera.width, 64);

  options.fps = 2;
  const Sequence timed = read_one(dir, options);
  EXPECT_EQ(timed.stamps_from, StampSource::fps);
  EXPECT_DOUBLE_EQ(timed.frames[1].timestamp, 0.5);
  EXPECT_DOUBLE_EQ(timed.frames[2].timestamp, 1.0);

  options.every = 2;  // --every applies after the listing
  EXPECT_EQ(names(read_one(dir, options)),
            (std::vector<std::string>{"frame_1.png", "frame_10.png"}));
}

TEST(ImageFolder, ExifGivesTimestampsAndAFocalLengthWithAWarning) {
  const fs::path dir = testing::temp_dir("io-images-exif");
  write_jpeg_with_exif(dir / "images/b.jpg", "2023:05:12 10:15:31", "5", 36, 2);
  write_jpeg_with_exif(dir / "images/a.jpg", "2023:05:12 10:15:30", "25", 36, 1);
  const Sequence sequence = read_one(dir);
  EXPECT_EQ(sequence.stamps_from, StampSource::exif);
  ASSERT_EQ(sequence.frames.size(), 2u);
  EXPECT_NEAR(sequence.frames[1].timestamp - sequence.frames[0].timestamp, 1.25, 1e-9);
  EXPECT_EQ(sequence.camera_from, CameraSource::exif);
  EXPECT_NEAR(sequence.camera.fx, focal_px_from_35mm(36, 64, 48), 1e-9);
  EXPECT_DOUBLE_EQ(sequence.camera.cx, 31.5);
  ASSERT_EQ(sequence.warnings.size(), 1u);
  EXPECT_NE(sequence.warnings[0].find("EXIF"), std::string::npos) << sequence.warnings[0];
}

TEST(ImageFolder, CameraJsonElseUnknownOnlyWhenAllowed) {
  const fs::path dir = testing::temp_dir("io-images-camera");
  write_png(dir / "0.png", 1);
  write_png(dir / "1.png", 2);
  testing::expect_input_error([&] { read_one(dir); },
                              {dir.string(), "no focal length", "--camera"});
  ReadOptions options;
  options.allow_unknown_focal = true;
  const Sequence unknown = read_one(dir, options);
  EXPECT_EQ(unknown.camera_from, CameraSource::unknown);
  EXPECT_DOUBLE_EQ(unknown.camera.cx, 31.5);
  EXPECT_DOUBLE_EQ(unknown.camera.cy, 23.5);
  write_text(dir / "camera.json", R"({"fx": 40, "fy": 41, "cx": 30, "cy": 20})");
  const Sequence calibrated = read_one(dir);
  EXPECT_EQ(calibrated.camera_from, CameraSource::file);
  EXPECT_DOUBLE_EQ(calibrated.camera.fy, 41);
}

TEST(ImageFolder, BadInputNamesTheProblem) {
  const fs::path dir = testing::temp_dir("io-images-bad");
  write_text(dir / "notes/readme.txt", "");
  testing::expect_input_error([&] { detect_input_format((dir / "notes").string()); },
                              {"images", ".png"});
  ReadOptions images;
  images.format = InputFormat::images;
  testing::expect_input_error([&] { read_one(dir / "notes", images); }, {"holds no images"});
  write_png(dir / "named/cover.png", 1);
  write_png(dir / "named/back.png", 2);
  testing::expect_input_error([&] { read_one(dir / "named"); },
                              {"no timestamps", "holds no number", "EXIF", "--fps"});
  write_png(dir / "same/a_1.png", 1);
  write_png(dir / "same/b_1.png", 2);
  testing::expect_input_error([&] { read_one(dir / "same"); }, {"b_1.png is not after a_1.png"});
  ReadOptions fps;
  fps.fps = -1;
  testing::expect_input_error([&] { read_one(dir / "same", fps); }, {"--fps"});
}

TEST(CameraFlag, FourOrNineValues) {
  const Camera four = parse_camera_flag("700,701,600.5,180");
  EXPECT_DOUBLE_EQ(four.fy, 701);
  EXPECT_DOUBLE_EQ(four.cx, 600.5);
  const Camera nine = parse_camera_flag("700,700,600,180,-0.1,0.01,0,0,0.001");
  EXPECT_DOUBLE_EQ(nine.dist[0], -0.1);
  EXPECT_DOUBLE_EQ(nine.dist[4], 0.001);
  EXPECT_EQ(parse_camera_flag(to_string(nine)).dist, nine.dist);
  testing::expect_input_error([] { parse_camera_flag("700,700,600"); }, {"--camera", "3 values"});
  testing::expect_input_error([] { parse_camera_flag("700,x,600,180"); }, {"--camera", "'x'"});
  testing::expect_input_error([] { parse_camera_flag("-700,700,600,180"); }, {"--camera"});
}

TEST(ImageFolder, FpsIsRefusedWhereTheFormatListsTimes) {
  const fs::path dir = testing::temp_dir("io-fps-listed");
  write_png(dir / "images/f0.png");
  write_text(dir / "frames.csv", "filename,timestamp\nf0.png,0\n");
  write_text(dir / "camera.json", R"({"fx": 40, "fy": 40, "cx": 30, "cy": 20})");
  ReadOptions options;
  options.fps = 1;
  testing::expect_input_error([&] { read_one(dir, options); }, {"--fps", "folder"});
}

// A 10 fps MJPG video of textured frames, each frame with a bright square at the column of its
// index so that decoded frames can be told apart.
fs::path write_video(const fs::path& file, int frames) {
  cv::VideoWriter writer(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                         cv::Size(64, 48), false);
  EXPECT_TRUE(writer.isOpened());
  for (int k = 0; k < frames; ++k) {
    cv::Mat image = texture(k);
    image.colRange(2 * k, 2 * k + 2).setTo(255);
    writer.write(image);
  }
  return file;
}

TEST(Video, EveryFrameOrTheNearestToEachStep) {
  const fs::path dir = testing::temp_dir("io-video");
  const fs::path video = write_video(dir / "drive.avi", 20);
  ReadOptions options;
  options.camera = parse_camera_flag("50,50,32,24");
  options.video_cache_dir = (dir / "cache").string();
  EXPECT_EQ(detect_input_format(video.string()), InputFormat::video);
  const Sequence all = read_one(video, options);
  EXPECT_EQ(all.stamps_from, StampSource::container);
  ASSERT_EQ(all.frames.size(), 20u);
  for (std::size_t k = 0; k < all.frames.size(); ++k)
    EXPECT_NEAR(all.frames[k].timestamp, 0.1 * k, 1e-3) << k;
  EXPECT_EQ(all.camera.width, 64);
  // The decoded frame shows its own index's square (MJPG is lossy: compare to a margin).
  const cv::Mat seventh = cv::imread(all.frames[7].image_path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(seventh.empty());
  EXPECT_GT(cv::mean(seventh.colRange(14, 16))[0], 200);

  options.fps = 3;  // steps of 1/3 s from 0: the nearest frames are 0, 3, 7, 10, 13, 17
  const Sequence sampled = read_one(video, options);
  const std::vector<double> expected = {0, 0.3, 0.7, 1.0, 1.3, 1.7};
  ASSERT_EQ(sampled.frames.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(sampled.frames[k].timestamp, expected[k], 1e-3) << k;
  EXPECT_NE(sampled.frames[0].image_path.substr(0, sampled.frames[0].image_path.rfind('/')),
            all.frames[0].image_path.substr(0, all.frames[0].image_path.rfind('/')))
      << "another rate decodes into another folder";

  // An unchanged call reads the decoded frames back instead of decoding again.
  const auto decoded = fs::last_write_time(sampled.frames[0].image_path);
  EXPECT_EQ(fs::last_write_time(read_one(video, options).frames[0].image_path), decoded);
}

TEST(Video, UnreadableOrUncalibratedVideoIsAnInputError) {
  const fs::path dir = testing::temp_dir("io-video-bad");
  write_text(dir / "broken.mp4", "not a video at all");
  ReadOptions options;
  options.video_cache_dir = (dir / "cache").string();
  testing::expect_input_error([&] { read_one(dir / "broken.mp4", options); },
                              {(dir / "broken.mp4").string(), "cannot be opened as a video"});
  testing::expect_input_error([&] { read_one(dir / "absent.mp4", options); }, {"absent.mp4"});
  const fs::path video = write_video(dir / "drive.avi", 3);
  testing::expect_input_error([&] { read_one(video, options); }, {"no focal length"});
}

}  // namespace
}  // namespace matchloc::io
