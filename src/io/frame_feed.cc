#include "io/frame_feed.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "core/error.h"
#include "io/readers.h"
#include "io/sequence.h"
#include "io/text.h"

namespace matchloc::io {
namespace {

using Clock = std::chrono::steady_clock;

class FolderFeed final : public FrameFeed {
 public:
  FolderFeed(fs::path dir, const FollowOptions& options) : dir_(std::move(dir)), options_(options) {
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) throw InputError(dir_.string(), "not a folder to follow");
    last_new_ = Clock::now();
  }

  std::optional<FedFrame> next(const std::atomic<bool>& stop) override {
    const auto poll = std::chrono::duration<double>(options_.poll_s);
    while (!stop) {
      if (std::optional<FedFrame> frame = take_ready()) return frame;
      if (options_.idle_timeout_s > 0 &&
          std::chrono::duration<double>(Clock::now() - last_new_).count() > options_.idle_timeout_s)
        return std::nullopt;
      std::this_thread::sleep_for(poll);
    }
    return std::nullopt;
  }

  std::string source() const override { return dir_.string(); }

 private:
  struct Candidate {
    std::uintmax_t size;
    Clock::time_point seen;
  };

  // Lists the folder once; the first file (in natural order) whose size held since the last
  // listing, if any.
  std::optional<FedFrame> take_ready() {
    std::vector<fs::path> images;
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
      const std::string name = entry.path().filename().string();
      if (is_image_file(entry.path()) && (last_.empty() || natural_less(last_, name)))
        images.push_back(entry.path());
    }
    std::sort(images.begin(), images.end(), [](const fs::path& a, const fs::path& b) {
      return natural_less(a.filename().string(), b.filename().string());
    });
    for (const fs::path& image : images) {
      const std::uintmax_t size = fs::file_size(image, ec);
      if (ec) continue;
      const std::string name = image.filename().string();
      auto [it, inserted] = pending_.try_emplace(name, Candidate{size, Clock::now()});
      if (!inserted && size > 0 && it->second.size == size) {
        FedFrame frame{image.string(), std::nullopt, it->second.seen};
        last_ = name;
        last_new_ = Clock::now();
        pending_.erase(pending_.begin(), std::next(it));
        return frame;
      }
      it->second.size = size;
      return std::nullopt;  // the next file waits for this one
    }
    return std::nullopt;
  }

  fs::path dir_;
  FollowOptions options_;
  std::string last_;  // the name last handed over
  std::map<std::string, Candidate, bool (*)(const std::string&, const std::string&)> pending_{
      natural_less};
  Clock::time_point last_new_;
};

class LineFeed final : public FrameFeed {
 public:
  LineFeed(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  std::optional<FedFrame> next(const std::atomic<bool>& stop) override {
    std::string line;
    while (!stop && std::getline(in_, line)) {
      const std::string text(trim(line));
      if (text.empty() || text[0] == '#') continue;
      FedFrame frame{text, std::nullopt, Clock::now()};
      // A timestamp is the last field when it parses as a number (paths may hold spaces).
      const std::size_t space = text.find_last_of(" \t");
      if (space != std::string::npos) {
        std::istringstream field(text.substr(space + 1));
        double stamp = 0;
        if (field >> stamp && field.eof()) {
          frame.path = std::string(trim(std::string_view(text).substr(0, space)));
          frame.timestamp = stamp;
        }
      }
      return frame;
    }
    return std::nullopt;
  }

  std::string source() const override { return source_; }

 private:
  std::istream& in_;
  std::string source_;
};

}  // namespace

std::unique_ptr<FrameFeed> follow_folder(const fs::path& dir, const FollowOptions& options) {
  return std::make_unique<FolderFeed>(dir, options);
}

std::unique_ptr<FrameFeed> read_path_lines(std::istream& in, std::string source) {
  return std::make_unique<LineFeed>(in, std::move(source));
}

}  // namespace matchloc::io
