#include "batch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <mutex>
#include <system_error>
#include <thread>

namespace quadzip::cli {

namespace fs = std::filesystem;

std::vector<BatchJob> batch_jobs(const fs::path& dir, const fs::path& out_dir, const std::vector<std::string>& exts,
                                 const std::string& out_ext) {
  std::vector<BatchJob> jobs;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    std::string ext = it->path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (std::find(exts.begin(), exts.end(), ext) == exts.end()) continue;
    fs::path out = out_dir / fs::relative(it->path(), dir);
    out.replace_extension(out_ext);
    jobs.push_back({it->path(), out});
  }
  std::sort(jobs.begin(), jobs.end(), [](const BatchJob& a, const BatchJob& b) { return a.in < b.in; });
  return jobs;
}

std::vector<BatchResult> run_batch(const std::vector<BatchJob>& jobs, unsigned threads, bool progress,
                                   const std::function<BatchResult(const BatchJob&)>& work) {
  std::vector<BatchResult> results(jobs.size());
  std::atomic<size_t> next{0}, done{0};
  std::mutex print;
  const auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < jobs.size();) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        results[i] = work(jobs[i]);
      } catch (const std::exception& e) {
        results[i].ok = false, results[i].error = jobs[i].in.string() + ": " + e.what();
      }
      results[i].ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "\r\033[K[%zu/%zu] %s", d, jobs.size(), jobs[i].in.filename().string().c_str());
        std::fflush(stderr);
      }
    }
  };
  threads = std::max(1u, std::min<unsigned>(threads, unsigned(std::max<size_t>(1, jobs.size()))));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (progress) std::fprintf(stderr, "\r\033[K");
  return results;
}

void print_batch_summary(FILE* out, const std::vector<BatchJob>& jobs, const std::vector<BatchResult>& results) {
  size_t width = 4;
  for (const BatchJob& j : jobs) width = std::max(width, j.in.string().size());
  std::fprintf(out, "%-*s %10s %10s %8s %9s %9s %9s  %s\n", int(width), "file", "vertices", "faces", "ratio",
               "in KiB", "out KiB", "ms", "status");
  size_t ok = 0, in = 0, outb = 0;
  double ms = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const BatchResult& r = results[i];
    if (r.ok) ++ok, in += r.in_bytes, outb += r.out_bytes;
    ms += r.ms;
    std::fprintf(out, "%-*s %10zu %10zu %8.2f %9.1f %9.1f %9.1f  %s\n", int(width), jobs[i].in.string().c_str(),
                 r.vertices, r.faces, r.ok && r.out_bytes ? double(r.in_bytes) / double(r.out_bytes) : 0.0,
                 double(r.in_bytes) / 1024, double(r.out_bytes) / 1024, r.ms, r.ok ? "ok" : "FAILED");
  }
  std::fprintf(out, "%zu of %zu files ok; %.1f KiB -> %.1f KiB (%.2fx) in the files that succeeded; %.0f ms of work\n",
               ok, jobs.size(), double(in) / 1024, double(outb) / 1024, outb ? double(in) / double(outb) : 0.0, ms);
}

}  // namespace quadzip::cli
