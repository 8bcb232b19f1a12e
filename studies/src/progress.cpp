#include "auvdx/studies/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace auvdx::studies {

Progress::Progress(std::string label, long total, bool force)
    : label_(std::move(label)),
      total_(total),
      enabled_(force || ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (enabled_ && !finished_) std::fputs("\n", stderr);
}

void Progress::advance(long n) {
  done_.fetch_add(n, std::memory_order_relaxed);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mu_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  if (now - last_draw_ < std::chrono::milliseconds(200) && done_.load() < total_) return;
  last_draw_ = now;
  draw(false);
}

void Progress::draw(bool final) {
  const long done = done_.load();
  const double el =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = el > 0 ? done / el : 0.0;
  const double left = rate > 0 ? (total_ - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s: %ld/%ld (%.0f%%)  %.1f s elapsed", label_.c_str(), done, total_,
               total_ > 0 ? 100.0 * done / total_ : 100.0, el);
  if (!final && done < total_ && done > 0)
    std::fprintf(stderr, ", ~%.0f s left   ", left);
  else
    std::fputs("            ", stderr);
  std::fflush(stderr);
}

void Progress::finish(const std::string& note) {
  std::lock_guard lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) {
    draw(true);
    std::fprintf(stderr, "%s%s\n", note.empty() ? "" : "  ", note.c_str());
  }
}

}  // namespace auvdx::studies
