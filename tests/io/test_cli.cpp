// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The command line's contract: exit code 0 and the output files on success; on bad input a
// non-zero exit code, one line on stderr naming the problem, and no output written.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "support/cli_runner.hpp"
#include "support/short_scenario.hpp"
#include "support/summary_keys.hpp"
#include "support/temp_dir.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

using truckmpc::testing::kShortScenario;
using truckmpc::testing::Outcome;
using truckmpc::testing::q;
using truckmpc::testing::readFile;
using truckmpc::testing::runCli;
using truckmpc::testing::TempDir;

const std::string kScenarios = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/";

// Every summary.json file under `dir`.
int countSummaries(const std::string& dir) {
  if (!fs::exists(dir)) return 0;
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    n += e.path().filename() == "summary.json";
  return n;
}

TEST(Cli, RunWritesSummaryAndTrace) {
  TempDir dir;
  const std::string out = dir / "out";
  const Outcome o = runCli(dir, "run " + q(kScenarios + "straight.yaml") +
                                    " --plant bicycle --out " + q(out) + " --no-plots");
  ASSERT_EQ(o.code, 0) << o.err;
  ASSERT_TRUE(fs::exists(out + "/summary.json"));
  ASSERT_TRUE(fs::exists(out + "/trace.csv"));
  const nlohmann::json j = nlohmann::json::parse(readFile(out + "/summary.json"));
  truckmpc::testing::expectSummaryKeys(j);
  truckmpc::testing::expectTimingKeys(nlohmann::json::parse(readFile(out + "/timing.json")));
  EXPECT_EQ(j["scenario"], "straight");
  EXPECT_EQ(j["plant"], "bicycle");
  EXPECT_EQ(j["qp_failures"], 0);
  EXPECT_LE(j["lateral_error_max_m"].get<double>(), 1e-3);  // table 6.1 target on a straight road
  // 30 s at 50 ms: a header and 600 rows, each with as many fields as the header.
  const std::string csv = readFile(out + "/trace.csv");
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  const auto fields = std::count(header.begin(), header.end(), ',');
  int rows = 0, bad = 0;
  while (std::getline(lines, line)) {
    ++rows;
    bad += std::count(line.begin(), line.end(), ',') != fields;
  }
  EXPECT_EQ(rows, 600);
  EXPECT_EQ(bad, 0);
  EXPECT_NE(header.find("lateral_error_m"), std::string::npos);
  EXPECT_EQ(header.rfind("t_s", 0), 0u);
}

TEST(Cli, MissingScenarioFile) {
  TempDir dir;
  const std::string out = dir / "out";
  const Outcome o =
      runCli(dir, "run " + q(dir / "no_such_scenario.yaml") + " --out " + q(out) + " --no-plots");
  EXPECT_NE(o.code, 0);
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("no_such_scenario.yaml"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.rfind("truckmpc run: error:", 0), 0u) << o.err;
  EXPECT_EQ(countSummaries(out), 0);
}

// `truckmpc run` of the short scenario with the line `from` replaced by `to` fails: a non-zero
// exit code, one line on stderr that names `field`, and no summary written.
void expectBadShortScenario(const std::string& from, const std::string& to,
                            const std::string& field) {
  TempDir dir;
  std::string text = kShortScenario;
  text.replace(text.find(from), from.size(), to);
  const std::string file = dir.write("bad.yaml", text);
  const std::string out = dir / "out";
  const Outcome o = runCli(dir, "run " + q(file) + " --out " + q(out) + " --no-plots");
  EXPECT_NE(o.code, 0);
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find(field), std::string::npos) << o.err;
  EXPECT_EQ(countSummaries(out), 0);
}

TEST(Cli, BadScenarioField) {
  expectBadShortScenario("duration_s: 0.5", "duration_s: ten", "duration_s");
}

TEST(Cli, UnknownNestedKey) {
  // road.length_m missing or road.lenght_m unknown
  expectBadShortScenario("  length_m: 100", "  lenght_m: 100", "road.l");
}

TEST(Cli, MissingVariant) {
  TempDir dir;
  const Outcome o =
      runCli(dir, "run " + q(kScenarios + "noise.yaml") + " --variant sigma_9_seed_9 --out " +
                      q(dir / "out") + " --no-plots");
  EXPECT_NE(o.code, 0);
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("sigma_9_seed_9"), std::string::npos) << o.err;
  EXPECT_EQ(countSummaries(dir / "out"), 0);
}

// `truckmpc run` of the short scenario with the bad `options` fails: a non-zero exit code, a
// message on stderr and no summary written.
void expectShortRunFails(const std::string& options) {
  TempDir dir;
  const std::string file = dir.write("short.yaml", kShortScenario);
  const Outcome o =
      runCli(dir, "run " + q(file) + " " + options + " --out " + q(dir / "out") + " --no-plots");
  EXPECT_NE(o.code, 0);
  EXPECT_FALSE(o.err.empty());
  EXPECT_EQ(countSummaries(dir / "out"), 0);
}

TEST(Cli, UnknownPlant) {
  expectShortRunFails("--plant truck");
}

TEST(Cli, HorizonZero) {
  expectShortRunFails("--horizon 0");
}

TEST(Cli, NoCommandIsAnError) {
  TempDir dir;
  EXPECT_NE(runCli(dir, "").code, 0);
  EXPECT_NE(runCli(dir, "no-such-command").code, 0);
}

TEST(Cli, MalformedQpsFileNamesTheLine) {
  TempDir dir;
  // Line 4 is a ROWS line with three fields.
  const std::string file =
      dir.write("bad.QPS", "NAME bad\nROWS\n N obj\n L c1 extra\nCOLUMNS\nENDATA\n");
  const Outcome o = runCli(dir, "qp " + q(file));
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("bad.QPS:4"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.rfind("truckmpc qp: error:", 0), 0u) << o.err;
}

TEST(Cli, MissingQpsFile) {
  TempDir dir;
  const Outcome o = runCli(dir, "qp " + q(dir / "none.QPS"));
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("none.QPS"), std::string::npos) << o.err;
}

TEST(Cli, HelpExitsZero) {
  TempDir dir;
  for (const char* c :
       {"--help", "run --help", "suite --help", "qp --help", "references --help", "demo --help"}) {
    const Outcome o = runCli(dir, c);
    EXPECT_EQ(o.code, 0) << c << ": " << o.err;
    EXPECT_FALSE(o.out.empty()) << c;
  }
  const Outcome run = runCli(dir, "run --help");
  for (const char* opt : {"--plant", "--horizon", "--seed", "--out", "--dump-qp"}) {
    EXPECT_NE(run.out.find(opt), std::string::npos) << opt;
  }
}

TEST(Cli, DumpQpWritesQpsFilesThatSolve) {
  TempDir dir;
  const std::string file = dir.write("short.yaml", kShortScenario);
  const std::string qdir = dir / "qp";
  const Outcome o = runCli(
      dir, "run " + q(file) + " --out " + q(dir / "out") + " --dump-qp " + q(qdir) + " --no-plots");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(dir / "out/summary.json"));
  // One file per control step: 0.5 s / 50 ms = 10.
  int files = 0;
  for (const auto& e : fs::directory_iterator(qdir)) files += e.path().extension() == ".QPS";
  EXPECT_EQ(files, 10);
  ASSERT_TRUE(fs::exists(qdir + "/step_0000.QPS"));
  EXPECT_TRUE(fs::exists(qdir + "/step_0009.QPS"));
  EXPECT_FALSE(fs::exists(qdir + "/step_0010.QPS"));
  const Outcome s = runCli(dir, "qp " + q(qdir + "/step_0000.QPS") + " --repeat 3");
  ASSERT_EQ(s.code, 0) << s.err;
  const nlohmann::json j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["status"], "solved");
  EXPECT_GT(j["n"].get<int>(), 0);
  EXPECT_TRUE(j["objective"].is_number());
}

}  // namespace
