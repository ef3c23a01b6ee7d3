// Fuzzes the Middlebury .flo reader (synth/synth.h read_flow, over OpenCV's readOpticalFlow):
// what reads is a two-channel float image.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

#include "fuzz_input.h"
#include "synth/synth.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = matchloc::fuzz::write_input("flow.flo", data, size);
  matchloc::fuzz::reject_quietly([&] {
    const cv::Mat flow = matchloc::synth::read_flow(path);
    if (flow.type() != CV_32FC2 || flow.empty()) matchloc::fuzz::broken("not a flow image");
  });
  return 0;
}
