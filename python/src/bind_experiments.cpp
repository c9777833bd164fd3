// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// One run of a sweep or of a Monte Carlo batch as its record: what a Dask task computes in the
// worker's own process (tools/dask_sweep.py, docs/sweeps.md).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "bindings.hpp"
#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/experiments/records.hpp"
#include "truckmpc/experiments/sweep.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::python {

namespace {

// A file loaded once per process and reused while neither its bytes nor those of the scenario
// it names change: a worker runs many tasks of the same sweep or batch.
template <typename Value>
struct Cached {
  std::string file_sha256;      // of the file asked for
  std::string scenario_file;    // the scenario it names (for a sweep; the file itself otherwise)
  std::string scenario_sha256;  // of that scenario's bytes when loaded
  std::shared_ptr<const Value> value;
};

// At most this many files per process; the oldest entry goes first (a worker serves one or two
// sweeps at a time).
constexpr std::size_t kMaxCached = 8;

template <typename Key, typename Value, typename Load>
std::shared_ptr<const Value> cachedLoad(std::map<Key, Cached<Value>>& cache, std::mutex& mu,
                                        const Key& key, const std::string& path, Load load) {
  const std::string sha = io::fileSha256(path);
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(key);
    if (it != cache.end() && it->second.file_sha256 == sha &&
        io::fileSha256(it->second.scenario_file) == it->second.scenario_sha256) {
      return it->second.value;
    }
  }
  Cached<Value> entry = load(sha);
  std::lock_guard<std::mutex> lock(mu);
  if (cache.size() >= kMaxCached && cache.find(key) == cache.end()) cache.erase(cache.begin());
  cache[key] = entry;
  return entry.value;
}

std::shared_ptr<const experiments::Sweep> loadSweep(const std::string& path) {
  static std::mutex mu;
  static std::map<std::pair<std::string, std::string>, Cached<experiments::Sweep>> cache;
  // Keyed by the path as given too: the record names the scenario file relative to it.
  const std::string abs = std::filesystem::absolute(path).lexically_normal().string();
  return cachedLoad(cache, mu, std::make_pair(abs, path), path, [&](const std::string& sha) {
    // Validated where it was submitted: the worker skips the check of every value.
    auto s = std::make_shared<const experiments::Sweep>(experiments::loadSweepFile(path, false));
    return Cached<experiments::Sweep>{sha, s->scenario_file, s->scenario_sha256, s};
  });
}

struct MonteCarloBase {
  io::ScenarioRun run;
  std::string sha256;
};

std::shared_ptr<const MonteCarloBase> loadBase(const std::string& path, const std::string& plant) {
  static std::mutex mu;
  static std::map<std::pair<std::string, std::string>, Cached<MonteCarloBase>> cache;
  const std::string abs = std::filesystem::absolute(path).lexically_normal().string();
  return cachedLoad(cache, mu, std::make_pair(abs, plant), path, [&](const std::string& sha) {
    auto b = std::make_shared<const MonteCarloBase>(
        MonteCarloBase{experiments::loadMonteCarloBase(path, plant), sha});
    return Cached<MonteCarloBase>{sha, path, sha, b};
  });
}

}  // namespace

void bindExperiments(py::module_& m) {
  m.def(
      "sweep_record",
      [](const std::string& sweep_file, std::uint64_t index) {
        py::gil_scoped_release release;
        const auto sweep = loadSweep(sweep_file);
        if (index >= sweep->runs()) {
          throw std::invalid_argument("index " + std::to_string(index) +
                                      " is out of range; allowed [0, " +
                                      std::to_string(sweep->runs() - 1) + "] (" + sweep_file + ")");
        }
        return io::recordToJson(experiments::runSweepRun(*sweep, index));
      },
      py::arg("sweep_file"), py::arg("index"),
      "Runs run `index` of a sweep file and returns its record (one line of JSON), exactly what "
      "`truckmpc sweep FILE --index I --record` prints. The file is loaded once per process and "
      "reused while it and its scenario are unchanged (their SHA-256); its values are not "
      "re-checked against the scenario (that is done where the sweep is submitted). The GIL is "
      "released meanwhile.");
  m.def(
      "montecarlo_record",
      [](const std::string& scenario_file, std::uint64_t seed, std::uint64_t index,
         const std::string& plant) {
        py::gil_scoped_release release;
        const auto base = loadBase(scenario_file, plant);
        const experiments::MonteCarloRow row =
            experiments::runMonteCarloRun(base->run, seed, index);
        return io::recordToJson(
            experiments::monteCarloRecord(base->run, scenario_file, base->sha256, seed, row));
      },
      py::arg("scenario_file"), py::arg("seed"), py::arg("index"), py::arg("plant") = "",
      "Runs run `index` of the Monte Carlo batch `seed` of a scenario file with a randomize "
      "section (`plant` 'bicycle', 'four_wheel' or '' for the file's first) and returns its "
      "record (one line of JSON), exactly what `truckmpc montecarlo FILE --runs N --seed S "
      "--index I --record` prints. The file is loaded once per process and reused while it is "
      "unchanged (its SHA-256). The GIL is released meanwhile.");
  m.def("software_version", &io::softwareVersion,
        "The software version stored with every run of the results database (part of its key).");
}

}  // namespace truckmpc::python
