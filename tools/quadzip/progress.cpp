#include "progress.h"

#include <cstdio>

namespace quadzip::cli {

Progress::Progress(bool on) : on_(on) {
  if (on_) ticker_ = std::thread([this] { tick(); });
}

void Progress::done() {
  if (!on_) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  ticker_.join();
  on_ = false;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

void Progress::stage(const std::string& what, double fraction) {
  if (!on_) return;
  std::lock_guard<std::mutex> lock(mu_);
  stage_ = what;
  fraction_.store(fraction, std::memory_order_relaxed);
  draw();
}

// Called with mu_ held.
void Progress::draw() {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double f = fraction_.load(std::memory_order_relaxed);
  std::string bar;
  if (f >= 0) {
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(std::min(1.0, f) * kWidth + 0.5);
    bar = " [" + std::string(size_t(filled), '#') + std::string(size_t(kWidth - filled), ' ') + "] " +
          std::to_string(static_cast<int>(std::min(1.0, f) * 100 + 0.5)) + "%";
  }
  std::fprintf(stderr, "\r\033[Kquadzip: %s%s %.1f s", stage_.c_str(), bar.c_str(), seconds);
  std::fflush(stderr);
}

void Progress::tick() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, std::chrono::milliseconds(150), [this] { return stop_; }))
    if (!stage_.empty()) draw();
}

}  // namespace quadzip::cli
