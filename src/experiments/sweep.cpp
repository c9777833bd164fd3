// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Parameter sweeps: the sweep file, the run of one point, the local thread pool
// (docs/sweeps.md).
#include "truckmpc/experiments/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "common/detail/file_io.hpp"
#include "common/detail/yaml_reader.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/common/sha256.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/experiments/traffic_draw.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::experiments {

namespace {

using truckmpc::detail::YamlMap;

constexpr std::uint64_t kMaxRuns = 1000000;
constexpr std::size_t kMaxValues = 100000;

// A number as the shortest text that reads back to the same double; integers without a point.
std::string numberText(double v) {
  char b[40];
  if (std::nearbyint(v) == v && std::abs(v) < 9.0e15) {
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
  }
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(b, sizeof b, "%.*g", prec, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

// A YAML value of the sweep file as JSON (numbers, booleans, strings, lists, mappings).
nlohmann::ordered_json yamlToJson(const YAML::Node& n) {
  if (n.IsSequence()) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& e : n) a.push_back(yamlToJson(e));
    return a;
  }
  if (n.IsMap()) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (auto it = n.begin(); it != n.end(); ++it) o[it->first.Scalar()] = yamlToJson(it->second);
    return o;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string s = n.Scalar();
  if (n.Tag() != "!") {  // a plain (unquoted) scalar may be a number or a boolean
    if (s == "true") return true;
    if (s == "false") return false;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (!s.empty() && end && *end == '\0' && std::isfinite(v)) return v;
  }
  return s;
}

std::string jsonText(const nlohmann::ordered_json& j) {
  if (j.is_number()) return numberText(j.get<double>());
  return j.dump();
}

// The values of a grid: from + i * step for i = 0..n (the end included when on the grid).
std::vector<std::string> gridValues(YamlMap& g) {
  const double from = g.number("from", -1e12, 1e12);
  const double to = g.number("to", -1e12, 1e12);
  const bool has_step = g.has("step"), has_count = g.has("count");
  if (has_step == has_count) g.fail("step", "or 'count' is required (exactly one of them)");
  std::vector<std::string> out;
  if (has_count) {
    const long n = g.integer("count", 1, static_cast<long>(kMaxValues));
    if (n == 1 && from != to) g.fail("count", "= 1 needs from = to");
    for (long i = 0; i < n; ++i)
      out.push_back(numberText(n == 1 ? from : from + i * (to - from) / (n - 1)));
  } else {
    const double step = g.number("step", 1e-12, 1e12);
    if (to < from) g.fail("to", "must be at least 'from'");
    const double n = std::floor((to - from) / step + 1e-9);
    if (n + 1 > kMaxValues) g.fail("step", "gives more than 100000 values");
    for (long i = 0; i <= static_cast<long>(n); ++i) out.push_back(numberText(from + i * step));
  }
  g.finish();
  return out;
}

// Uniform in [0, 1) from draw j of parameter p (counter-based: no shared stream).
double uniform01(std::uint64_t seed, std::size_t p, std::uint64_t j) {
  return static_cast<double>(runSeed(runSeed(seed, p), j) >> 11) * 0x1.0p-53;
}

// `count` seeded draws: uniform in [low, high), log_uniform, or normal (Box-Muller).
std::vector<std::string> randomValues(YamlMap& r, std::uint64_t seed, std::size_t p) {
  const std::string dist =
      r.choice("distribution", {"uniform", "log_uniform", "normal"}, "uniform");
  const long n = r.integer("count", 1, static_cast<long>(kMaxValues));
  const bool integer = r.boolean("integer", false);
  double lo = 0, hi = 0, mean = 0, std_dev = 0;
  if (dist == "normal") {
    mean = r.number("mean", -1e12, 1e12);
    std_dev = r.number("std", 0.0, 1e12);
  } else {
    lo = r.number("low", dist == "log_uniform" ? 1e-300 : -1e12, 1e12);
    hi = r.number("high", lo, 1e12);
  }
  r.finish();
  std::vector<std::string> out;
  for (long k = 0; k < n; ++k) {
    const double u = uniform01(seed, p, 2 * k), w = uniform01(seed, p, 2 * k + 1);
    double v = 0.0;
    if (dist == "uniform") v = lo + u * (hi - lo);
    if (dist == "log_uniform") v = std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)));
    if (dist == "normal")
      v = mean + std_dev * std::sqrt(-2.0 * std::log(1.0 - u)) * std::cos(2.0 * kPi * w);
    out.push_back(numberText(integer ? std::nearbyint(v) : v));
  }
  return out;
}

std::string resolveNear(const std::string& name, const std::string& near_file) {
  namespace fs = std::filesystem;
  if (fs::path(name).is_absolute()) return name;
  const fs::path near = fs::path(near_file).parent_path() / name;
  if (fs::exists(near)) return near.string();
  return dataPath(name);
}

// The scenario's one run for these values (the sweep's plant and variant).
io::ScenarioRun loadPoint(const Sweep& s,
                          const std::vector<std::pair<std::string, std::string>>& pt,
                          long long* traffic_draw) {
  io::ScenarioOverrides ov;
  ov.variant = s.variant;
  if (!s.plant.empty())
    ov.plants = {s.plant == "bicycle" ? sim::PlantKind::kBicycle : sim::PlantKind::kFourWheel};
  if (traffic_draw) *traffic_draw = -1;
  ov.set = s.fixed;
  for (const auto& [k, v] : pt) {
    if (k == kTrafficDrawKey) {
      if (traffic_draw) *traffic_draw = std::stoll(v);
    } else {
      ov.set.emplace_back(k, v);
    }
  }
  io::ScenarioFile f = io::loadScenarioFile(s.scenario_file, ov);
  const sim::PlantKind first = f.runs.front().spec.plant;
  std::vector<io::ScenarioRun> runs;
  for (auto& r : f.runs)
    if (r.spec.plant == first) runs.push_back(std::move(r));
  if (runs.size() != 1) {
    throw std::invalid_argument(s.scenario_file + " has " + std::to_string(runs.size()) +
                                " variants; the sweep's field 'variant' must name one");
  }
  return std::move(runs.front());
}

}  // namespace

std::uint64_t Sweep::runs() const {
  std::uint64_t n = 1;
  for (const auto& p : parameters) n *= p.values.size();
  return n;
}

Sweep loadSweepFile(const std::string& path, bool check_values) {
  const YAML::Node node = truckmpc::detail::loadYamlFile(path);
  Sweep s;
  s.file = path;
  YamlMap root(node, "", path);
  s.name = root.string("name");
  bool ok = !s.name.empty();
  for (char c : s.name)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  if (!ok) root.fail("name", "must be letters, digits, '_', '-', '.'");
  s.description = root.string("description", "");
  s.scenario_file = resolveNear(root.string("scenario"), path);
  s.scenario_sha256 = sha256Hex(truckmpc::detail::readTextFile(s.scenario_file, "scenario file",
                                                               truckmpc::detail::kYamlFileLimits));
  if (root.has("plant")) s.plant = root.choice("plant", {"bicycle", "four_wheel"}, "bicycle");
  s.variant = root.string("variant", "");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, std::numeric_limits<long>::max(), 1));
  if (root.has("set")) {
    YamlMap fixed = root.map("set");  // marks it read; the values are any YAML
    for (auto it = node["set"].begin(); it != node["set"].end(); ++it) {
      const std::string k = it->first.Scalar();
      fixed.touch(k);
      if (k == kTrafficDrawKey) fixed.fail(k, "is a parameter, not a scenario key");
      s.fixed.emplace_back(k, jsonText(yamlToJson(it->second)));
    }
  }
  std::vector<YamlMap> params = root.maps("parameters");
  if (params.empty()) root.fail("parameters", "must be a non-empty list of parameters");
  std::set<std::string> keys;
  for (std::size_t i = 0; i < params.size(); ++i) {
    YamlMap& p = params[i];
    SweepParameter sp;
    sp.key = p.string("key");
    if (!keys.insert(sp.key).second) p.fail("key", "= '" + sp.key + "' repeats an earlier key");
    for (const auto& [k, v] : s.fixed) {
      (void)v;
      if (k == sp.key) p.fail("key", "= '" + sp.key + "' is also in 'set'");
    }
    const int kinds = p.has("values") + p.has("grid") + p.has("random");
    if (kinds != 1) p.fail("values", "or 'grid' or 'random' is required (exactly one of them)");
    if (p.has("values")) {
      p.touch("values");
      const YAML::Node v = node["parameters"][i]["values"];
      if (!v.IsSequence() || v.size() == 0 || v.size() > kMaxValues)
        p.fail("values", "must be a non-empty list (at most 100000 values)");
      for (const auto& e : v) sp.values.push_back(jsonText(yamlToJson(e)));
    } else if (p.has("grid")) {
      YamlMap g = p.map("grid");
      sp.values = gridValues(g);
    } else {
      YamlMap r = p.map("random");
      sp.values = randomValues(r, s.seed, i);
    }
    if (sp.key == kTrafficDrawKey) {
      for (const auto& v : sp.values) {
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (*end != '\0' || d < 0 || d != std::floor(d) || d > 1e9)
          p.fail("values", "of 'traffic_draw' must be integers in [0, 1e9], got '" + v + "'");
      }
    }
    p.finish();
    s.parameters.push_back(std::move(sp));
  }
  root.touch("plot_metrics");
  if (node["plot_metrics"]) {
    const YAML::Node pm = node["plot_metrics"];
    if (!pm.IsSequence()) root.fail("plot_metrics", "must be a list of metric names");
    for (const auto& m : pm) s.plot_metrics.push_back(m.Scalar());
  } else {
    s.plot_metrics = {"lateral_error_max_m", "lateral_error_mean_m", "max_lateral_accel_mps2",
                      "speed_error_max_mps", "max_jerk_mps3"};
  }
  root.finish();
  std::uint64_t n = 1;
  for (const auto& p : s.parameters) {
    if (n > kMaxRuns / p.values.size())
      root.fail("parameters", "give more than 1000000 runs (the limit)");
    n *= p.values.size();
  }
  if (!check_values) return s;
  // Every value of every parameter, the others at their first value, against the scenario.
  std::vector<std::pair<std::string, std::string>> first;
  for (const auto& p : s.parameters) first.emplace_back(p.key, p.values.front());
  for (std::size_t i = 0; i < s.parameters.size(); ++i) {
    for (const auto& v : s.parameters[i].values) {
      auto pt = first;
      pt[i].second = v;
      long long draw = -1;
      try {
        const io::ScenarioRun run = loadPoint(s, pt, &draw);
        if (draw >= 0 && !run.randomize) {
          throw std::invalid_argument("it has no 'randomize' section for 'traffic_draw'");
        }
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(path + ": field 'parameters[" + std::to_string(i) +
                                    "]' (key '" + s.parameters[i].key + "' = " + v +
                                    ") does not fit the scenario: " + e.what());
      }
      if (s.parameters[i].values.size() > 50) break;  // long lists: the first 50 are checked
    }
  }
  return s;
}

std::vector<std::pair<std::string, std::string>> sweepPoint(const Sweep& sweep,
                                                            std::uint64_t index) {
  if (index >= sweep.runs()) {
    throw std::invalid_argument("--index " + std::to_string(index) +
                                " is out of range; allowed [0, " +
                                std::to_string(sweep.runs() - 1) + "]");
  }
  std::vector<std::pair<std::string, std::string>> pt(sweep.parameters.size());
  for (std::size_t k = sweep.parameters.size(); k-- > 0;) {
    const auto& p = sweep.parameters[k];
    pt[k] = {p.key, p.values[index % p.values.size()]};
    index /= p.values.size();
  }
  return pt;
}

io::RunRecord sweepRecordKey(const Sweep& sweep, std::uint64_t index) {
  io::RunRecord r;
  r.kind = "sweep";
  r.batch = sweep.name;
  r.run_index = static_cast<long long>(index);
  r.params = sweepPoint(sweep, index);
  r.plant = sweep.plant;
  r.variant = sweep.variant;
  r.scenario_file = sweep.scenario_file;
  r.scenario_sha256 = sweep.scenario_sha256;
  r.software_version = io::softwareVersion();
  std::string fixed;  // the `set` values are inputs too
  for (const auto& [k, v] : sweep.fixed)
    fixed += std::to_string(k.size()) + ":" + k + "=" + v + ";";
  r.run_key = io::runKey(r, fixed);
  return r;
}

io::RunRecord runSweepRun(const Sweep& sweep, std::uint64_t index) {
  io::RunRecord rec = sweepRecordKey(sweep, index);
  long long draw = -1;
  io::ScenarioRun run = loadPoint(sweep, rec.params, &draw);
  if (draw >= 0) {
    if (!run.randomize) {
      throw std::invalid_argument(sweep.scenario_file +
                                  " has no 'randomize' section for 'traffic_draw'");
    }
    // The traffic of `truckmpc montecarlo --seed <the run's seed> --index <draw>`.
    const TrafficDraw d = drawTraffic(run, run.spec.seed, static_cast<std::uint64_t>(draw));
    run.spec.seed = runSeed(run.spec.seed, static_cast<std::uint64_t>(draw));
    for (auto& v : drawnVehicles(d, run)) run.spec.vehicles.push_back(std::move(v));
  }
  run.spec.name = sweep.name + "/" + std::to_string(index);
  const sim::RunResult result = sim::run(run.vehicle, run.trajectory, run.spec);
  rec.scenario = run.scenario;
  rec.variant = run.variant;
  rec.plant = sim::toString(run.spec.plant);
  rec.seed = run.spec.seed;
  rec.summary_json = io::summaryJson(run, result, -1);
  if (!rec.summary_json.empty() && rec.summary_json.back() == '\n') rec.summary_json.pop_back();
  rec.metrics = io::metricsOfSummary(rec.summary_json);
  return rec;
}

void runSweep(const Sweep& sweep, const std::vector<std::uint64_t>& indices, int jobs,
              const std::function<void(const io::RunRecord&)>& done) {
  if (jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mu;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size() || failed.load()) return;
      try {
        const io::RunRecord r = runSweepRun(sweep, indices[k]);
        std::lock_guard<std::mutex> lock(mu);
        if (!failed.load()) done(r);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
    }
  };
  const int n =
      static_cast<int>(std::min<std::size_t>(jobs, std::max<std::size_t>(1, indices.size())));
  std::vector<std::thread> pool;
  for (int j = 1; j < n; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace truckmpc::experiments
