#include "pipeline/scale_stage.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/median.h"

namespace matchloc {
namespace {

// Lengths that measurements of the ground support; a recent speed is metric but only assumed.
bool is_measured_metric(ScaleOrigin origin) {
  return origin == ScaleOrigin::ground || origin == ScaleOrigin::carried;
}

// The pose's translation given `length` metres along its direction (the no-overlap heuristic's
// too: its direction is the heading it assumes).
void set_length(PairReport& pair, double length) {
  const double norm = pair.pose.pose.t.norm();
  if (norm > 0) pair.pose.pose.t *= length / norm;
}

// A gap too long for any speed to be assumed over it (ScaleOptions::max_assumed_gap_s).
bool long_gap(const PairReport& r, const ScaleOptions& o) {
  return r.gap && !(r.dt <= o.max_assumed_gap_s);
}

bool confident_ground(const PairReport& r) { return r.ground && r.ground->confident; }
bool weak_ground(const PairReport& r) { return r.ground && r.ground->weak; }

// A weak road plane's length as a measurement (weak_ground_sigma at least); none without one.
std::optional<ChainMeasurement> weak_plane(const PairReport& r, const ScaleOptions& o) {
  if (!weak_ground(r) || !(r.ground->scale > 0)) return std::nullopt;
  return ChainMeasurement{r.ground->scale, std::max(r.ground->standard_error, o.weak_ground_sigma)};
}

// An assumed speed no faster than a vehicle turning at the pair's rate drives
// (ScaleOptions::max_lateral_acceleration: v = a / omega). Not over a gap: there the turn may
// have been a corner and the rest straight road.
double turning_speed(double speed, const PairReport& r, const ScaleOptions& o) {
  const double angle = rotation_angle(r.pose.pose.R);
  if (r.gap || !(r.dt > 0) || !std::isfinite(r.dt) || !(angle > 0)) return speed;
  return std::min(speed, o.max_lateral_acceleration * r.dt / angle);
}

// Two independent measurements of one length as one (inverse-variance mean of the logarithms).
ChainMeasurement combined(const ChainMeasurement& a, const ChainMeasurement& b) {
  const double wa = 1 / (a.sigma * a.sigma), wb = 1 / (b.sigma * b.sigma);
  return {std::exp((wa * std::log(a.value) + wb * std::log(b.value)) / (wa + wb)),
          1 / std::sqrt(wa + wb)};
}

// What is known about each pair's length: its ground plane where confident, and its ratio to
// the previous pair: measured by shared points (confident: precise; from a few points: weak),
// else a constant speed assumed (the ratio of the intervals, weaker still; not into or out of
// a gap). Stationary pairs and pairs not adjacent to the previous one break the chain.
std::vector<ChainPair> chain_of(const std::vector<const PairReport*>& pairs,
                                const ScaleOptions& o) {
  std::vector<ChainPair> chain(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairReport& r = *pairs[k];
    if (r.pose.path == PosePath::stationary) continue;
    if (confident_ground(r))
      chain[k].absolute =
          ChainMeasurement{r.ground->scale, std::max(r.ground->standard_error, o.ground_sigma)};
    if (k == 0) continue;
    const PairReport& before = *pairs[k - 1];
    if (before.pose.path == PosePath::stationary || before.to != r.from) continue;
    const bool timed = r.dt > 0 && before.dt > 0 && std::isfinite(r.dt) && std::isfinite(before.dt);
    // A measured ratio that would change the speed by more than max_speed_change from one pair
    // to the next is a wrong one (two points on a moving car, say): a weak ratio that no ground
    // plane contradicts would otherwise carry it into every pair it links.
    const bool plausible = r.carried && r.carried->ratio > 0 &&
                           (!timed || std::abs(std::log(r.carried->ratio * before.dt / r.dt)) <=
                                          std::log(o.max_speed_change));
    if (plausible && r.carried->confident) {
      chain[k].ratio =
          ChainMeasurement{r.carried->ratio, std::max(r.carried->standard_error, o.carried_sigma)};
    } else if (plausible && r.carried->points >= 2) {
      chain[k].ratio = ChainMeasurement{r.carried->ratio,
                                        std::max(r.carried->standard_error, o.weak_ratio_sigma)};
    } else if (timed && !r.gap && !before.gap) {
      // Not across a gap: a vehicle's speed over tens of seconds unseen is anyone's guess (it
      // may have stopped; the constant speed carried a synthetic 54 m gap to 1182 m).
      chain[k].ratio = ChainMeasurement{r.dt / before.dt, o.assumed_sigma};
    }
  }
  return chain;
}

// The solved lengths into the pairs' poses, each marked as the scale stage's; those that only
// an assumed speed reached (`assumed`, where given) as recent_speed.
void apply_chain(const std::vector<std::optional<double>>& lengths,
                 const std::vector<PairReport*>& pairs, const std::string& stage,
                 const std::vector<bool>& assumed = {}) {
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    PairReport& r = *pairs[k];
    if (!lengths[k] || r.pose.path == PosePath::stationary) continue;
    set_length(r, *lengths[k]);
    r.pose.scale_origin = k < assumed.size() && assumed[k] ? ScaleOrigin::recent_speed
                          : confident_ground(r)            ? ScaleOrigin::ground
                                                           : ScaleOrigin::carried;
    if (std::find(r.amended_by.begin(), r.amended_by.end(), stage) == r.amended_by.end())
      r.amended_by.push_back(stage);
  }
}

}  // namespace

void ScaleOptions::validate() const {
  ground.validate();
  carried.validate();
  chain.validate();
  if (!(ground_sigma > 0) || !(carried_sigma > 0) || !(weak_ratio_sigma > 0) ||
      !(weak_ground_sigma > 0) || !(assumed_sigma > 0) || !(prior_sigma > 0))
    throw InputError("scale options", "the sigmas must be positive");
  if (!(max_speed_change > 1)) throw InputError("scale.max_speed_change", "must be above 1");
  if (!(max_lateral_acceleration > 0))
    throw InputError("scale.max_lateral_acceleration", "must be positive");
  if (!(max_assumed_gap_s >= 0))
    throw InputError("scale.max_assumed_gap_s", "must not be negative");
  if (window_frames < 3) throw InputError("scale.window_frames", "must be at least 3");
}

ScaleStage::ScaleStage(ScaleSource source, const CameraMount& mount, const ScaleOptions& options)
    : source_(source), mount_(mount), options_(options) {
  if (source != ScaleSource::ground && source != ScaleSource::automatic)
    throw std::invalid_argument("ScaleStage: the source must be ground or automatic");
  mount_.validate("camera mount");
  options_.validate();
}

void ScaleStage::process(FrameWindow& window, const Camera& camera) const {
  auto& pairs = window.pairs();
  WindowPair& current = pairs.back();
  PairReport& report = current.report;
  if (report.pose.path == PosePath::stationary) return;  // no translation to scale
  const bool measured = report.pose.path == PosePath::essential && report.two_view.geometry;
  if (measured) {
    CameraMount mount = mount_;
    if (options_.ground.normal_from_travel) {
      travel_.push_back(travel_direction(*report.two_view.geometry));
      mount.down =
          level_with_travel(travel_, mount_.down, options_.ground.max_normal_deviation_deg);
    }
    report.ground = fit_ground_plane(current.matches, *report.two_view.geometry, camera, mount,
                                     options_.ground);
  }
  if (source_ == ScaleSource::ground) {
    if (confident_ground(report)) {
      set_length(report, report.ground->scale);
      report.pose.scale_origin = ScaleOrigin::ground;
      report.amended_by.push_back(name());
    }
    return;
  }
  const WindowPair* previous = pairs.size() >= 2 ? &pairs[pairs.size() - 2] : nullptr;
  if (measured && previous && previous->report.to == report.from &&
      previous->report.pose.path == PosePath::essential && previous->report.two_view.geometry) {
    report.carried =
        carried_scale(previous->matches, *previous->report.two_view.geometry, current.matches,
                      *report.two_view.geometry, camera, options_.carried);
  }

  std::vector<const PairReport*> reports;
  for (const WindowPair& p : pairs) reports.push_back(&p.report);
  std::vector<ChainPair> chain = chain_of(reports, options_);
  // The oldest pair's length so far stands for the pairs that left the window.
  // (Not a length of zero: a later stage, the refiner, may have left one.)
  const PairReport& oldest = pairs.front().report;
  const bool oldest_assumed = oldest.pose.scale_origin == ScaleOrigin::recent_speed;
  if (oldest.pose.path != PosePath::stationary && oldest.pose.pose.t.norm() > 0 &&
      (is_measured_metric(oldest.pose.scale_origin) || oldest_assumed)) {
    chain.front().absolute = ChainMeasurement{
        oldest.pose.pose.t.norm(), oldest_assumed ? options_.assumed_sigma : options_.prior_sigma};
  }
  const std::vector<std::optional<double>> lengths = solve_scale_chain(chain, options_.chain);
  // The pairs that only an assumed speed reaches stay assumed (recent_speed): marked carried,
  // such a length was held as a measured one by the windows after it (prior_sigma) and
  // reported as one.
  std::vector<bool> assumed(pairs.size(), false);
  if (chain.front().absolute && oldest_assumed) {
    chain.front().absolute.reset();
    const std::vector<std::optional<double>> measured = solve_scale_chain(chain, options_.chain);
    for (std::size_t k = 0; k < pairs.size(); ++k) assumed[k] = lengths[k] && !measured[k];
  }
  std::vector<PairReport*> targets;
  for (WindowPair& p : pairs) targets.push_back(&p.report);
  apply_chain(lengths, targets, name(), assumed);
  if (report.pose.scale_origin != ScaleOrigin::constant &&
      report.pose.scale_origin != ScaleOrigin::speed)
    return;
  // Nothing reaches the new pair: the previous pair's metric speed times its interval, where that
  // interval is no long gap (max_assumed_gap_s: synthetic seed 1004's 57 s gap took 628 m of 188
  // after a pair at 11 m/s, the car having stopped and turned in it).
  if (!previous || long_gap(report, options_)) return;
  const PairReport& before = previous->report;
  if (!is_measured_metric(before.pose.scale_origin) &&
      before.pose.scale_origin != ScaleOrigin::recent_speed)
    return;
  if (before.dt > 0 && std::isfinite(report.dt) && report.dt >= 0) {
    set_length(report, before.pose.pose.t.norm() / before.dt * report.dt);
    report.pose.scale_origin = ScaleOrigin::recent_speed;
    report.amended_by.push_back(name());
  }
}

void solve_sequence_scales(std::vector<PairReport>& pairs, const ScaleOptions& options) {
  options.validate();
  std::vector<const PairReport*> reports;
  std::vector<PairReport*> targets;
  for (PairReport& p : pairs) {
    reports.push_back(&p);
    targets.push_back(&p);
  }
  std::vector<ChainPair> chain = chain_of(reports, options);
  std::vector<std::optional<double>> lengths = solve_scale_chain(chain, options.chain);
  // Where a confident plane reaches a run, the run's weak planes count too, against ratios that
  // may be only assumed: on demo seed 5 a run of 21 pairs that reached one through constant-speed
  // links came out 2.0-2.2 times its lengths, while its five weak planes were within 7 % of
  // theirs. (The runs that no confident plane reaches take them below, with the median speed.)
  bool weak_held = false;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!lengths[k] || chain[k].absolute) continue;
    chain[k].absolute = weak_plane(pairs[k], options);
    weak_held = weak_held || chain[k].absolute;
  }
  if (weak_held) lengths = solve_scale_chain(chain, options.chain);
  apply_chain(lengths, targets, "scale");
  // The runs of measured pairs that no confident ground plane reaches (between two stops, say)
  // take the median of the metric speeds solved elsewhere in the sequence as a weak length each,
  // and their own weak road planes (a few points each) where they see one, which their ratios
  // then shape, instead of the constant. Not in the window's chain: there a weak plane would
  // stand alone for a whole run, which one wrong ratio then carries (a synthetic run came out
  // 2.5 times too long).
  std::vector<double> speeds;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (lengths[k] && pairs[k].pose.path == PosePath::essential && pairs[k].dt > 0)
      speeds.push_back(*lengths[k] / pairs[k].dt);
  const bool any_weak = std::any_of(pairs.begin(), pairs.end(), weak_ground);
  if (speeds.empty() && !any_weak) return;
  const double median_speed = speeds.empty() ? 0 : median_of(speeds);  // 0: none
  std::vector<PairReport*> unreached;
  std::vector<ChainPair> rest;
  std::vector<std::size_t> run_starts;  // in `rest`, where each run of linked pairs begins
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    PairReport& r = pairs[k];
    // Measured directions, and no long gaps: over one the vehicle may have stopped or turned,
    // and a length along a direction that is only assumed errs by more the longer it is
    // (ScaleOptions::max_assumed_gap_s). A pose the heuristics assumed takes the speed only
    // between frames that are no gap apart: the constant gave a short turn on demo seed 1
    // 10 m for 6.3 (now 7.9) and a pure rotation's half of it a straight pair on synthetic seed
    // 1003 5 m for 21.9 (now 16.8), while a 15.8 s gap's assumed turn took 139 m for 60 on
    // held-out seed 2004.
    const bool measured = r.pose.path == PosePath::essential;
    const bool assumed = r.pose.path == PosePath::no_overlap || r.pose.path == PosePath::degenerate;
    if (lengths[k] || r.pose.scale_origin == ScaleOrigin::speed ||
        !(measured ? !long_gap(r, options) : assumed && !r.gap))
      continue;
    ChainPair link = chain[k];
    // A new run; a gap is one of its own.
    if (rest.empty() || unreached.back() != &pairs[k - 1] || r.gap || pairs[k - 1].gap)
      link.ratio.reset();
    if (!link.ratio) run_starts.push_back(rest.size());
    unreached.push_back(&r);
    rest.push_back(link);
  }
  run_starts.push_back(rest.size());
  // The median speed is one assumption about a whole run, its error the same in every pair (the
  // car drove slower between those stops, say): each pair holds it with the run's sigma times
  // the square root of the run's length, so that the run as a whole holds it once, and the weak
  // planes, each measured on its own, are not outvoted by its copies (demo seed 1: a run of 28
  // pairs at half the median speed came out twice too long against five planes that knew it).
  for (std::size_t run = 0; run + 1 < run_starts.size(); ++run) {
    const std::size_t begin = run_starts[run], end = run_starts[run + 1];
    const double speed_sigma = options.assumed_sigma * std::sqrt(double(end - begin));
    for (std::size_t k = begin; k < end; ++k) {
      const PairReport& r = *unreached[k];
      std::optional<ChainMeasurement>& absolute = rest[k].absolute;
      if (median_speed > 0 && r.dt > 0 && std::isfinite(r.dt))
        absolute = ChainMeasurement{turning_speed(median_speed, r, options) * r.dt, speed_sigma};
      if (const std::optional<ChainMeasurement> plane = weak_plane(r, options))
        absolute = absolute ? combined(*absolute, *plane) : *plane;
    }
  }
  const std::vector<std::optional<double>> assumed = solve_scale_chain(rest, options.chain);
  for (std::size_t k = 0; k < unreached.size(); ++k) {
    if (!assumed[k]) continue;
    set_length(*unreached[k], *assumed[k]);
    // Without a median speed, a pair without a plane of its own has its length from the run's
    // weak planes, by its ratios.
    unreached[k]->pose.scale_origin = weak_ground(*unreached[k]) ? ScaleOrigin::weak_ground
                                      : median_speed > 0         ? ScaleOrigin::sequence_speed
                                                                 : ScaleOrigin::carried;
  }
}

}  // namespace matchloc
