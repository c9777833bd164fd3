// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Hostile and broken inputs ("The house", items 16-22): every one gives one line on stderr naming
// the file (or argument) and what is allowed, a non-zero exit code, within a second and under a
// 1 GB address-space limit; no shell is started; plotting children die with the command; the
// outputs are atomic, deterministic where they should be, and an interrupted suite leaves
// nothing half-written.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include "support/cli_runner.hpp"
#include "support/short_scenario.hpp"
#include "support/temp_dir.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "truckmpc/io/run_output.hpp"

namespace {

namespace fs = std::filesystem;
using truckmpc::testing::kShortScenario;
using truckmpc::testing::Outcome;
using truckmpc::testing::q;
using truckmpc::testing::readFile;
using truckmpc::testing::runCli;
using truckmpc::testing::TempDir;

const std::string kScenarios = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/";
const std::string kQpsDir = std::string(TRUCKMPC_TEST_DATA_DIR) + "/maros_meszaros/";

// The address-space cap of the bad-input runs. AddressSanitizer reserves terabytes of virtual
// memory for its shadow at start-up, so a sanitizer build cannot run under such a cap: there the
// cap is left out (the Release build's run of the same tests enforces it).
// A sanitizer build also runs several times slower, so the kill-after time of a command that
// does real work (a whole suite) is longer there; it only guards against hangs.
// The CPU-time bound of a rejected input: the contract's second for an optimised build; the
// sanitizers (and an unoptimised build) make the same work several times slower.
#if TRUCKMPC_SANITIZED
constexpr const char* kMemoryCap = "";
constexpr const char* kKillAfter = "timeout -s KILL 600 ";
constexpr double kCpuLimitS = 10.0;
#else
constexpr const char* kMemoryCap = "prlimit --as=1000000000 ";
constexpr const char* kKillAfter = "timeout -s KILL 20 ";
#ifdef NDEBUG
constexpr double kCpuLimitS = 1.0;
#else
constexpr double kCpuLimitS = 5.0;
#endif
#endif

// `truckmpc <args>` under a 1 GB address-space limit, killed after 20 s (see above); stdout and
// stderr in files of `dir`. `env` (e.g. "TRUCKMPC_DATA_DIR=...") is put before the command.
Outcome cli(const TempDir& dir, const std::string& args, const std::string& env = "") {
  return runCli(dir, args, env + (env.empty() ? "" : " ") + kKillAfter + kMemoryCap);
}

// A bad input: exit code 2, one line on stderr holding every one of `words`, fast.
void expectRejected(const Outcome& o, const std::vector<std::string>& words) {
  EXPECT_EQ(o.code, 2) << o.err.substr(0, 300);
  EXPECT_EQ(o.errLines(), 1) << o.err.substr(0, 300);
  EXPECT_LT(o.err.size(), 400u) << o.err.substr(0, 300);
  for (const auto& w : words) EXPECT_NE(o.err.find(w), std::string::npos) << w << ": " << o.err;
  // Within a second of CPU time (the command and its children): wall time on a shared machine
  // measures the other jobs too.
  EXPECT_LT(o.cpu_seconds, kCpuLimitS) << "wall " << o.seconds << " s; " << o.err;
}

std::string scenarioWithRoad(const std::string& csv) {
  return "name: road\nplants: [bicycle]\nduration_s: 0.5\nroad: {type: csv, file: '" + csv +
         "'}\nspeed: {profile: constant, speed_mps: 5}\n";
}

// A data folder whose tools/plot_run.py and plot_references.py are `script` (a harmless
// stand-in for the plotting: writes its pid, optionally sleeps).
std::string fakeTools(const TempDir& dir, const std::string& script) {
  fs::create_directories(dir / "data/tools");
  dir.write("data/tools/plot_run.py", script);
  dir.write("data/tools/plot_references.py", script);
  return "TRUCKMPC_DATA_DIR=" + q(dir / "data");
}

// ---------------------------------------------------------------------------------------------
// 16. No shell; plotting children never outlive the command.

TEST(NoShell, InjectionInRunOutCreatesNoFile) {
  TempDir dir;
  const std::string env = fakeTools(dir, "import sys\nsys.exit(0)\n");
  const std::string out = dir / "out';touch PWNED;'";
  const Outcome o =
      cli(dir, "run " + q(kScenarios + "straight.yaml") + " --plant bicycle --out \"" + out + "\"",
          "cd " + q(dir.path().string()) + " && " + env);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(dir / "PWNED")) << "the --out value was run by a shell";
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

TEST(NoShell, InjectionInReferencesOutCreatesNoFile) {
  TempDir dir;
  const std::string env = fakeTools(dir, "import sys\nsys.exit(0)\n");
  const std::string out = dir / "r';touch PWNED;'";
  const Outcome o =
      cli(dir, "references --out \"" + out + "\"", "cd " + q(dir.path().string()) + " && " + env);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(dir / "PWNED")) << "the --out value was run by a shell";
  EXPECT_TRUE(fs::exists(out + "/reference_paths.csv"));
}

bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

// Starts `truckmpc run` whose plotting is a child that records its pid and sleeps; sends
// `sig` to the command once the child runs; the child must be gone soon after.
void expectChildDiesWithParent(int sig) {
  TempDir dir;
  const std::string pid_file = dir / "child.pid";
  fakeTools(dir, "import os, sys, time\nopen(" + q(pid_file + ".tmp") +
                     ", 'w').write(str(os.getpid()))\nos.rename(" + q(pid_file + ".tmp") + ", " +
                     q(pid_file) + ")\ntime.sleep(60)\n");
  const std::string scenario = dir.write("short.yaml", kShortScenario);
  const std::string data = dir / "data", out = dir / "out";
  const pid_t parent = ::fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    ::setenv("TRUCKMPC_DATA_DIR", data.c_str(), 1);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(TRUCKMPC_CLI, TRUCKMPC_CLI, "run", scenario.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  pid_t child = 0;
  for (int i = 0; i < 400 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(pid_file)) child = std::stoi(readFile(pid_file));
  }
  if (child == 0) {
    ::kill(parent, SIGKILL);
    ::waitpid(parent, nullptr, 0);
    FAIL() << "the plotting child did not start";
  }
  EXPECT_TRUE(alive(child));
  ::kill(parent, sig);
  int status = 0;
  ::waitpid(parent, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = !alive(child);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(gone) << "the plotting child " << child << " outlived the command";
  if (!gone) ::kill(child, SIGKILL);
}

TEST(NoShell, PlottingChildDiesOnSigint) {
  expectChildDiesWithParent(SIGINT);
}
TEST(NoShell, PlottingChildDiesOnSigterm) {
  expectChildDiesWithParent(SIGTERM);
}
TEST(NoShell, PlottingChildDiesOnSigkill) {
  expectChildDiesWithParent(SIGKILL);
}

// ---------------------------------------------------------------------------------------------
// 17. YAML anchors and aliases.

TEST(BadYaml, AliasBombIsRejectedQuickly) {
  TempDir dir;
  // Ten aliases per level: merged variants expand to 10^7 nodes.
  std::string text = "name: bomb\nl0: &l0 {x: 1}\n";
  for (int i = 1; i <= 7; ++i) {
    text += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += std::string(k ? ", " : "") + "*l" + std::to_string(i - 1);
    text += "]\n";
  }
  text += "variants:\n  - {name: a}\n  - {name: b}\n";
  const std::string file = dir.write("bomb.yaml", text);
  expectRejected(cli(dir, "run " + q(file)), {"bomb.yaml", "anchor"});
}

TEST(BadYaml, AnchorInVehicleFileIsRejected) {
  TempDir dir;
  std::string text = readFile(std::string(TRUCKMPC_SOURCE_DIR) + "/vehicles/thesis_truck.yaml");
  const auto at = text.find("mass_kg: 17130");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "mass_kg: &m 17130");
  const std::string file = dir.write("anchor_truck.yaml", text);
  expectRejected(cli(dir, "demo --vehicle " + q(file)), {"anchor_truck.yaml", "anchor"});
}

// ---------------------------------------------------------------------------------------------
// 18. Unbounded resources from tiny inputs.

TEST(BadRoad, DevZeroIsNotARegularFile) {
  TempDir dir;
  const std::string file = dir.write("zero.yaml", scenarioWithRoad("/dev/zero"));
  expectRejected(cli(dir, "run " + q(file)), {"/dev/zero", "regular file"});
}

TEST(BadRoad, FifoDoesNotBlock) {
  TempDir dir;
  const std::string fifo = dir / "road.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string file = dir.write("fifo.yaml", scenarioWithRoad(fifo));
  expectRejected(cli(dir, "run " + q(file)), {"road.fifo", "FIFO"});
}

TEST(BadRoad, HugeRoadIsRejected) {
  TempDir dir;
  for (const char* length : {"100000000", "5000000000"}) {
    SCOPED_TRACE(length);
    dir.write("long.csv", std::string("x_m,y_m\n0,0\n") + length + ",0\n");
    const std::string file = dir.write("long.yaml", scenarioWithRoad(dir / "long.csv"));
    expectRejected(cli(dir, "run " + q(file)), {"long.csv", "at most 100000"});
  }
}

TEST(BadRoad, OversizedFileAndLinesAreRejected) {
  TempDir dir;
  dir.write("wide.csv", "x_m,y_m\n0," + std::string(5'000'000, '1') + "\n");
  const std::string file = dir.write("wide.yaml", scenarioWithRoad(dir / "wide.csv"));
  expectRejected(cli(dir, "run " + q(file)), {"wide.csv", "limit"});
}

TEST(BadQps, TooManyColumnsIsRejectedWithAMessage) {
  TempDir dir;
  std::string text = "NAME big\nROWS\n N obj\nCOLUMNS\n";
  for (int j = 0; j < 20000; ++j) text += " x" + std::to_string(j) + " obj 1\n";
  text += "ENDATA\n";
  const std::string file = dir.write("big.QPS", text);
  expectRejected(cli(dir, "qp " + q(file)), {"big.QPS", "columns", "limit"});
}

TEST(BadQps, DenseSizeIsBounded) {
  TempDir dir;
  // 5000 columns and 5000 rows: 2 x 10^8 bytes per dense copy.
  std::string text = "NAME big\nROWS\n N obj\n";
  for (int i = 0; i < 5000; ++i) text += " L r" + std::to_string(i) + "\n";
  text += "COLUMNS\n";
  for (int j = 0; j < 5000; ++j)
    text += " x" + std::to_string(j) + " r" + std::to_string(j) + " 1\n";
  text += "ENDATA\n";
  const std::string file = dir.write("dense.QPS", text);
  expectRejected(cli(dir, "qp " + q(file)), {"dense.QPS", "allowed"});
}

TEST(BadQps, RepeatIsBounded) {
  TempDir dir;
  expectRejected(cli(dir, "qp " + q(kQpsDir + "HS21.QPS") + " --repeat 2147483647"),
                 {"--repeat", "100000"});
}

// ---------------------------------------------------------------------------------------------
// 19. No exit 0 on garbage.

TEST(BadQps, TruncatedFileIsNotSolved) {
  TempDir dir;
  // HS21 cut before its RHS section: without ENDATA it is another problem.
  const std::string full = readFile(kQpsDir + "HS21.QPS");
  const auto rhs = full.find("\nRHS");
  ASSERT_NE(rhs, std::string::npos);
  const std::string file = dir.write("cut.QPS", full.substr(0, rhs + 1));
  expectRejected(cli(dir, "qp " + q(file)), {"cut.QPS", "ENDATA"});
}

TEST(BadYaml, DuplicateKeyIsRejected) {
  TempDir dir;
  const std::string file = dir.write("dup.yaml", std::string(kShortScenario) + "duration_s: 30\n");
  expectRejected(cli(dir, "run " + q(file)), {"dup.yaml", "duplicate key 'duration_s'"});
}

TEST(BadYaml, DuplicateNestedKeyIsRejected) {
  TempDir dir;
  std::string text = kShortScenario;
  text.replace(text.find("  length_m: 100"), 15, "  length_m: 100\n  length_m: 200");
  const std::string file = dir.write("dup.yaml", text);
  expectRejected(cli(dir, "run " + q(file)), {"dup.yaml", "duplicate key 'length_m'"});
}

TEST(BadYaml, DuplicateVariantNameIsRejected) {
  TempDir dir;
  const std::string file = dir.write(
      "variants.yaml", std::string(kShortScenario) + "variants:\n  - {name: a}\n  - {name: a}\n");
  expectRejected(cli(dir, "run " + q(file) + " --no-plots --out " + q(dir / "out")),
                 {"variants.yaml", "variants[1].name", "unique"});
  EXPECT_FALSE(fs::exists(dir / "out/a"));
}

TEST(BadArguments, SeedOutOfRangeIsRejected) {
  TempDir dir;
  const std::string file = dir.write("short.yaml", kShortScenario);
  for (const char* seed : {"1e23", "-1", "99999999999999999999", "0x10", "1.5"}) {
    SCOPED_TRACE(seed);
    const Outcome o =
        cli(dir, "run " + q(file) + " --no-plots --out " + q(dir / "out") + " --seed " + seed);
    expectRejected(o, {"--seed", "9223372036854775807"});
    EXPECT_EQ(o.err.find("179769313486"), std::string::npos) << "DBL_MAX printed: " << o.err;
  }
}

TEST(QpFailures, RunOverTheLimitExitsThree) {
  TempDir dir;
  // The thesis' hard safe distance (controller.emergency_braking: false) to a standing point
  // vehicle 24 m ahead: infeasible at once (20 m within a 0.9 s horizon at 10 m/s); the
  // fallback's 1 m/s^2 stops short of it within the 2 s (18 m).
  const std::string file = dir.write("blocked.yaml", R"(name: blocked
plants: [bicycle]
duration_s: 2
road: {type: straight, length_m: 300}
speed: {profile: constant, speed_mps: 10}
controller: {emergency_braking: false}
vehicles:
  - {name: wall, x_m: 24, y_m: 0, speed_mps: 0, length_m: 0}
)");
  const Outcome o = cli(dir, "run " + q(file) + " --no-plots --out " + q(dir / "out"));
  EXPECT_EQ(o.code, 3) << o.err;
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("blocked/bicycle"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("--max-qp-failure-rate"), std::string::npos) << o.err;
  EXPECT_TRUE(fs::exists(dir / "out/summary.json"));  // the outputs are still written
  // The limit is an option: allowing every step to fail accepts the run.
  EXPECT_EQ(
      cli(dir, "run " + q(file) + " --no-plots --max-qp-failure-rate 1 --out " + q(dir / "out2"))
          .code,
      0);
}

TEST(Collisions, RunEndingInACollisionExitsFour) {
  TempDir dir;
  // A standing car 8 m ahead (centre): hit within the first second whatever the controller does.
  const std::string file = dir.write("wall.yaml", R"(name: wall
plants: [bicycle]
duration_s: 2
road: {type: straight, length_m: 300}
speed: {profile: constant, speed_mps: 10}
vehicles:
  - {name: wall, x_m: 8, y_m: 0, speed_mps: 0}
)");
  // Even with every QP failure allowed: a collision fails the run on its own.
  const Outcome o =
      cli(dir, "run " + q(file) + " --no-plots --max-qp-failure-rate 1 --out " + q(dir / "out"));
  EXPECT_EQ(o.code, 4) << o.err;
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("collision"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("wall/bicycle"), std::string::npos) << o.err;
  const std::string summary = readFile(dir / "out/summary.json");
  EXPECT_NE(summary.find("\"end\": \"collision\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"collisions\": 1"), std::string::npos) << summary;
}

TEST(QpFailures, ShippedScenarioExitsZero) {
  TempDir dir;
  const Outcome o =
      cli(dir, "run " + q(kScenarios + "lane_change.yaml") + " --no-plots --out " + q(dir / "out"));
  EXPECT_EQ(o.code, 0) << o.err;
}

void writeVehicle(const TempDir& dir, const std::string& name, const std::string& from,
                  const std::string& to) {
  std::string text = readFile(std::string(TRUCKMPC_SOURCE_DIR) + "/vehicles/thesis_truck.yaml");
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  dir.write(name, text);
}

TEST(BadVehicle, ImplausibleMassAndWheelbaseAreRejected) {
  TempDir dir;
  writeVehicle(dir, "light.yaml", "mass_kg: 17130", "mass_kg: 1");
  expectRejected(cli(dir, "demo --vehicle " + q(dir / "light.yaml")),
                 {"light.yaml", "chassis.mass_kg", "allowed"});
  writeVehicle(dir, "short.yaml", "lf_m: 2.4739", "lf_m: 0.005");
  std::string text = readFile(dir / "short.yaml");
  text.replace(text.find("lr_m: 3.7761"), 12, "lr_m: 0.005");
  dir.write("short.yaml", text);
  expectRejected(cli(dir, "demo --vehicle " + q(dir / "short.yaml")),
                 {"short.yaml", "wheelbase", "allowed"});
}

// ---------------------------------------------------------------------------------------------
// 20. Messages.

TEST(Messages, DirectoryInputsNameTheFile) {
  TempDir dir;
  fs::create_directories(dir / "adir");
  expectRejected(cli(dir, "run " + q(dir / "adir")), {"adir", "directory"});
  expectRejected(cli(dir, "qp " + q(dir / "adir")), {"adir", "directory"});
  expectRejected(cli(dir, "demo --vehicle " + q(dir / "adir")), {"adir", "directory"});
  const std::string file = dir.write("dirroad.yaml", scenarioWithRoad(dir / "adir"));
  expectRejected(cli(dir, "run " + q(file)), {"adir", "directory"});
}

TEST(Messages, NonStringKeyNamesTheFile) {
  TempDir dir;
  // A variant's key that is a list: merging it gave a bare "bad conversion".
  const std::string file =
      dir.write("listkey.yaml", std::string(kShortScenario) + "variants:\n  - {name: a, [k]: 1}\n");
  const Outcome o = cli(dir, "run " + q(file) + " --no-plots --out " + q(dir / "out"));
  expectRejected(o, {"listkey.yaml", "key"});
  EXPECT_EQ(o.err.find("bad conversion"), std::string::npos) << o.err;
}

TEST(Messages, SpeedSpecErrorNamesTheFileAndField) {
  TempDir dir;
  const std::string file = dir.write("curve.yaml", R"(name: c
plants: [bicycle]
duration_s: 2
road: {type: turn}
speed: {profile: curve, speed_mps: 10, curve_speed_mps: 30}
)");
  expectRejected(cli(dir, "run " + q(file)), {"curve.yaml", "speed"});
}

TEST(Messages, LongFieldIsTruncatedAndControlBytesEscaped) {
  TempDir dir;
  dir.write("ctl.csv", "x_m,y_m\n0,1" + std::string(3000, '\x01') + "\n");
  const std::string file = dir.write("ctl.yaml", scenarioWithRoad(dir / "ctl.csv"));
  const Outcome o = cli(dir, "run " + q(file));
  expectRejected(o, {"ctl.csv:2", "y_m", "\\x01"});
  EXPECT_EQ(o.err.find('\x01'), std::string::npos) << "a raw control byte in the message";
}

TEST(Messages, RoadCsvWithByteOrderMarkLoads) {
  TempDir dir;
  dir.write("bom.csv", "\xEF\xBB\xBFx_m,y_m\n0,0\n10,0\n20,1\n30,3\n");
  const std::string file = dir.write("bom.yaml", scenarioWithRoad(dir / "bom.csv"));
  const Outcome o = cli(dir, "run " + q(file) + " --no-plots --out " + q(dir / "out"));
  EXPECT_EQ(o.code, 0) << o.err;
}

TEST(Messages, UnknownCommandListsTheCommands) {
  TempDir dir;
  expectRejected(cli(dir, "frobnicate"),
                 {"unknown command 'frobnicate'; allowed: run, suite, qp, references, demo"});
  expectRejected(cli(dir, ""), {"allowed: run, suite, qp, references, demo"});
}

// ---------------------------------------------------------------------------------------------
// 21. Outputs.

TEST(Outputs, UnwritableOutIsCheckedBeforeRunning) {
  TempDir dir;
  const std::string file = dir.write("short.yaml", kShortScenario);
  dir.write("a_file", "x");
  const Outcome o = cli(dir, "run " + q(file) + " --no-plots --dump-qp " + q(dir / "qp") +
                                 " --out " + q(dir / "a_file/out"));
  expectRejected(o, {"--out", "a_file"});
  EXPECT_FALSE(fs::exists(dir / "qp/step_0000.QPS")) << "the simulation ran before the check";
}

TEST(Outputs, WriteErrorsCarryTheSystemReason) {
  TempDir dir;
  dir.write("a_file", "x");
  try {
    truckmpc::io::writeFileAtomic(dir / "a_file/out.json", "{}");
    FAIL() << "wrote below a regular file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Not a directory"), std::string::npos) << e.what();
  }
  // No temporary file is left behind on success either.
  truckmpc::io::writeFileAtomic(dir / "ok.json", "{}");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // a_file, ok.json
}

// An atomic write replaces the file (a new inode renamed over the name); writing in place would
// change what a hard link to the old file sees.
TEST(Outputs, DumpQpAndReferencesAreWrittenAtomically) {
  TempDir dir;
  const std::string file = dir.write("short.yaml", kShortScenario);
  fs::create_directories(dir / "qp");
  fs::create_directories(dir / "refs");
  dir.write("qp/step_0000.QPS", "old");
  dir.write("refs/reference_paths.csv", "old");
  fs::create_hard_link(dir / "qp/step_0000.QPS", dir / "qp_old_link");
  fs::create_hard_link(dir / "refs/reference_paths.csv", dir / "refs_old_link");
  ASSERT_EQ(cli(dir, "run " + q(file) + " --no-plots --dump-qp " + q(dir / "qp") + " --out " +
                         q(dir / "out"))
                .code,
            0);
  ASSERT_EQ(cli(dir, "references --no-plot --out " + q(dir / "refs")).code, 0);
  EXPECT_EQ(readFile(dir / "qp_old_link"), "old") << "step_0000.QPS was rewritten in place";
  EXPECT_EQ(readFile(dir / "refs_old_link"), "old") << "reference_paths.csv rewritten in place";
  EXPECT_NE(readFile(dir / "qp/step_0000.QPS"), "old");
  EXPECT_NE(readFile(dir / "refs/reference_paths.csv"), "old");
  for (const char* d : {"qp", "refs", "out"}) {
    for (const auto& e : fs::directory_iterator(dir / d)) {
      EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    }
  }
}

TEST(Outputs, IdenticalRunsGiveByteIdenticalDeterministicFiles) {
  TempDir dir;
  for (const char* out : {"a", "b"}) {
    ASSERT_EQ(
        cli(dir, "run " + q(kScenarios + "noise.yaml") +
                     " --plant bicycle --variant sigma_0.1_seed_1 --no-plots --out " + q(dir / out))
            .code,
        0);
  }
  for (const char* f : {"summary.json", "trace.csv"}) {
    const std::string a = readFile(dir / (std::string("a/") + f));
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, readFile(dir / (std::string("b/") + f))) << f << " differs between the runs";
  }
  EXPECT_TRUE(fs::exists(dir / "a/timing.json"));
  EXPECT_TRUE(fs::exists(dir / "a/timing.csv"));
  EXPECT_EQ(readFile(dir / "a/summary.json").find("solve_time"), std::string::npos);
  EXPECT_EQ(readFile(dir / "a/trace.csv").find("solve_time"), std::string::npos);
}

TEST(Outputs, ProgressLinesAreFlushedPerRun) {
  TempDir dir;
  const std::string out_file = dir / "progress.txt";
  const std::string out = dir / "out";
  // A short run, then a long one (about 10^5 control steps): its line must not wait for the end.
  const std::string scenario = dir.write("two.yaml", R"(name: two
plants: [bicycle]
duration_s: 0.5
road: {type: straight, length_m: 100000}
speed: {profile: constant, speed_mps: 10}
variants:
  - {name: short}
  - {name: long, duration_s: 3600}
)");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDERR_FILENO);
    ::execl(TRUCKMPC_CLI, TRUCKMPC_CLI, "run", scenario.c_str(), "--no-plots", "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first run's line must reach the file while later runs are still simulated.
  bool line = false, exited = false;
  for (int i = 0; i < 600 && !line && !exited; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    line = readFile(out_file).find('\n') != std::string::npos;
    exited = ::waitpid(pid, nullptr, WNOHANG) == pid;
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  EXPECT_TRUE(line && !exited) << "no progress line before the command ended (buffered)";
  EXPECT_NE(readFile(out_file).find("two/short/bicycle"), std::string::npos) << "lost on the kill";
}

// A copy of the shipped scenarios whose realistic-truck stage fails: the suite loads every
// stage's files before its first run, so it stops at once, after creating its staging folder.
std::string brokenSuiteScenarios(const TempDir& dir) {
  const std::string s = dir / "scenarios";
  fs::create_directories(s + "/vehicles");
  for (const auto& e : fs::directory_iterator(kScenarios)) {
    if (e.path().extension() == ".yaml")
      fs::copy_file(e.path(), s + "/" + e.path().filename().string());
  }
  // resolveFile prefers a file beside the scenario: the realistic truck is now broken.
  std::ofstream(s + "/vehicles/generic_4x2_rigid_truck.yaml") << "name: broken\n";
  return s;
}

TEST(Outputs, FailedSuiteLeavesNoPartialOutput) {
  TempDir dir;
  const std::string scenarios = brokenSuiteScenarios(dir);
  const Outcome o =
      cli(dir, "suite --no-plots --scenarios " + q(scenarios) + " --out " + q(dir / "results"));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("generic_4x2_rigid_truck.yaml"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir / "results")) << "a failed suite left output";
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find("results."), std::string::npos) << e.path();
  }
}

TEST(Outputs, SuiteRefusesToReplaceAFolderThatIsNotItsOutput) {
  TempDir dir;
  fs::create_directories(dir / "mine");
  dir.write("mine/notes.txt", "keep me");
  const Outcome o = cli(dir, "suite --no-plots --out " + q(dir / "mine"));
  expectRejected(o, {"mine", "results.json"});
  EXPECT_EQ(readFile(dir / "mine/notes.txt"), "keep me");
}

}  // namespace

// Issue 11 item 5: every loader error of the starts, stops and manoeuvres names the file and the
// dotted field (the start-speed error used to name "RoadSpeedSpec").
namespace starts {

std::string straightScenario(const std::string& speed, const std::string& extra) {
  return "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: straight, length_m: 300}\n"
         "speed: " +
         speed + "\n" + extra;
}

struct BadStart {
  const char* what;
  std::string yaml;
  std::vector<std::string> words;
};

TEST(Messages, StartStopAndManoeuvreErrorsNameTheFileAndDottedField) {
  const std::string road = "{profile: road, speed_limit_mps: 10}";
  const std::vector<BadStart> cases = {
      {"heading error out of range",
       straightScenario(road, "initial: {heading_error_deg: 120}"),
       {"initial.heading_error_deg", "[-90, 90]"}},
      {"negative initial speed",
       straightScenario(road, "initial: {speed_mps: -1}"),
       {"initial.speed_mps"}},
      {"start beyond the road",
       straightScenario(road, "initial: {s_m: 500}"),
       {"initial.s_m", "300"}},
      {"stop line beyond the road",
       straightScenario("{profile: road, speed_limit_mps: 10, stop_line_s_m: 500}", ""),
       {"speed.stop_line_s_m"}},
      {"stop line before the start",
       straightScenario("{profile: road, speed_limit_mps: 10, stop_line_s_m: 50}",
                        "initial: {s_m: 100}"),
       {"speed.stop_line_s_m", "initial.s_m"}},
      {"two stops",
       straightScenario(
           "{profile: road, speed_limit_mps: 10, stop_line_s_m: 100, stop_at_end: true}", ""),
       {"speed.stop_line_s_m", "stop_at_end"}},
      {"stop on a constant profile",
       straightScenario("{profile: constant, speed_mps: 10, stop_at_end: true}", ""),
       {"speed.stop_at_end", "profile: road"}},
      {"start speed above the limit",
       straightScenario("{profile: road, speed_limit_mps: 10, start_speed_mps: 20}", ""),
       {"speed.start_speed_mps", "speed_limit_mps"}},
      {"minimum speed above the limit",
       straightScenario("{profile: road, speed_limit_mps: 10, min_speed_mps: 20}", ""),
       {"speed.min_speed_mps"}},
      {"initial speed and start speed",
       straightScenario("{profile: road, speed_limit_mps: 10, start_speed_mps: 5}",
                        "initial: {speed_mps: 0}"),
       {"speed.start_speed_mps", "initial.speed_mps"}},
      {"curve profile from another speed",
       "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: turn}\n"
       "speed: {profile: curve, speed_mps: 10}\ninitial: {speed_mps: 0}\n",
       {"speed.profile", "initial.speed_mps"}},
      {"clothoids longer than the turn",
       "name: s\nplants: [four_wheel]\nduration_s: 2\n"
       "road: {type: turn, radius_m: 10, clothoid_length_m: 20}\nspeed: {profile: constant}\n",
       {"road.clothoid_length_m"}},
      {"Bezier parameter on a continuous-curvature lane change",
       "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: lane_change, c: 0.5}\nspeed: "
       "{profile: constant}\n",
       {"road.c", "shape: bezier"}},
      {"Bezier legs on a continuous-curvature turn",
       "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: turn, entry_leg_m: 30}\nspeed: "
       "{profile: constant}\n",
       {"road.entry_leg_m", "shape: bezier"}},
      {"unknown shape",
       "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: turn, shape: spline}\nspeed: "
       "{profile: constant}\n",
       {"road.shape", "continuous_curvature", "bezier"}},
      {"curve slow-down longer than the approach",
       "name: s\nplants: [four_wheel]\nduration_s: 2\nroad: {type: turn, approach_length_m: 20}\n"
       "speed: {profile: curve, speed_mps: 10, curve_speed_mps: 4}\n",
       {"speed.curve_speed_mps", "road.approach_length_m"}},
  };
  for (const BadStart& c : cases) {
    TempDir dir;
    const std::string file = dir.write("start.yaml", c.yaml);
    const Outcome o = cli(dir, "run " + q(file) + " --out " + q(dir / "out"));
    SCOPED_TRACE(c.what);
    std::vector<std::string> words = c.words;
    words.push_back("start.yaml");
    expectRejected(o, words);
    EXPECT_EQ(o.err.find("Spec"), std::string::npos) << o.err;  // no library struct names
    EXPECT_FALSE(fs::exists(dir / "out")) << "nothing half-written";
  }
}

}  // namespace starts

namespace starts {

// A road whose first point is off at 80 deg from the rest: its smoothed start curves so sharply
// that the reference's steady state at 10 m/s has v_y = -6 m/s. Before issue 11 the plant was
// started there unchecked (the issue's v_y = -14.9 m/s); now it is refused, naming the field.
// A road with a kink at its start: once refused by the initial-state check (v_y = -14.9 m/s from
// the smoothed reference), now by the lane fit before that (sim::initialStateProblem keeps its
// own unit tests): one line naming the CSV, the arc length and the curvature, nothing written.
TEST(Messages, KinkedRoadStartIsRefused) {
  TempDir dir;
  std::string csv = "x_m,y_m\n0,0\n0.3,1.7\n";
  for (int i = 1; i < 200; ++i) csv += std::to_string(0.3 + 2.0 * i) + ",1.7\n";
  dir.write("kink.csv", csv);
  const std::string file = dir.write("kink.yaml",
                                     "name: kink\nplants: [four_wheel]\nduration_s: 5\n"
                                     "road: {type: csv, file: kink.csv, noise_std_m: 0.01}\n"
                                     "speed: {profile: constant, speed_mps: 10}\n");
  const Outcome o = cli(dir, "run " + q(file) + " --out " + q(dir / "out"));
  expectRejected(o, {"kink.csv", "not drivable", "s = 0.1", "curvature", "'road'"});
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace starts
