// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// `truckmpc montecarlo`: row I of a batch equals run I alone byte for byte, the files do not
// depend on --jobs, and bad input gives one line on stderr, exit code 2 and no output file.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using truckmpc::testing::TempDir;

const std::string kScenario =
    std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct Outcome {
  int code = -1;
  std::string out, err;
};

Outcome cli(const TempDir& dir, const std::string& args) {
  const std::string out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd =
      std::string("'") + TRUCKMPC_CLI + "' montecarlo " + args + " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = readFile(out);
  o.err = readFile(err);
  return o;
}

std::string q(const std::string& s) {
  return "'" + s + "'";
}

// A run finished: exit code 0, or 4 when some run collided (not asserted away here: the
// controller's safety work of issue 10 is in progress).
void expectCompleted(const Outcome& o) {
  EXPECT_TRUE(o.code == 0 || o.code == 4) << o.code << ": " << o.err;
}

TEST(MonteCarloCli, RowOfTheBatchEqualsTheRunAloneAndJobsDoNotMatter) {
  TempDir dir;
  const std::string common = q(kScenario) + " --plant bicycle --runs 10 --seed 3 --quiet";
  const Outcome two = cli(dir, common + " --jobs 2 --out " + q(dir / "two"));
  expectCompleted(two);
  const Outcome one = cli(dir, common + " --jobs 1 --out " + q(dir / "one"));
  expectCompleted(one);
  const Outcome alone = cli(dir, common + " --index 7 --out " + q(dir / "alone"));
  expectCompleted(alone);
  EXPECT_TRUE(two.out.empty() && two.err.empty()) << two.out << two.err;  // --quiet

  const std::string batch = readFile(dir / "two/runs.csv");
  EXPECT_EQ(batch, readFile(dir / "one/runs.csv"));
  EXPECT_EQ(readFile(dir / "two/summary.json"), readFile(dir / "one/summary.json"));
  const auto rows = lines(batch), single = lines(readFile(dir / "alone/runs.csv"));
  ASSERT_EQ(rows.size(), 11u);
  ASSERT_EQ(single.size(), 2u);
  EXPECT_EQ(single[0], rows[0]);
  EXPECT_EQ(single[1], rows[8]);
  EXPECT_EQ(single[1].rfind("7,", 0), 0u);
  // Wall times only in the timing files.
  EXPECT_EQ(rows[0].find("wall"), std::string::npos);
  const auto t = nlohmann::json::parse(readFile(dir / "two/timing.json"));
  EXPECT_EQ(t["runs"], 10);
  EXPECT_EQ(t["jobs"], 2);
  EXPECT_GT(t["runs_per_s"].get<double>(), 0.0);
  EXPECT_EQ(lines(readFile(dir / "two/timing.csv")).size(), 11u);
  const auto s = nlohmann::json::parse(readFile(dir / "alone/summary.json"));
  EXPECT_EQ(s["runs"], 1);
  EXPECT_EQ(s["index"], 7);
  EXPECT_EQ(s["plant"], "bicycle");
}

// A database holding some runs of the batch (an interrupted batch, or a smaller one): only the
// others are run, and the files are those of an uninterrupted run, byte for byte.
TEST(MonteCarloCli, ABatchResumesFromTheRunsItsDatabaseHolds) {
  TempDir dir;
  const std::string common = q(kScenario) + " --plant bicycle --seed 3 --jobs 2";
  expectCompleted(cli(dir, common + " --runs 8 --quiet --out " + q(dir / "whole")));
  expectCompleted(cli(dir, common + " --runs 3 --quiet --out " + q(dir / "resumed")));
  const Outcome again = cli(dir, common + " --runs 8 --out " + q(dir / "resumed"));
  expectCompleted(again);
  EXPECT_NE(again.out.find("8 runs (5 run now, 3 already stored)"), std::string::npos) << again.out;
  EXPECT_EQ(readFile(dir / "resumed/runs.csv"), readFile(dir / "whole/runs.csv"));
  EXPECT_EQ(readFile(dir / "resumed/summary.json"), readFile(dir / "whole/summary.json"));
  // timing.* cover the runs run now.
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "resumed/timing.json"))["runs"], 5);
  EXPECT_EQ(lines(readFile(dir / "resumed/timing.csv")).size(), 6u);
  // Nothing left to run: every row comes from the database.
  const Outcome third = cli(dir, common + " --runs 8 --out " + q(dir / "resumed"));
  expectCompleted(third);
  EXPECT_NE(third.out.find("8 runs (0 run now, 8 already stored)"), std::string::npos) << third.out;
  EXPECT_EQ(readFile(dir / "resumed/runs.csv"), readFile(dir / "whole/runs.csv"));
  EXPECT_EQ(readFile(dir / "resumed/summary.json"), readFile(dir / "whole/summary.json"));
}

TEST(MonteCarloCli, ARecordIsTheRunOfTheBatch) {
  TempDir dir;
  const std::string common = q(kScenario) + " --plant bicycle --seed 3 --runs 4";
  const Outcome rec = cli(dir, common + " --index 2 --record");
  EXPECT_EQ(rec.code, 0) << rec.err;
  const auto j = nlohmann::json::parse(rec.out);
  EXPECT_EQ(j["kind"], "montecarlo");
  EXPECT_EQ(j["run_index"], 2);
  EXPECT_EQ(j["batch"], "montecarlo:randomized_traffic/bicycle/seed=3");
  EXPECT_FALSE(fs::exists(dir / "runs.csv"));
  const Outcome no_index = cli(dir, common + " --record");
  EXPECT_EQ(no_index.code, 2);
  EXPECT_NE(no_index.err.find("--record needs --index"), std::string::npos) << no_index.err;
}

TEST(MonteCarloCli, SummaryLineOnStdout) {
  TempDir dir;
  const Outcome o =
      cli(dir, q(kScenario) + " --plant bicycle --runs 2 --jobs 2 --out " + q(dir / "o"));
  expectCompleted(o);
  EXPECT_NE(o.out.find("montecarlo randomized_traffic/bicycle: 2 runs"), std::string::npos)
      << o.out;
}

// Bad input: one line on stderr naming the problem, exit code 2, no output file written.
void expectRejected(const TempDir& dir, const std::string& args, const std::string& expected) {
  SCOPED_TRACE(args);
  const std::string out = dir / "rejected";
  const Outcome o = cli(dir, args + " --out " + q(out));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_EQ(o.err.rfind("truckmpc montecarlo: error:", 0), 0u) << o.err;
  EXPECT_NE(o.err.find(expected), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out + "/runs.csv"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
}

TEST(MonteCarloCli, BadArgumentsAreRejected) {
  TempDir dir;
  const std::string f = q(kScenario);
  expectRejected(dir, f + " --runs 0", "--runs");
  expectRejected(dir, f + " --runs 3 --jobs 0", "--jobs");
  expectRejected(dir, f + " --runs 10 --index 10",
                 "--index 10 is out of range; allowed [0, 9] (--runs 10)");
  expectRejected(dir, f + " --runs 3 --seed -4", "--seed '-4' is not allowed");
  expectRejected(dir, f + " --runs 3 --plant tricycle", "--plant");
  expectRejected(dir, f, "--runs");
}

TEST(MonteCarloCli, BadScenarioFilesAreRejected) {
  TempDir dir;
  std::string text = readFile(kScenario);
  const std::string bad_field = dir.write(
      "bad_field.yaml", text.replace(text.find("gap_m: [25, 60]"), 15, "gap_m: [60, 25]"));
  expectRejected(dir, q(bad_field) + " --runs 3",
                 "bad_field.yaml: field 'randomize.lead.gap_m' = [60, 25] is not allowed");
  const std::string plain = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/follow_slower.yaml";
  expectRejected(dir, q(plain) + " --runs 3", "follow_slower.yaml: field 'randomize' is missing");
  text = readFile(kScenario);
  const std::string none =
      dir.write("none.yaml", text.replace(text.find("gap_m: [25, 60]"), 15, "gap_m: [0.5, 1]"));
  expectRejected(dir, q(none) + " --runs 3",
                 "none.yaml: field 'randomize': no acceptable draw in 1000 attempts for run 0");
}

}  // namespace
