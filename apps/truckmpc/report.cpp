// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc report: the suite's report.md (and results.json, timing.json) from its results
// database alone, without running anything (docs/sweeps.md).
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "truckmpc/experiments/suite.hpp"
#include "truckmpc/io/run_output.hpp"

namespace truckmpc::app {

namespace {

struct ReportArgs {
  std::string db;
  std::string out;
  std::string results_json;
  std::string timing_json;
};

int runReportCommand(const ReportArgs& a) {
  // Everything is read and rendered before the first file is written: a refused database
  // writes nothing.
  const experiments::SuiteReportFiles f = experiments::suiteReportFromDb(a.db);
  io::writeFileAtomic(a.out, f.report_md);
  if (!a.results_json.empty()) io::writeFileAtomic(a.results_json, f.results_json);
  if (!a.timing_json.empty()) io::writeFileAtomic(a.timing_json, f.timing_json);
  std::cout << "wrote " << a.out << (a.results_json.empty() ? "" : ", " + a.results_json)
            << (a.timing_json.empty() ? "" : ", " + a.timing_json) << " from " << a.db << std::endl;
  return kExitOk;
}

}  // namespace

Command addReportCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "report",
      "Write the suite's report.md from its results database (DIR/results.sqlite of truckmpc "
      "suite), without running anything");
  auto a = std::make_shared<ReportArgs>();
  sub->add_option("db", a->db, "the suite's results database, e.g. results/results.sqlite")
      ->required();
  sub->add_option("--out", a->out, "the report to write, e.g. report.md")->required();
  sub->add_option("--results-json", a->results_json, "also write results.json here");
  sub->add_option("--timing-json", a->timing_json, "also write timing.json here");
  return {sub, [a]() { return runReportCommand(*a); }};
}

}  // namespace truckmpc::app
