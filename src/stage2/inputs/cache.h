// stage2/inputs: the refiner's per-pair inputs cached on disk, so that stage 1, the depths and
// the flows are computed once per sequence and set of options, and training reads them back.
//
// Layout: CACHE_DIR/<key>/ with key.json (what the key hashes), pair_<from>_<to>.mlpair (one
// PairInput each) and index.json (the pair files, written last: a folder without it is an
// interrupted build). The key is a 64-bit FNV-1a hash of: the sequence (source path, id,
// camera, every kept frame's name and timestamp: this is what the frame range, every and phase
// select), the matcher's name, weights file and the file's SHA-256, `matcher_options` (the
// caller's, e.g. max_features), the stage-1 options (as config.json writes them) and the
// PairInputOptions. A changed option gives another folder; an unchanged one reads this one.
//
// .mlpair file: 8 bytes "MLPAIR1\0", a little-endian uint64 header length, a JSON header (pair,
// poses, camera, dt, and per tensor its type, shape and byte range), then the raw data; the
// header also holds the data's length and FNV-1a hash, so a truncated or altered file is found.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stage2/inputs/pair_inputs.h"

namespace matchloc::stage2 {

// Throws InputError naming the file when it cannot be written.
void write_pair_input(const std::string& path, const PairInput& input);
// Throws InputError naming the file and the problem: missing, truncated, bad magic, header or
// tensor sizes, a data hash that does not match.
PairInput read_pair_input(const std::string& path);

// The JSON that the cache key hashes (see above).
nlohmann::json cache_key_json(const io::Sequence& sequence, const Matcher& matcher,
                              const OdometryOptions& odometry, const PairInputOptions& options,
                              const nlohmann::json& matcher_options = {});
std::string cache_key(const nlohmann::json& key_json);  // 16 hex digits

struct CachedInputs {
  std::vector<PairInput> pairs;
  std::string dir;                    // the key's folder
  bool built = false;                 // false: everything was read from the cache
  std::vector<std::string> warnings;  // stage 1's when built, and why a cache was not usable
};

// Reads the key's folder when it is complete and every file reads back; otherwise (no folder,
// no index, a corrupt or truncated file: warned about, never an exception) builds the inputs
// with build_pair_inputs and writes them. InputError for bad options, an unusable sequence or a
// cache folder that cannot be written.
CachedInputs load_or_build(const io::Sequence& sequence, const Matcher& matcher,
                           const OdometryOptions& odometry, const PairInputOptions& options,
                           const std::string& cache_dir, const InputProgress& progress = {},
                           const nlohmann::json& matcher_options = {});

}  // namespace matchloc::stage2
