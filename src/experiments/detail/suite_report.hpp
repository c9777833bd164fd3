// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The suite's report written two ways, for the test that they are the same byte for byte
// (tests/experiments/test_suite.cpp): from the suite's results in memory, as the report was
// written before it was generated from the database, and from the database they were stored in
// (what runSuite and `truckmpc report` write). Private to the experiments module.

#include <string>

#include "truckmpc/experiments/suite.hpp"

namespace truckmpc::experiments::detail {

struct SuiteReportBothWays {
  SuiteReportFiles from_memory;  ///< rendered from the runs' results in memory
  SuiteReportFiles from_db;      ///< stored in the database, read back, rendered
  long long stored_runs = 0;     ///< runs stored [-]
};

/// Runs every experiment of the suite (options.out_dir receives the run folders when
/// options.write_runs), renders the report from memory, stores the suite in `db_path` (a new
/// file) and renders the report from it.
SuiteReportBothWays suiteReportBothWays(const SuiteOptions& options, const std::string& db_path);

}  // namespace truckmpc::experiments::detail
