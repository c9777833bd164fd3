// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "commands.hpp"
#include "dask.hpp"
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
  std::string scheduler;
  bool record = false;
  bool quiet = false;
};

// The runs of the batch: the stored ones rebuilt from the database, the others run (locally or
// on Dask) and stored as each one finishes, so that an interrupted batch resumes where it was.
struct Batch {
  std::vector<experiments::MonteCarloRow> rows;  // by index
  std::vector<experiments::MonteCarloRow> now;   // the rows run now (for timing.*)
  std::uint64_t stored = 0;                      // rows taken from the database
  DaskTasks tasks;
  double wall_s = 0.0;
};

Batch runBatch(const MonteCarloArgs& a, const io::ScenarioRun& base,
               const experiments::MonteCarloOptions& o, const std::string& sha, io::ResultsDb& db) {
  const std::vector<std::uint64_t> indices = experiments::monteCarloIndices(o);
  // Every draw first: ranges without acceptable draws fail before any simulation.
  try {
    for (std::uint64_t i : indices) experiments::drawTraffic(base, o.seed, i);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(a.scenario + ": " + e.what());
  }
  Batch b;
  std::map<std::uint64_t, experiments::MonteCarloRow> rows;
  std::vector<std::uint64_t> todo;
  for (std::uint64_t i : indices) {
    const io::RunRecord key = experiments::monteCarloRecordKey(base, a.scenario, sha, o.seed, i);
    if (const auto summary = db.storedSummary(key.run_key)) {
      io::RunRecord r = key;
      r.summary_json = *summary;
      rows[i] = experiments::monteCarloRowFromRecord(base, o.seed, r);
      db.addMember(r.batch, r.run_index, r.run_key);
      ++b.stored;
    } else {
      todo.push_back(i);
    }
  }
  ProgressBar bar("montecarlo", todo.size(), a.quiet);
  std::uint64_t done = 0;
  auto store = [&](const experiments::MonteCarloRow& row, const io::RunRecord& r) {
    db.insert(r);
    rows[row.index] = row;
    bar.update(++done);
  };
  if (!todo.empty() && a.scheduler.empty()) {
    experiments::runMonteCarloRuns(
        base, o.seed, todo, o.jobs, [&](const experiments::MonteCarloRow& row) {
          store(row, experiments::monteCarloRecord(base, a.scenario, sha, o.seed, row));
          b.now.push_back(row);
        });
  } else if (!todo.empty()) {
    const std::vector<std::string> task = {
        "montecarlo", std::filesystem::absolute(a.scenario).string(),
        "--seed",     std::to_string(o.seed),
        "--plant",    sim::toString(base.spec.plant)};
    b.tasks = runOnDask(a.scheduler, task, todo, a.out, [&](const io::RunRecord& r) {
      const io::RunRecord key = experiments::monteCarloRecordKey(
          base, a.scenario, sha, o.seed, static_cast<std::uint64_t>(r.run_index));
      if (r.run_key != key.run_key || rows.count(static_cast<std::uint64_t>(r.run_index))) {
        throw std::runtime_error("run " + std::to_string(r.run_index) +
                                 " came back from a worker with another key (another software "
                                 "version or scenario file on that worker?) or twice");
      }
      // The row the record holds (checked whole), stored as a local run stores it: the metrics
      // and parameters of a record sent as JSON are not those of a Monte Carlo record.
      const experiments::MonteCarloRow row = experiments::monteCarloRowFromRecord(base, o.seed, r);
      store(row, experiments::monteCarloRecord(base, a.scenario, sha, o.seed, row));
    });
  }
  b.wall_s = bar.elapsedS();
  if (done != todo.size()) {
    throw std::runtime_error(std::to_string(todo.size() - done) + " of " +
                             std::to_string(todo.size()) + " runs did not complete");
  }
  for (auto& [i, row] : rows) b.rows.push_back(std::move(row));
  std::sort(b.now.begin(), b.now.end(),
            [](const auto& x, const auto& y) { return x.index < y.index; });
  return b;
}

int runMonteCarloCommand(const MonteCarloArgs& a) {
  const io::ScenarioRun base = experiments::loadMonteCarloBase(a.scenario, a.plant);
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
  const std::string sha = io::fileSha256(a.scenario);
  if (a.record) {
    // One run for a distributed worker: its record on stdout, nothing written.
    if (a.index < 0) throw std::invalid_argument("--record needs --index");
    experiments::MonteCarloRow row;
    try {
      row = experiments::runMonteCarloRun(base, o.seed, static_cast<std::uint64_t>(a.index));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(a.scenario + ": " + e.what());
    }
    std::printf("%s\n",
                io::recordToJson(experiments::monteCarloRecord(base, a.scenario, sha, o.seed, row))
                    .c_str());
    return kExitOk;
  }
  if (a.out.empty()) throw std::invalid_argument("--out is required (or --index I --record)");
  // Before the first simulation: an unwritable folder is bad input, not a lost batch.
  prepareOutDir(a.out, "--out");
  io::ResultsDb db(a.out + "/results.sqlite");
  const Batch b = runBatch(a, base, o, sha, db);
  experiments::writeMonteCarloOutputs(a.out, base, o, b.rows, b.now, b.wall_s);
  const int collided = experiments::runsWithCollision(b.rows);
  if (!a.quiet) {
    const std::string where = a.scheduler.empty() ? std::to_string(o.jobs) + " jobs"
                                                  : a.scheduler + ": " + describe(b.tasks);
    const std::size_t now = b.rows.size() - b.stored;
    std::printf(
        "montecarlo %s/%s: %zu runs (%zu run now, %llu already stored) in %.1f s (%.2f runs/s, "
        "%s), %d with a collision -> %s/{runs.csv,summary.json,timing.json,results.sqlite}\n",
        base.scenario.c_str(), sim::toString(base.spec.plant), b.rows.size(), now,
        static_cast<unsigned long long>(b.stored), b.wall_s, b.wall_s > 0.0 ? now / b.wall_s : 0.0,
        where.c_str(), collided, a.out.c_str());
  }
  if (collided > 0) {
    std::fprintf(stderr, "truckmpc montecarlo: error: %d of %zu runs collided (%s/summary.json)\n",
                 collided, b.rows.size(), a.out.c_str());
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
  sub->add_option(
      "--out", a->out,
      "output folder (runs.csv, summary.json, timing.json, timing.csv, results.sqlite)");
  sub->add_option("--scheduler", a->scheduler,
                  "run on the Dask cluster of this scheduler, e.g. tcp://host:8786")
      ->check(checkSchedulerAddress);
  sub->add_flag("--record", a->record,
                "with --index: print the run's record (one JSON line) instead of storing it");
  sub->add_flag("--quiet", a->quiet, "no progress bar and no summary line");
  return {sub, [a]() { return runMonteCarloCommand(*a); }};
}

}  // namespace truckmpc::app
