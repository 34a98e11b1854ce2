// Batch mode of the CLI: one job per file of a folder, run on several threads, with a
// progress line on a terminal and a summary table at the end.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace quadzip::cli {

struct BatchJob {
  std::filesystem::path in, out;
};

struct BatchResult {
  bool ok = false;
  std::string error;  // the failure, naming the file
  size_t in_bytes = 0, out_bytes = 0, vertices = 0, faces = 0;
  double ms = 0;
};

// The files below `dir` (recursively) whose extension is one of `exts` (lower case, with the
// dot), each mapped to the same relative path under `out_dir` with extension `out_ext`.
// Sorted by path, so runs are reproducible.
std::vector<BatchJob> batch_jobs(const std::filesystem::path& dir, const std::filesystem::path& out_dir,
                                 const std::vector<std::string>& exts, const std::string& out_ext);

// Runs work(job) for every job on `threads` threads (a job's exception becomes its error).
// Shows "[done/total] file" on stderr while running if `progress`.
std::vector<BatchResult> run_batch(const std::vector<BatchJob>& jobs, unsigned threads, bool progress,
                                   const std::function<BatchResult(const BatchJob&)>& work);

// A table of every file (sizes, ratio, time, status) and a totals line.
void print_batch_summary(FILE* out, const std::vector<BatchJob>& jobs, const std::vector<BatchResult>& results);

}  // namespace quadzip::cli
