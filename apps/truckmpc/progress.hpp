// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The progress bar of the long commands (suite, sweep, montecarlo): one line on stderr, rewritten
// in place, with the runs done, the rate and the time left — only when stderr is a terminal and
// the command is not --quiet.

#include <chrono>
#include <cstdint>
#include <string>

namespace truckmpc::app {

class ProgressBar {
 public:
  /// `label` starts the line ("sweep", "montecarlo"); `total` runs are expected. Draws nothing
  /// when `quiet` or when stderr is not a terminal.
  ProgressBar(std::string label, std::uint64_t total, bool quiet);
  /// Ends the line (when one was drawn).
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// `done` runs of the total are finished; redraws at most 10 times a second and at the end.
  void update(std::uint64_t done);
  /// Whether the bar is drawn at all.
  bool active() const { return active_; }
  /// Seconds since construction [s].
  double elapsedS() const;

 private:
  std::string label_;
  std::uint64_t total_;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point t0_, last_;
};

/// The bar's text for `done` of `total` runs after `elapsed_s` (for the tests and the bar).
std::string progressText(const std::string& label, std::uint64_t done, std::uint64_t total,
                         double elapsed_s);

}  // namespace truckmpc::app
