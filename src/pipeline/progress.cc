#include "pipeline/progress.h"

#include <unistd.h>

#include <cstdio>

namespace matchloc {

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled && total > 0),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::update(std::size_t done) {
  if (!enabled_ || finished_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - std::min(done, total_)) / rate : 0.0;
  const int decile = static_cast<int>(10 * done / total_);
  if (!tty_ && decile == last_decile_) return;
  last_decile_ = decile;
  std::fprintf(stderr, "%s%s %zu/%zu  %.2f/s  ETA %.0f s%s", tty_ ? "\r" : "", label_.c_str(), done,
               total_, rate, eta, tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace matchloc
