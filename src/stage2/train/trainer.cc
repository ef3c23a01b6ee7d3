#include "stage2/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "core/error.h"
#include "stage2/model/pose_loss.h"
#include "stage2/model/refiner_network.h"

namespace matchloc::stage2 {

namespace fs = std::filesystem;

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void TrainOptions::validate() const {
  refiner.validate();
  loss.validate();
  input.validate();
  if (augment_enabled) augment.validate();
  check_compatible(refiner, input);
  const auto bad = [](const std::string& what, const std::string& why) {
    throw InputError("train options", what + " " + why);
  };
  if (epochs < 1) bad("epochs", "must be at least 1");
  if (batch_size < 1) bad("batch_size", "must be at least 1");
  if (!(std::isfinite(learning_rate) && learning_rate > 0)) bad("learning_rate", "must be > 0");
  if (!(std::isfinite(weight_decay) && weight_decay >= 0)) bad("weight_decay", "must be >= 0");
  if (schedule != "cosine" && schedule != "step" && schedule != "constant")
    bad("schedule", "must be cosine, step or constant, not \"" + schedule + "\"");
  if (!(min_lr_ratio >= 0 && min_lr_ratio <= 1)) bad("min_lr_ratio", "must be in [0, 1]");
  if (step_epochs < 1) bad("step_epochs", "must be at least 1");
  if (!(step_gamma > 0 && step_gamma <= 1)) bad("step_gamma", "must be in (0, 1]");
  if (log_every_batches < 0) bad("log_every_batches", "must be >= 0");
  try {
    (void)torch::Device(device);
  } catch (const std::exception&) {
    bad("device", "\"" + device + "\" is not a torch device");
  }
}

double learning_rate_at(const TrainOptions& o, long step, long steps_per_epoch) {
  if (o.schedule == "constant") return o.learning_rate;
  if (o.schedule == "step") {
    const long epoch = step / std::max(1L, steps_per_epoch);
    return o.learning_rate * std::pow(o.step_gamma, static_cast<double>(epoch / o.step_epochs));
  }
  const double total = static_cast<double>(std::max(1L, steps_per_epoch * o.epochs - 1));
  const double progress = std::min(1.0, static_cast<double>(step) / total);
  const double low = o.learning_rate * o.min_lr_ratio;
  return low + 0.5 * (o.learning_rate - low) * (1 + std::cos(M_PI * progress));
}

namespace {

// Write to path.tmp, then rename over path (atomic on POSIX).
void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw InputError(tmp.string(), "cannot write");
  }
  fs::rename(tmp, path);
}

void save_refiner_atomic(RefinerNetwork& net, const fs::path& path) {
  const fs::path tmp = path.string() + ".tmp";
  save_refiner(net, tmp.string());
  fs::rename(tmp, path);
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }
double number_or_nan(const nlohmann::json& j) { return j.is_null() ? NAN : j.get<double>(); }

nlohmann::json curve_to_json(const std::vector<CurveRow>& curve) {
  auto rows = nlohmann::json::array();
  for (const auto& r : curve)
    rows.push_back({{"epoch", r.epoch},
                    {"train_loss", r.train_loss},
                    {"train_l_t", r.train_l_t},
                    {"train_l_r", r.train_l_r},
                    {"val_loss", number_or_null(r.val_loss)},
                    {"val_l_t", number_or_null(r.val_l_t)},
                    {"val_l_r", number_or_null(r.val_l_r)},
                    {"lr", r.lr}});
  return rows;
}

std::vector<CurveRow> curve_from_json(const nlohmann::json& rows) {
  std::vector<CurveRow> curve;
  for (const auto& j : rows) {
    CurveRow r;
    r.epoch = j.at("epoch").get<int>();
    r.train_loss = j.at("train_loss").get<double>();
    r.train_l_t = j.at("train_l_t").get<double>();
    r.train_l_r = j.at("train_l_r").get<double>();
    r.val_loss = number_or_nan(j.at("val_loss"));
    r.val_l_t = number_or_nan(j.at("val_l_t"));
    r.val_l_r = number_or_nan(j.at("val_l_r"));
    r.lr = j.at("lr").get<double>();
    curve.push_back(r);
  }
  return curve;
}

std::string duration_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  return buf;
}

struct LossSums {
  double total = 0, t = 0, r = 0;
  std::size_t n = 0;
  void add(const PoseLoss& loss, std::size_t batch) {
    total += loss.total.item<double>() * static_cast<double>(batch);
    t += loss.translation.item<double>() * static_cast<double>(batch);
    r += loss.rotation.item<double>() * static_cast<double>(batch);
    n += batch;
  }
};

NetworkInput load_batch(const PairDataset& data, const std::vector<std::size_t>& indices,
                        std::size_t begin, std::size_t end, const TrainOptions& o, int epoch,
                        bool augment_it, const torch::Device& device) {
  std::vector<NetworkInput> items;
  for (std::size_t k = begin; k < end; ++k) {
    PairSample s = data.get(indices[k]);
    if (augment_it) {
      const cv::Size size = s.image_a.size();
      std::seed_seq seq{static_cast<uint32_t>(o.seed), static_cast<uint32_t>(o.seed >> 32),
                        static_cast<uint32_t>(epoch), static_cast<uint32_t>(indices[k]), 0x41u};
      std::mt19937 rng(seq);
      augment(s, o.augment, rng);
      s = resize_sample(s, size);  // the extra rotation crops
    }
    items.push_back(to_network_input(s, o.input));
  }
  NetworkInput b = stack_batch(items);
  return {b.inputs.to(device), b.stage1_pose.to(device), b.t_gt.to(device), b.q_gt.to(device)};
}

LossSums validation_loss(RefinerNetwork& net, const PairDataset& val, const TrainOptions& o,
                         const torch::Device& device) {
  net.eval();
  torch::NoGradGuard no_grad;
  std::vector<std::size_t> order(val.size());
  std::iota(order.begin(), order.end(), 0);
  LossSums sums;
  for (std::size_t b = 0; b < order.size(); b += o.batch_size) {
    const std::size_t e = std::min(order.size(), b + o.batch_size);
    const NetworkInput batch = load_batch(val, order, b, e, o, 0, false, device);
    const RefinedPose out =
        net.forward(batch.inputs, o.refiner.use_stage1_pose ? batch.stage1_pose : torch::Tensor());
    sums.add(pose_loss(out.t, out.q, batch.t_gt, batch.q_gt, o.loss), e - b);
  }
  net.train();
  return sums;
}

}  // namespace

void write_curves_csv(const std::string& path, const std::vector<CurveRow>& curve) {
  std::ostringstream out;
  out.precision(10);
  out << "epoch,train_loss,train_l_t,train_l_r,val_loss,val_l_t,val_l_r,lr\n";
  const auto v = [](double x) { return std::isfinite(x) ? std::to_string(x) : std::string(); };
  for (const auto& r : curve) {
    out << r.epoch << ',' << r.train_loss << ',' << r.train_l_t << ',' << r.train_l_r << ','
        << v(r.val_loss) << ',' << v(r.val_l_t) << ',' << v(r.val_l_r) << ',' << r.lr << '\n';
  }
  write_text_atomic(path, out.str());
}

void write_curves_png(const std::string& path, const std::vector<CurveRow>& curve) {
  const int W = 720, H = 420, left = 70, right = 20, top = 30, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& r : curve)
    for (double v : {r.train_loss, r.val_loss})
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-12) hi = lo + 1e-3 + std::abs(lo) * 0.1, lo -= 1e-3;
  const int last = curve.empty() ? 1 : std::max(2, curve.back().epoch);
  const auto px = [&](double epoch) {
    return left + static_cast<int>((epoch - 1) / (last - 1) * (W - left - right));
  };
  const auto py = [&](double v) {
    return H - bottom - static_cast<int>((v - lo) / (hi - lo) * (H - top - bottom));
  };
  cv::rectangle(img, {left, top}, {W - right, H - bottom}, cv::Scalar(0, 0, 0), 1);
  const auto text = [&](const std::string& s, cv::Point p, cv::Scalar c = cv::Scalar(0, 0, 0)) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1, cv::LINE_AA);
  };
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", hi);
  text(buf, {5, top + 5});
  std::snprintf(buf, sizeof buf, "%.4g", lo);
  text(buf, {5, H - bottom});
  text("1", {left - 3, H - bottom + 18});
  text(std::to_string(last), {W - right - 10, H - bottom + 18});
  text("epoch", {W / 2 - 20, H - 15});
  const cv::Scalar train_color(200, 80, 0), val_color(0, 0, 220);
  text("train loss", {left + 10, top - 10}, train_color);
  text("val loss", {left + 120, top - 10}, val_color);
  for (int series = 0; series < 2; ++series) {
    const cv::Scalar color = series == 0 ? train_color : val_color;
    cv::Point prev(-1, -1);
    for (const auto& r : curve) {
      const double v = series == 0 ? r.train_loss : r.val_loss;
      if (!std::isfinite(v)) continue;
      const cv::Point p(px(r.epoch), py(v));
      if (prev.x >= 0) cv::line(img, prev, p, color, 2, cv::LINE_AA);
      cv::circle(img, p, 3, color, cv::FILLED, cv::LINE_AA);
      prev = p;
    }
  }
  const std::string tmp = path + ".tmp.png";
  if (!cv::imwrite(tmp, img)) throw InputError(path, "cannot write the curve plot");
  fs::rename(tmp, path);
}

TrainResult train_refiner(const TrainOptions& o, const PairDataset& train, const PairDataset* val,
                          const std::string& out_dir, const TrainCallbacks& callbacks) {
  o.validate();
  if (train.size() == 0) throw InputError("training", "the training set is empty");
  if (val != nullptr && val->size() == 0) val = nullptr;
  const fs::path out(out_dir);
  fs::create_directories(out / "checkpoints");
  const fs::path pointer = out / "checkpoint.json";
  const torch::Device device(o.device);
  if (device.is_cuda()) {
    at::globalContext().setDeterministicCuDNN(true);
    at::globalContext().setBenchmarkCuDNN(false);
  }

  // Start: fresh or from the last complete checkpoint.
  std::shared_ptr<RefinerNetwork> net;
  std::vector<CurveRow> curve;
  double best_val = INFINITY;
  int best_epoch = 0, start_epoch = 0;
  fs::path checkpoint_dir;
  if (fs::exists(pointer)) {
    if (!o.resume) throw InputError(out_dir, "holds a checkpoint; resume it or use another folder");
    const auto p = nlohmann::json::parse(read_text_file(pointer.string()));
    checkpoint_dir = out / p.at("dir").get<std::string>();
    const auto state =
        nlohmann::json::parse(read_text_file((checkpoint_dir / "state.json").string()));
    if (state.at("seed").get<uint64_t>() != o.seed)
      throw InputError(out_dir, "the checkpoint was trained with another seed");
    start_epoch = state.at("epoch").get<int>();
    best_val = number_or_nan(state.at("best_val_loss"));
    if (std::isnan(best_val)) best_val = INFINITY;
    best_epoch = state.at("best_epoch").get<int>();
    curve = curve_from_json(state.at("curve"));
    net = load_refiner((checkpoint_dir / "model.safetensors").string());
    if (net->options().to_json() != o.refiner.to_json())
      throw InputError(out_dir, "the checkpoint's refiner options differ from these");
  } else {
    torch::manual_seed(o.seed);
    net = make_refiner(o.refiner);
  }
  net->to(device);
  net->train();
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(o.learning_rate).weight_decay(o.weight_decay));
  if (!checkpoint_dir.empty())
    torch::load(adam, (checkpoint_dir / "optimizer.pt").string(), device);
  write_text_atomic(out / "input_options.json", o.input.to_json());

  const std::size_t n = train.size();
  const long batches = static_cast<long>((n + o.batch_size - 1) / o.batch_size);
  const auto started = std::chrono::steady_clock::now();
  long batches_done_here = 0;
  const long batches_left_total = batches * (o.epochs - start_epoch);
  TrainResult result;

  for (int epoch = start_epoch; epoch < o.epochs; ++epoch) {
    torch::manual_seed(o.seed * 1000003ULL + static_cast<uint64_t>(epoch) + 1);
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    {
      std::seed_seq seq{static_cast<uint32_t>(o.seed), static_cast<uint32_t>(o.seed >> 32),
                        static_cast<uint32_t>(epoch), 0x53u};
      std::mt19937 rng(seq);
      for (std::size_t i = n; i > 1; --i) {  // Fisher-Yates with our own draws
        const std::size_t j = static_cast<std::size_t>(rng() % i);
        std::swap(order[i - 1], order[j]);
      }
    }
    LossSums sums;
    double lr = o.learning_rate;
    for (long b = 0; b < batches; ++b) {
      const std::size_t begin = static_cast<std::size_t>(b) * o.batch_size;
      const std::size_t end = std::min(n, begin + o.batch_size);
      const NetworkInput batch =
          load_batch(train, order, begin, end, o, epoch, o.augment_enabled, device);
      lr = learning_rate_at(o, epoch * batches + b, batches);
      for (auto& group : adam.param_groups())
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      const RefinedPose pred = net->forward(
          batch.inputs, o.refiner.use_stage1_pose ? batch.stage1_pose : torch::Tensor());
      const PoseLoss loss = pose_loss(pred.t, pred.q, batch.t_gt, batch.q_gt, o.loss);
      adam.zero_grad();
      loss.total.backward();
      adam.step();
      sums.add(loss, end - begin);
      ++batches_done_here;
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      BatchProgress progress{epoch + 1,
                             o.epochs,
                             b + 1,
                             batches,
                             sums.total / static_cast<double>(sums.n),
                             lr,
                             elapsed / static_cast<double>(batches_done_here) *
                                 static_cast<double>(batches_left_total - batches_done_here)};
      if (callbacks.on_batch) callbacks.on_batch(progress);
      if (o.progress && o.log_every_batches > 0 && (b + 1) % o.log_every_batches == 0)
        std::fprintf(stderr, "train: epoch %d/%d batch %ld/%ld loss %.5f lr %.3g ETA %s\n",
                     epoch + 1, o.epochs, b + 1, batches, progress.running_loss, lr,
                     duration_text(progress.eta_seconds).c_str());
    }

    CurveRow row;
    row.epoch = epoch + 1;
    row.train_loss = sums.total / static_cast<double>(sums.n);
    row.train_l_t = sums.t / static_cast<double>(sums.n);
    row.train_l_r = sums.r / static_cast<double>(sums.n);
    row.lr = lr;
    if (val != nullptr) {
      const LossSums v = validation_loss(*net, *val, o, device);
      row.val_loss = v.total / static_cast<double>(v.n);
      row.val_l_t = v.t / static_cast<double>(v.n);
      row.val_l_r = v.r / static_cast<double>(v.n);
      if (row.val_loss < best_val) {
        best_val = row.val_loss;
        best_epoch = row.epoch;
        save_refiner_atomic(*net, out / "best.safetensors");
      }
    }
    curve.push_back(row);

    // The checkpoint: a folder written under a temporary name, renamed, then the pointer.
    char name[32];
    std::snprintf(name, sizeof name, "epoch-%04d", row.epoch);
    const fs::path final_dir = out / "checkpoints" / name;
    const fs::path tmp_dir = out / "checkpoints" / (std::string(name) + ".tmp");
    fs::remove_all(tmp_dir);
    fs::create_directories(tmp_dir);
    save_refiner(*net, (tmp_dir / "model.safetensors").string());
    torch::save(adam, (tmp_dir / "optimizer.pt").string());
    nlohmann::json state{{"epoch", row.epoch},
                         {"seed", o.seed},
                         {"best_val_loss", number_or_null(best_val)},
                         {"best_epoch", best_epoch},
                         {"curve", curve_to_json(curve)}};
    {
      std::ofstream s(tmp_dir / "state.json");
      s << state.dump(2);
      if (!s) throw InputError(tmp_dir.string(), "cannot write state.json");
    }
    fs::remove_all(final_dir);
    fs::rename(tmp_dir, final_dir);
    write_text_atomic(pointer, nlohmann::json{{"dir", (fs::path("checkpoints") / name).string()},
                                              {"epoch", row.epoch}}
                                   .dump(2));
    for (const auto& entry : fs::directory_iterator(out / "checkpoints"))
      if (entry.path() != final_dir) fs::remove_all(entry.path());
    write_curves_csv((out / "curves.csv").string(), curve);
    write_curves_png((out / "curves.png").string(), curve);

    if (o.progress) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double eta = elapsed / static_cast<double>(batches_done_here) *
                         static_cast<double>(batches_left_total - batches_done_here);
      std::fprintf(stderr,
                   "train: epoch %d/%d loss %.5f (t %.5f, r %.5f) val %.5f lr %.3g ETA %s\n",
                   row.epoch, o.epochs, row.train_loss, row.train_l_t, row.train_l_r, row.val_loss,
                   lr, duration_text(eta).c_str());
    }
    if (callbacks.on_epoch && !callbacks.on_epoch(row)) {
      result.curve = curve;
      result.best_epoch = best_epoch;
      return result;
    }
  }

  save_refiner_atomic(*net, out / "model.safetensors");
  result.curve = curve;
  result.completed = true;
  result.best_epoch = best_epoch;
  result.model_path = (out / (best_epoch > 0 ? "best.safetensors" : "model.safetensors")).string();
  return result;
}

std::vector<TrainResult> train_ensemble(const TrainOptions& options, int members,
                                        const PairDataset& train, const PairDataset* val,
                                        const std::string& out_dir,
                                        const TrainCallbacks& callbacks) {
  if (members < 1) throw InputError("train options", "ensemble must be at least 1");
  std::vector<TrainResult> results;
  auto list = nlohmann::json::array();
  for (int k = 0; k < members; ++k) {
    TrainOptions o = options;
    o.seed = options.seed + static_cast<uint64_t>(k);
    const fs::path dir = fs::path(out_dir) / ("member-" + std::to_string(k));
    // A finished member is not retrained when resuming.
    if (o.resume && fs::exists(dir / "model.safetensors")) {
      TrainResult done;
      done.completed = true;
      done.model_path =
          (dir / (fs::exists(dir / "best.safetensors") && val != nullptr ? "best.safetensors"
                                                                         : "model.safetensors"))
              .string();
      results.push_back(done);
    } else {
      results.push_back(train_refiner(o, train, val, dir.string(), callbacks));
      if (!results.back().completed) return results;
    }
    list.push_back(fs::relative(results.back().model_path, out_dir).string());
  }
  nlohmann::json j{{"members", list}, {"input", nlohmann::json::parse(options.input.to_json())}};
  write_text_atomic(fs::path(out_dir) / "ensemble.json", j.dump(2));
  return results;
}

}  // namespace matchloc::stage2
