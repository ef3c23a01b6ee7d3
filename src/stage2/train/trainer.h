// stage2/train: the training loop of the learned second-stage pose refiner (paper, "CNN
// refinement model"): Adam with a learning-rate schedule, per-sample augmentation, the loss
// L_t + beta L_r, validation per epoch with a best-on-validation copy, an atomic checkpoint after
// every epoch that resume continues from, progress lines with ETA, and the loss curves as
// out_dir/curves.csv and out_dir/curves.png; ensembles of K members trained with seeds seed + k.
//
// Reproducibility: the weights' initialisation follows torch::manual_seed(seed); each epoch
// reseeds torch with (seed, epoch), shuffles with its own std::mt19937 seeded by (seed, epoch) and
// augments sample i with a std::mt19937 seeded by (seed, epoch, i). Nothing else draws random
// numbers, so a run repeats bit for bit on the same machine, build and thread count, and a
// resumed run (weights, Adam state and curve restored from the checkpoint) equals an uninterrupted
// one bit for bit. On CUDA, cuDNN is put in deterministic mode.
//
// out_dir layout: checkpoint.json (the last complete checkpoint), checkpoints/epoch-NNNN/
// {model.safetensors, optimizer.pt, state.json}, best.safetensors (lowest validation loss, only
// with a validation set), model.safetensors (after the last epoch), input_options.json,
// curves.csv, curves.png. Ensembles: out_dir/member-k/ (that layout) and out_dir/ensemble.json.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stage2/augment/augment.h"
#include "stage2/augment/pair_sample.h"
#include "stage2/model/refiner_options.h"
#include "stage2/train/sample_tensors.h"

namespace matchloc::stage2 {

// What the trainer reads: any random-access collection of pairs (the sequence-to-pairs cache
// implements this). get() returns a fresh copy that the trainer may augment.
class PairDataset {
 public:
  virtual ~PairDataset() = default;
  virtual std::size_t size() const = 0;
  virtual PairSample get(std::size_t index) const = 0;
};

class VectorPairDataset : public PairDataset {
 public:
  explicit VectorPairDataset(std::vector<PairSample> samples) : samples_(std::move(samples)) {}
  std::size_t size() const override { return samples_.size(); }
  PairSample get(std::size_t index) const override { return samples_.at(index); }

 private:
  std::vector<PairSample> samples_;
};

struct TrainOptions {
  RefinerOptions refiner;  // in_channels / image_channels must match `input`
  PoseLossOptions loss;
  InputOptions input;
  bool augment_enabled = true;
  AugmentOptions augment;
  int epochs = 10;
  int batch_size = 8;
  double learning_rate = 1e-4;
  double weight_decay = 0.0;
  // "cosine" (per step from learning_rate to learning_rate * min_lr_ratio over all epochs),
  // "step" (times step_gamma every step_epochs epochs) or "constant".
  std::string schedule = "cosine";
  double min_lr_ratio = 0.0;
  int step_epochs = 10;
  double step_gamma = 0.1;
  uint64_t seed = 0;
  bool resume = false;         // continue from out_dir/checkpoint.json when there is one
  std::string device = "cpu";  // "cpu", "cuda", "cuda:1"
  bool progress = true;        // one line per epoch (and every log_every_batches) on stderr
  int log_every_batches = 0;   // 0: no batch lines

  void validate() const;  // InputError naming the option
};

// The learning rate of global step `step` (0-based) of `steps_per_epoch * epochs`.
double learning_rate_at(const TrainOptions& options, long step, long steps_per_epoch);

struct CurveRow {
  int epoch = 0;  // 1-based
  double train_loss = 0, train_l_t = 0, train_l_r = 0;
  double val_loss = NAN, val_l_t = NAN, val_l_r = NAN;  // NaN without a validation set
  double lr = 0;  // the learning rate of the epoch's last step
};

struct BatchProgress {
  int epoch = 0, epochs = 0;    // 1-based epoch
  long batch = 0, batches = 0;  // 1-based batch within the epoch
  double running_loss = 0;      // mean training loss of the epoch so far
  double lr = 0;
  double eta_seconds = 0;  // for the whole run, from this process's rate
};

struct TrainCallbacks {
  std::function<void(const BatchProgress&)> on_batch;
  // After the epoch's checkpoint is written; return false to stop there (as if killed).
  std::function<bool(const CurveRow&)> on_epoch;
};

struct TrainResult {
  std::vector<CurveRow> curve;
  bool completed = false;  // all epochs done (not stopped by on_epoch)
  std::string model_path;  // best.safetensors with validation, else model.safetensors
  int best_epoch = 0;      // 0 without validation
};

// InputError for bad options, an empty training set, out_dir holding a checkpoint while not
// resume, or a checkpoint that does not fit.
TrainResult train_refiner(const TrainOptions& options, const PairDataset& train,
                          const PairDataset* val, const std::string& out_dir,
                          const TrainCallbacks& callbacks = {});

// K members with seeds options.seed + k into out_dir/member-k/, then out_dir/ensemble.json
// {"members": ["member-0/best.safetensors", ...], "input": {...}}. Resume applies per member.
std::vector<TrainResult> train_ensemble(const TrainOptions& options, int members,
                                        const PairDataset& train, const PairDataset* val,
                                        const std::string& out_dir,
                                        const TrainCallbacks& callbacks = {});

// The whole file as text; InputError(path, "cannot read") when it cannot be opened.
std::string read_text_file(const std::string& path);

// curves.csv / curves.png of a curve (train and val loss against epoch, OpenCV drawing).
void write_curves_csv(const std::string& path, const std::vector<CurveRow>& curve);
void write_curves_png(const std::string& path, const std::vector<CurveRow>& curve);

}  // namespace matchloc::stage2
