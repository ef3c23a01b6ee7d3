// `matchloc calibrate INPUT`: the camera's mount (height above the road, the road's normal, the
// rotation to the ground truth's frame) from a sequence with ground truth, into a camera.json.
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "core/error.h"
#include "core/pose.h"
#include "matchers/factory.h"
#include "pipeline/calibration.h"

namespace matchloc::cli {

void add_calibrate_command(CLI::App& app) {
  struct Flags {
    std::string input, out, matcher = "sift", format = "auto", frames;
    int every = 1, phase = 0;
    std::vector<double> down;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "calibrate",
      "The camera's height above the road, the road's normal and the rotation from the camera's "
      "frame to the ground truth's, from a sequence with ground truth, into a camera.json that "
      "--scale-source ground|auto then uses and whose reference frame runs report poses in");
  command->add_option("input", flags->input, "A sequence with ground truth (any run input)")
      ->required();
  command->add_option("-o,--out", flags->out,
                      "The camera.json to write (default: the input folder's camera.json, "
                      "where it has one)");
  command->add_option("--format", flags->format, "Input format, as for run")->capture_default_str();
  command->add_option("--matcher", flags->matcher, "Matcher")->capture_default_str();
  command->add_option("--frames", flags->frames,
                      "Only frames A:B of the input (B excluded; either end may be left out)");
  command->add_option("--every", flags->every, "Keep every N-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--phase", flags->phase, "First frame kept by --every")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command
      ->add_option("--down", flags->down,
                   "The guess of the road's down direction in the camera frame, x y z, "
                   "levelled with the directions of travel (default: camera.json's, else 0 1 "
                   "0; 1 0 0 for a camera on its side)")
      ->expected(3);
  command->callback([flags] {
    io::ReadOptions read;
    read.format = io::parse_input_format(flags->format);
    read.every = flags->every;
    read.phase = flags->phase;
    if (!flags->frames.empty()) read.frames = io::parse_frame_range(flags->frames);
    const std::vector<io::Sequence> sequences = io::read_sequences(flags->input, read);
    if (sequences.size() != 1)
      throw InputError(flags->input, "calibrate takes one sequence, this input holds " +
                                         std::to_string(sequences.size()));
    const io::Sequence& sequence = sequences.front();
    std::string out = flags->out;
    if (out.empty()) {
      out = (std::filesystem::path(flags->input) / "camera.json").string();
      if (!std::filesystem::is_regular_file(out))
        throw InputError(flags->input, "holds no camera.json to calibrate: give --out FILE");
    }
    MountCalibrationOptions options;
    if (sequence.camera.mount) options.down = sequence.camera.mount->down;
    if (!flags->down.empty())
      options.down = Eigen::Vector3d(flags->down[0], flags->down[1], flags->down[2]);
    const MountCalibration calibration =
        calibrate_mount(sequence, *make_matcher(flags->matcher), options);
    Camera camera = sequence.camera;
    camera.mount = calibration.mount;
    io::write_camera_json(out, camera);
    const Eigen::Vector3d& d = calibration.mount.down;
    std::cout << "height " << calibration.mount.height_m << " m (spread "
              << 100 * calibration.height_spread << " % over " << calibration.height_pairs << " of "
              << calibration.pairs << " pairs), down [" << d.x() << ", " << d.y() << ", " << d.z()
              << "]; reference_from_camera ["
              << (calibration.mount.reference_from_camera * (180 / kPi)).transpose()
              << "] deg (the pairs' mean rotation error " << calibration.rotation_error_before
              << " -> " << calibration.rotation_error_after << " rad) -> " << out << "\n";
  });
}

}  // namespace matchloc::cli
