// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc results: the runs of a results database as a table or CSV (docs/sweeps.md).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::app {

namespace {

struct ResultsArgs {
  std::string db;
  std::string where;
  std::vector<std::string> metrics;
  bool csv = false;
};

// The metrics shown by default in the table (the CSV has all of them).
const std::vector<std::string> kDefaultMetrics = {"lateral_error_max_m", "lateral_error_mean_m",
                                                  "max_lateral_accel_mps2", "collisions",
                                                  "qp_failures"};

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

int runResultsCommand(const ResultsArgs& a) {
  const io::ResultsDb db = io::ResultsDb::openReadOnly(a.db);
  std::vector<std::string> metrics = a.metrics;
  if (metrics.size() == 1 && metrics.front() == "all") metrics.clear();
  if (metrics.empty() && !a.csv && a.metrics.empty()) metrics = kDefaultMetrics;
  const io::ResultsTable t = db.table(a.where, metrics);
  if (a.csv) {
    for (std::size_t i = 0; i < t.columns.size(); ++i)
      std::printf("%s%s", i ? "," : "", csvCell(t.columns[i]).c_str());
    std::printf("\n");
    for (const auto& r : t.rows) {
      for (std::size_t i = 0; i < r.size(); ++i)
        std::printf("%s%s", i ? "," : "", csvCell(r[i]).c_str());
      std::printf("\n");
    }
    return kExitOk;
  }
  std::vector<std::size_t> width(t.columns.size());
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    width[i] = t.columns[i].size();
    for (const auto& r : t.rows) width[i] = std::max(width[i], r[i].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i)
      std::printf("%s%-*s", i ? "  " : "", static_cast<int>(width[i]), cells[i].c_str());
    std::printf("\n");
  };
  line(t.columns);
  for (const auto& r : t.rows) line(r);
  std::printf("(%zu runs)\n", t.rows.size());
  return kExitOk;
}

}  // namespace

Command addResultsCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "results", "Print the runs of a results database (DIR/results.sqlite; docs/sweeps.md)");
  auto a = std::make_shared<ResultsArgs>();
  sub->add_option("db", a->db, "results database, e.g. out/results.sqlite")->required();
  sub->add_option("--where", a->where,
                  "an SQL condition over the columns, e.g. '\"controller.horizon\" >= 20 AND "
                  "plant = ''bicycle'''");
  sub->add_option("--metric", a->metrics,
                  "a metric column to show (repeatable; 'all' for every metric; default: a few "
                  "in the table, all in the CSV)");
  sub->add_flag("--csv", a->csv, "print CSV instead of a table");
  return {sub, [a]() { return runResultsCommand(*a); }};
}

}  // namespace truckmpc::app
