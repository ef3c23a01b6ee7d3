// A small synthetic sequence shared by the stage2/inputs tests (written once per process).
#pragma once

#include "io/sequence.h"
#include "support/shared_data.h"
#include "synth/synth.h"

namespace matchloc::testing {

inline const io::Sequence& inputs_sequence() {
  static const io::Sequence sequence = [] {
    synth::SynthOptions options;
    options.seed = 4;
    options.frames = 6;
    options.width = 320;
    options.height = 240;
    options.write_flow = false;
    const auto dir = temp_dir("stage2-inputs") / "sequence";
    synth::write_sequence(dir.string(), options);
    return io::read_sequences(dir.string(), {}).at(0);
  }();
  return sequence;
}

}  // namespace matchloc::testing
