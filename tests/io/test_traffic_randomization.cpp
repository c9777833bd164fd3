// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The `randomize` section of scenario files: read as written, and every bad field rejected with
// one message naming the file and the dotted field.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "support/temp_dir.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::io {
namespace {

using truckmpc::testing::TempDir;

const char* const kBase = R"(name: r
plants: [bicycle]
duration_s: 30
road: {type: straight, length_m: 1000}
speed: {profile: constant, speed_mps: 18}
)";

std::string withRandomize(const std::string& section) {
  return std::string(kBase) + "randomize:\n" + section;
}

// The message of loading `text`, or "" when it loads.
std::string loadError(const std::string& text) {
  TempDir dir;
  try {
    loadScenarioFile(dir.write("r.yaml", text));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Randomize, ShippedFileIsReadAsWritten) {
  const ScenarioFile f =
      loadScenarioFile(std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml");
  ASSERT_EQ(f.runs.size(), 2u);
  ASSERT_TRUE(f.runs[0].randomize.has_value());
  const TrafficRandomization& r = *f.runs[0].randomize;
  EXPECT_TRUE(r.avoidable_only);
  EXPECT_EQ(r.lead.gap_m.lo, 25.0);
  EXPECT_EQ(r.lead.gap_m.hi, 60.0);
  EXPECT_EQ(r.brake.count.hi, 2);
  EXPECT_EQ(r.brake.decel_mps2.hi, 4.5);
  EXPECT_TRUE(r.brake.resume);
  EXPECT_EQ(r.cut_in.probability, 0.3);
  EXPECT_EQ(r.cut_in.relative_speed_mps.lo, -3.0);
  EXPECT_EQ(r.cut_in.settling_s, 5.0);
  EXPECT_EQ(r.lead.length_m, 4.5);               // default: a car
  EXPECT_TRUE(f.runs[0].spec.vehicles.empty());  // drawn per run, not here
}

TEST(Randomize, FileWithoutTheSectionHasNone) {
  TempDir dir;
  EXPECT_FALSE(loadScenarioFile(dir.write("r.yaml", kBase)).runs[0].randomize.has_value());
}

TEST(Randomize, DefaultsWhenOnlyTheLeadIsGiven) {
  TempDir dir;
  const ScenarioFile f = loadScenarioFile(dir.write("r.yaml", withRandomize("  lead: {}\n")));
  const TrafficRandomization& r = *f.runs[0].randomize;
  EXPECT_EQ(r.brake.count.hi, 0);
  EXPECT_EQ(r.cut_in.probability, 0.0);
  EXPECT_EQ(r.max_attempts, 1000);
}

struct BadCase {
  const char* section;
  const char* expected;  // a part of the message
};

TEST(Randomize, BadFieldsNameTheFileAndTheDottedField) {
  const BadCase cases[] = {
      {"  lead: {gap_m: [60, 25]}\n", "field 'randomize.lead.gap_m' = [60, 25] is not allowed"},
      {"  lead: {gap_m: [25]}\n", "field 'randomize.lead.gap_m' must have at least 2 entries"},
      {"  lead: {gap_m: [1, 2, 3]}\n", "field 'randomize.lead.gap_m' must be a list of two"},
      {"  lead: {speed_mps: [5, 70]}\n",
       "field 'randomize.lead.speed_mps[1]' = 70 is out of range"},
      {"  lead: {gapp_m: [5, 7]}\n", "unknown field 'randomize.lead.gapp_m'"},
      {"  lead: {length_m: 40}\n", "field 'randomize.lead.length_m' = 40 is out of range"},
      {"  avoidable: true\n  lead: {}\n", "unknown field 'randomize.avoidable'"},
      {"  max_attempts: 0\n  lead: {}\n", "field 'randomize.max_attempts' = 0 is out of range"},
      {"  brake: {count: [0, 2]}\n", "field 'randomize.lead' is missing"},
      {"  lead: {}\n  brake: {count: [0, 1.5]}\n", "field 'randomize.brake.count' = [0, 1.5]"},
      {"  lead: {}\n  brake: {t_s: [2, 40]}\n",
       "field 'randomize.brake.t_s' = [2, 40] ends after duration_s = 30"},
      {"  lead: {}\n  brake: {decel_mps2: [0, 4]}\n",
       "field 'randomize.brake.decel_mps2[0]' = 0 is out of range"},
      {"  lead: {}\n  brake: {resume: {after_s: [1, 2], accel: 1}}\n",
       "unknown field 'randomize.brake.resume.accel'"},
      {"  lead: {}\n  cut_in: {t_s: [5, 10]}\n", "field 'randomize.cut_in.probability' is missing"},
      {"  lead: {}\n  cut_in: {probability: 1.5}\n",
       "field 'randomize.cut_in.probability' = 1.5 is out of range; allowed [0, 1]"},
      {"  lead: {}\n  cut_in: {probability: 0.5, lane_offset_m: 3.0}\n",
       "field 'randomize.cut_in.lane_offset_m' = 3 starts in our lane"},
      {"  lead: nope\n", "'randomize.lead' must be a mapping"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.section);
    const std::string m = loadError(withRandomize(c.section));
    EXPECT_NE(m.find(c.expected), std::string::npos) << m;
    EXPECT_NE(m.find("r.yaml"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Randomize, NeedsAStraightRoad) {
  const std::string text = R"(name: r
plants: [bicycle]
duration_s: 20
road: {type: turn}
speed: {profile: constant, speed_mps: 8}
randomize:
  lead: {}
)";
  const std::string m = loadError(text);
  EXPECT_NE(m.find("field 'randomize' needs road.type: straight"), std::string::npos) << m;
}

}  // namespace
}  // namespace truckmpc::io
