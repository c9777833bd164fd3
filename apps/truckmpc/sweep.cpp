// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc sweep: every combination of a sweep file's parameters, on the local cores or on a Dask
// cluster (tools/dask_sweep.py), each run stored once in DIR/results.sqlite (docs/sweeps.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "commands.hpp"
#include "dask.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/experiments/sweep.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::app {

namespace {

constexpr const char* kPython = "/usr/bin/python3";

struct SweepArgs {
  std::string sweep;
  std::string out;
  int jobs = 0;
  long long index = -1;
  bool record = false;
  std::string scheduler;
  bool quiet = false;
  bool no_plots = false;
};

// Runs `todo` on the Dask cluster at `scheduler`: one task per run, each returning the run's
// record (docs/sweeps.md).
DaskTasks runSweepOnDask(const SweepArgs& a, const experiments::Sweep& sweep,
                         const std::vector<std::uint64_t>& todo,
                         const std::function<void(const io::RunRecord&)>& store) {
  return runOnDask(
      a.scheduler, {"sweep", std::filesystem::absolute(a.sweep).string()}, todo, a.out,
      [&](const io::RunRecord& r) {
        // A worker with other software or another scenario file gives another key.
        const io::RunRecord expect =
            experiments::sweepRecordKey(sweep, static_cast<std::uint64_t>(r.run_index));
        if (r.run_key != expect.run_key) {
          throw std::runtime_error("run " + std::to_string(r.run_index) +
                                   " came back from a worker with another key (another software "
                                   "version or scenario file on that worker?)");
        }
        store(r);
      });
}

bool plotSweep(const std::string& out, const experiments::Sweep& s, std::string& why) {
  const std::string script = dataPath("tools/plot_sweep.py");
  if (!std::filesystem::exists(script)) {
    why = "tools/plot_sweep.py not found";
    return false;
  }
  std::vector<std::string> c = {kPython, script,  out + "/results.sqlite", "--batch",
                                s.name,  "--out", out + "/plots"};
  for (const auto& p : s.parameters) c.insert(c.end(), {"--param", p.key});
  for (const auto& m : s.plot_metrics) c.insert(c.end(), {"--metric", m});
  return runChildren({c}, true, false, why);
}

int runSweepCommand(const SweepArgs& a) {
  const experiments::Sweep sweep = experiments::loadSweepFile(a.sweep, !a.record);
  if (a.record) {
    // One run for a distributed worker: its record on stdout, nothing written.
    if (a.index < 0) throw std::invalid_argument("--record needs --index");
    std::printf("%s\n", io::recordToJson(experiments::runSweepRun(sweep, a.index)).c_str());
    return kExitOk;
  }
  if (a.out.empty()) throw std::invalid_argument("--out is required (or --index I --record)");
  if (a.index >= 0) (void)experiments::sweepPoint(sweep, static_cast<std::uint64_t>(a.index));
  prepareOutDir(a.out, "--out");
  io::ResultsDb db(a.out + "/results.sqlite");
  std::vector<std::uint64_t> todo;
  std::uint64_t skipped = 0;
  const std::uint64_t first = a.index >= 0 ? static_cast<std::uint64_t>(a.index) : 0;
  const std::uint64_t last = a.index >= 0 ? first + 1 : sweep.runs();
  for (std::uint64_t i = first; i < last; ++i) {
    const io::RunRecord key = experiments::sweepRecordKey(sweep, i);
    if (db.has(key.run_key)) {
      db.addMember(sweep.name, static_cast<long long>(i), key.run_key);
      ++skipped;
    } else {
      todo.push_back(i);
    }
  }
  const int jobs =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto bar = std::make_unique<ProgressBar>("sweep " + sweep.name, todo.size(), a.quiet);
  std::uint64_t done = 0;
  DaskTasks tasks;
  auto store = [&](const io::RunRecord& r) {
    db.insert(r);
    bar->update(++done);
  };
  if (!todo.empty()) {
    if (a.scheduler.empty()) {
      experiments::runSweep(sweep, todo, jobs, store);
    } else {
      tasks = runSweepOnDask(a, sweep, todo, store);
    }
  }
  const double wall = bar->elapsedS();
  bar.reset();  // ends its line before anything else is printed
  if (done != todo.size()) {
    throw std::runtime_error(std::to_string(todo.size() - done) + " of " +
                             std::to_string(todo.size()) + " runs did not complete");
  }
  bool plotted = false;
  std::string why;
  if (!a.no_plots && a.index < 0) {
    plotted = plotSweep(a.out, sweep, why);
    if (!plotted && !a.quiet) std::fprintf(stderr, "truckmpc sweep: no plots: %s\n", why.c_str());
  }
  if (!a.quiet) {
    std::printf(
        "sweep %s: %llu runs (%llu run now, %llu already stored) in %.1f s (%.2f runs/s, %s) "
        "-> %s/results.sqlite%s\n",
        sweep.name.c_str(), static_cast<unsigned long long>(last - first),
        static_cast<unsigned long long>(done), static_cast<unsigned long long>(skipped), wall,
        wall > 0.0 ? done / wall : 0.0,
        a.scheduler.empty() ? (std::to_string(jobs) + " jobs").c_str()
                            : (a.scheduler + ": " + describe(tasks)).c_str(),
        a.out.c_str(), plotted ? (", " + a.out + "/plots/").c_str() : "");
  }
  return kExitOk;
}

}  // namespace

Command addSweepCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "sweep", "Run every combination of a sweep file's parameters (docs/sweeps.md)");
  auto a = std::make_shared<SweepArgs>();
  sub->add_option("sweep", a->sweep, "sweep file, e.g. scenarios/sweeps/weight_sweep.yaml")
      ->required();
  sub->add_option("--out", a->out, "output folder (results.sqlite, plots/)");
  sub->add_option("--jobs", a->jobs, "local worker threads (default: the hardware's concurrency)")
      ->check(CLI::Range(1, 1024));
  sub->add_option("--index", a->index, "only run I of the sweep")->check(CLI::Range(0LL, 999999LL));
  sub->add_flag("--record", a->record,
                "with --index: print the run's record (one JSON line) instead of storing it");
  sub->add_option("--scheduler", a->scheduler,
                  "run on the Dask cluster of this scheduler, e.g. tcp://host:8786")
      ->check(checkSchedulerAddress);
  sub->add_flag("--no-plots", a->no_plots, "do not draw plots/ (tools/plot_sweep.py)");
  sub->add_flag("--quiet", a->quiet, "no progress bar and no summary line");
  return {sub, [a]() { return runSweepCommand(*a); }};
}

}  // namespace truckmpc::app
