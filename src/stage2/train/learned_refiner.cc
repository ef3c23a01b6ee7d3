// stage2/train: the refiner's side of libmatchloc_learned.so: its second exported function hands
// out loading and training (stage2/refine/refiner_library.h). Linked into the library only.
#include <cmath>
#include <filesystem>

#include "stage2/refine/refiner_library.h"
#include "stage2/train/ensemble.h"
#include "stage2/train/trainer.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;

class LoadedRefiner final : public PoseRefiner {
 public:
  explicit LoadedRefiner(RefinerModel model) : model_(std::move(model)) {}
  std::size_t members() const override { return model_.members(); }
  Pose refine(const PairSample& sample) override { return model_.refine(sample); }

 private:
  RefinerModel model_;
};

TrainOptions train_options(const TrainJob& job) {
  const TrainPreset& p = job.preset;  // validated by the program
  TrainOptions o;
  o.input.color = false;  // PairSampleMaker's images are gray
  o.refiner.encoder = p.encoder;
  o.refiner.image_channels = o.input.image_channels();
  o.refiner.in_channels = input_channels(o.input);
  o.refiner.use_stage1_pose = p.use_stage1_pose;
  o.refiner.stage1_pose_to_head = p.use_stage1_pose;  // no stage-1 pose, none into the head
  o.loss.beta = p.beta;
  o.loss.relative_translation = p.relative_translation;
  o.augment_enabled = p.augment;
  o.epochs = p.epochs;
  o.batch_size = p.batch_size;
  o.learning_rate = p.learning_rate;
  o.schedule = "cosine";
  o.min_lr_ratio = 0.05;
  o.seed = job.seed;
  o.resume = job.resume;
  o.device = job.device;
  o.progress = job.progress;
  o.log_every_batches = job.progress ? 10 : 0;
  return o;
}

TrainSummary train(const TrainJob& job) {
  const TrainOptions options = train_options(job);
  // cv::Mat copies share their pixels: the datasets cost no image copies.
  const VectorPairDataset train(job.train);
  const VectorPairDataset val(job.val);
  const PairDataset* val_set = job.val.empty() ? nullptr : &val;
  std::vector<TrainResult> results;
  TrainSummary summary;
  if (job.ensemble > 1) {
    results = train_ensemble(options, job.ensemble, train, val_set, job.out_dir);
    summary.model = "ensemble.json";
  } else {
    results.push_back(train_refiner(options, train, val_set, job.out_dir));
    summary.model = fs::relative(results.back().model_path, job.out_dir).string();
  }
  summary.completed =
      results.size() == static_cast<std::size_t>(job.ensemble) && results.back().completed;
  for (const TrainResult& r : results) {
    summary.weight_files.push_back(fs::relative(r.model_path, job.out_dir).string());
    summary.final_train_loss.push_back(r.curve.empty() ? NAN : r.curve.back().train_loss);
    double best = NAN;
    for (const CurveRow& row : r.curve)
      if (!std::isnan(row.val_loss) && (std::isnan(best) || row.val_loss < best))
        best = row.val_loss;
    summary.best_val_loss.push_back(best);
  }
  return summary;
}

RefinerRegistry make_registry() {
  RefinerRegistry registry;
  registry.load = [](const std::string& path, const std::string& device) {
    // An ensemble is named by its ensemble.json; RefinerModel reads the folder holding it.
    const fs::path file(path);
    const std::string model =
        file.filename() == "ensemble.json" ? file.parent_path().string() : path;
    return std::unique_ptr<PoseRefiner>(
        std::make_unique<LoadedRefiner>(RefinerModel::load(model, device)));
  };
  registry.train = &train;
  return registry;
}

}  // namespace
}  // namespace matchloc::stage2

// Exported beside matchloc_learned_registry (matchers/learned.cc): see refiner_library.h.
extern "C" __attribute__((visibility("default"))) const matchloc::stage2::RefinerRegistry*
matchloc_refiner_registry() {
  static const matchloc::stage2::RefinerRegistry registry = matchloc::stage2::make_registry();
  return &registry;
}
