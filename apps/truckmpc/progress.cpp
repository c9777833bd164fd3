// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <utility>

namespace truckmpc::app {

std::string progressText(const std::string& label, std::uint64_t done, std::uint64_t total,
                         double elapsed_s) {
  constexpr int kWidth = 30;
  const int filled = total > 0 ? static_cast<int>(kWidth * done / total) : kWidth;
  std::string bar(filled, '#');
  bar += std::string(kWidth - filled, '.');
  const double rate = elapsed_s > 0.0 ? done / elapsed_s : 0.0;
  char b[200];
  if (rate > 0.0) {
    std::snprintf(b, sizeof b, "%s [%s] %llu/%llu runs  %.2f runs/s  %.0f s left ", label.c_str(),
                  bar.c_str(), static_cast<unsigned long long>(done),
                  static_cast<unsigned long long>(total), rate, (total - done) / rate);
  } else {
    std::snprintf(b, sizeof b, "%s [%s] %llu/%llu runs ", label.c_str(), bar.c_str(),
                  static_cast<unsigned long long>(done), static_cast<unsigned long long>(total));
  }
  return b;
}

ProgressBar::ProgressBar(std::string label, std::uint64_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      active_(!quiet && ::isatty(STDERR_FILENO)),
      t0_(std::chrono::steady_clock::now()),
      last_(t0_) {
  if (active_) update(0);
}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fputc('\n', stderr);
}

double ProgressBar::elapsedS() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void ProgressBar::update(std::uint64_t done) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  std::fprintf(stderr, "\r%s", progressText(label_, done, total_, elapsedS()).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace truckmpc::app
