// A progress line on stderr for long single-file jobs: the stage ("reading mesh.obj",
// "compressing 998,784 faces", "writing mesh.qz"), a bar with a percentage when the stage
// knows its fraction (reading does), and the seconds elapsed, redrawn by a ticker thread
// every 150 ms while the library works. Off unless asked for: the CLI turns it on for inputs
// over 32 MB when stderr is a terminal and --quiet is not given, or always with --progress.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace quadzip::cli {

class Progress {
 public:
  explicit Progress(bool on);
  ~Progress() { done(); }
  void done();  // stops the ticker and clears the line (before other output)
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // A new stage, drawn at once; fraction < 0: unknown.
  void stage(const std::string& what, double fraction = -1);
  // The current stage's fraction done, 0..1 (drawn by the next tick).
  void set_fraction(double f) { fraction_.store(f, std::memory_order_relaxed); }
  bool on() const { return on_; }

 private:
  void draw();
  void tick();

  bool on_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::atomic<double> fraction_{-1};
  std::mutex mu_;
  std::condition_variable cv_;
  std::string stage_;
  bool stop_ = false;
  std::thread ticker_;
};

}  // namespace quadzip::cli
