#pragma once
/// \file progress.hpp
/// Progress on stderr for long work: shown only when stderr is a terminal (or when forced),
/// with done/total, rate and an estimate of the time left. Thread-safe.
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace auvdx::studies {

class Progress {
 public:
  Progress(std::string label, long total, bool force = false);
  ~Progress();
  /// Marks `n` more units done (safe from any thread).
  void advance(long n = 1);
  /// Final line (also on a non-terminal, one line).
  void finish(const std::string& note = "");
  bool enabled() const { return enabled_; }

 private:
  void draw(bool final);
  std::string label_;
  long total_;
  std::atomic<long> done_{0};
  bool enabled_;
  bool finished_ = false;
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace auvdx::studies
