// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "commands.hpp"
#include "progress.hpp"
#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/experiments/records.hpp"
#include "truckmpc/io/results_db.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::app {

namespace {
struct MonteCarloArgs {
  std::string scenario;
  long long runs = 0;
  std::string seed;
  int jobs = 0;
  long long index = -1;
  std::string plant;
  std::string out;
  bool quiet = false;
};

// The scenario's one run to randomize: the chosen plant (default: the file's first).
io::ScenarioRun loadBase(const MonteCarloArgs& a) {
  io::ScenarioOverrides ov;
  if (a.plant == "bicycle") ov.plants = {sim::PlantKind::kBicycle};
  if (a.plant == "four_wheel" || a.plant == "four-wheel") ov.plants = {sim::PlantKind::kFourWheel};
  io::ScenarioFile file = io::loadScenarioFile(a.scenario, ov);
  if (!file.runs.front().variant.empty()) {
    throw std::invalid_argument(a.scenario +
                                ": field 'variants' is not allowed for montecarlo; allowed: a "
                                "file without variants");
  }
  if (!file.runs.front().randomize) {
    throw std::invalid_argument(a.scenario +
                                ": field 'randomize' is missing (montecarlo draws its traffic "
                                "from it; docs/scenarios.md)");
  }
  return std::move(file.runs.front());
}

int runMonteCarloCommand(const MonteCarloArgs& a) {
  const io::ScenarioRun base = loadBase(a);
  experiments::MonteCarloOptions o;
  o.seed = a.seed.empty() ? base.spec.seed : static_cast<std::uint64_t>(parseSeed(a.seed));
  o.runs = static_cast<std::uint64_t>(a.runs);
  o.only_index = a.index;
  o.jobs =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.only_index >= a.runs) {
    throw std::invalid_argument("--index " + std::to_string(a.index) +
                                " is out of range; allowed [0, " + std::to_string(a.runs - 1) +
                                "] (--runs " + std::to_string(a.runs) + ")");
  }
  // Before the first simulation: an unwritable folder is bad input, not a lost batch.
  prepareOutDir(a.out, "--out");
  const std::string sha = io::fileSha256(a.scenario);
  io::ResultsDb db(a.out + "/results.sqlite");
  std::vector<experiments::MonteCarloRow> rows;
  double wall = 0.0;
  {
    ProgressBar bar("montecarlo", o.only_index >= 0 ? 1 : o.runs, a.quiet);
    o.progress = [&bar](std::uint64_t d, std::uint64_t) { bar.update(d); };
    try {
      rows = experiments::runMonteCarlo(base, o);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(a.scenario + ": " + e.what());
    }
    wall = bar.elapsedS();
  }
  experiments::writeMonteCarloOutputs(a.out, base, o, rows, wall);
  // One row per run in DIR/results.sqlite; a run already stored (same inputs) is kept as it is.
  for (const auto& row : rows) {
    const io::RunRecord r = experiments::monteCarloRecord(base, a.scenario, sha, o.seed, row);
    if (db.has(r.run_key)) {
      db.addMember(r.batch, r.run_index, r.run_key);
    } else {
      db.insert(r);
    }
  }
  const int collided = experiments::runsWithCollision(rows);
  if (!a.quiet) {
    std::printf(
        "montecarlo %s/%s: %zu runs in %.1f s (%.2f runs/s, %d jobs), %d with a collision "
        "-> %s/{runs.csv,summary.json,timing.json,results.sqlite}\n",
        base.scenario.c_str(), sim::toString(base.spec.plant), rows.size(), wall,
        wall > 0.0 ? rows.size() / wall : 0.0, o.jobs, collided, a.out.c_str());
  }
  if (collided > 0) {
    std::fprintf(stderr, "truckmpc montecarlo: error: %d of %zu runs collided (%s/summary.json)\n",
                 collided, rows.size(), a.out.c_str());
    return kExitCollision;
  }
  return kExitOk;
}
}  // namespace

Command addMonteCarloCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "montecarlo", "Run a scenario's randomized traffic N times in parallel (docs/montecarlo.md)");
  auto a = std::make_shared<MonteCarloArgs>();
  sub->add_option("scenario", a->scenario,
                  "scenario file with a randomize section, e.g. scenarios/randomized_traffic.yaml")
      ->required();
  sub->add_option("--runs", a->runs, "number of runs N (indices 0..N-1)")
      ->required()
      ->check(CLI::Range(1LL, 1000000LL));
  sub->add_option("--seed", a->seed,
                  "batch seed, an integer in [0, 9223372036854775807] (default: the file's seed)");
  sub->add_option("--jobs", a->jobs, "worker threads (default: the hardware's concurrency)")
      ->check(CLI::Range(1, 1024));
  sub->add_option("--index", a->index, "run only run I of the batch (same row as in the batch)")
      ->check(CLI::Range(0LL, 999999LL));
  sub->add_option("--plant", a->plant, "plant: four_wheel or bicycle (default: the file's first)")
      ->check(CLI::IsMember({"four_wheel", "four-wheel", "bicycle"}));
  sub->add_option("--out", a->out,
                  "output folder (runs.csv, summary.json, timing.json, timing.csv, results.sqlite)")
      ->required();
  sub->add_flag("--quiet", a->quiet, "no progress bar and no summary line");
  return {sub, [a]() { return runMonteCarloCommand(*a); }};
}

}  // namespace truckmpc::app
