// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Monte Carlo batches: a run is reproducible alone from (seed, index), the outputs do not depend
// on the number of threads, and the summary agrees with the rows.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::experiments {
namespace {

io::ScenarioRun shipped(sim::PlantKind plant) {
  io::ScenarioOverrides ov;
  ov.plants = {plant};
  return io::loadScenarioFile(
             std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml", ov)
      .runs.front();
}

// A batch of `runs` runs seeded `seed` on `jobs` threads.
MonteCarloOptions batchOptions(std::uint64_t seed, std::uint64_t runs, int jobs) {
  MonteCarloOptions o;
  o.seed = seed;
  o.runs = runs;
  o.jobs = jobs;
  return o;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(MonteCarlo, OutputsDoNotDependOnTheNumberOfThreads) {
  const io::ScenarioRun base = shipped(sim::PlantKind::kBicycle);
  MonteCarloOptions o = batchOptions(11, 6, 1);
  const auto one = runMonteCarlo(base, o);
  o.jobs = 3;
  const auto three = runMonteCarlo(base, o);
  EXPECT_EQ(runsCsv(base, one), runsCsv(base, three));
  EXPECT_EQ(summaryJson(base, o, one), summaryJson(base, o, three));
  for (std::size_t i = 0; i < three.size(); ++i) EXPECT_EQ(three[i].index, i);
}

TEST(MonteCarlo, ARunAloneGivesItsRowOfTheBatch) {
  const io::ScenarioRun base = shipped(sim::PlantKind::kBicycle);
  MonteCarloOptions o = batchOptions(5, 5, 2);
  const auto batch = lines(runsCsv(base, runMonteCarlo(base, o)));
  ASSERT_EQ(batch.size(), 6u);
  const auto alone = lines(runsCsv(base, {runMonteCarloRun(base, 5, 3)}));
  ASSERT_EQ(alone.size(), 2u);
  EXPECT_EQ(alone[0], batch[0]);
  EXPECT_EQ(alone[1], batch[4]);
  o.only_index = 3;
  const auto rows = runMonteCarlo(base, o);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(lines(runsCsv(base, rows))[1], batch[4]);
}

TEST(MonteCarlo, SummaryAgreesWithTheRows) {
  const io::ScenarioRun base = shipped(sim::PlantKind::kBicycle);
  MonteCarloOptions o = batchOptions(2, 4, 2);
  const auto rows = runMonteCarlo(base, o);
  const auto j = nlohmann::json::parse(summaryJson(base, o, rows));
  long long violations = 0, fallback = 0, rejected = 0;
  for (const auto& r : rows) {
    violations += r.metrics.safe_distance_violations;
    fallback += r.metrics.fallback_steps;
    rejected += r.draw.rejected_unavoidable + r.draw.rejected_inconsistent;
    EXPECT_LE(r.violations_not_cut_in, r.metrics.safe_distance_violations);
    if (!r.draw.cut_in.present) {
      EXPECT_EQ(r.violations_not_cut_in, r.metrics.safe_distance_violations);
    }
    EXPECT_EQ(r.run_seed, runSeed(2, r.index));
    EXPECT_EQ(r.metrics.control_steps, 700);  // 35 s at 50 ms
  }
  EXPECT_EQ(j["runs"], 4);
  EXPECT_EQ(j["safe_distance_violations"], violations);
  EXPECT_EQ(j["fallback_steps"], fallback);
  EXPECT_EQ(j["rejected_draws"]["total"], rejected);
  EXPECT_EQ(j["runs_with_collision"], runsWithCollision(rows));
  const auto t = nlohmann::json::parse(timingJson(o, rows, 1.0));
  EXPECT_EQ(t["runs_per_s"], 4.0);
}

TEST(MonteCarlo, BadOptionsAreRejected) {
  const io::ScenarioRun base = shipped(sim::PlantKind::kBicycle);
  MonteCarloOptions o;
  o.runs = 0;
  EXPECT_THROW(runMonteCarlo(base, o), std::invalid_argument);
  o.runs = 3;
  o.jobs = 0;
  EXPECT_THROW(runMonteCarlo(base, o), std::invalid_argument);
  o.jobs = 1;
  o.only_index = 3;
  EXPECT_THROW(runMonteCarlo(base, o), std::invalid_argument);
  io::ScenarioRun plain = base;
  plain.randomize.reset();
  o.only_index = -1;
  EXPECT_THROW(runMonteCarlo(plain, o), std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::experiments
