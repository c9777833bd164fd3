// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/io/replay.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "io/detail/replay_template.hpp"
#include "truckmpc/io/run_output.hpp"

namespace truckmpc::io {

namespace {

using Json = nlohmann::ordered_json;

// Quantisation steps of the inlined data (replay.hpp).
constexpr double kPosStepM = 0.01;
constexpr double kAngleStepRad = 1e-4;
constexpr double kLatErrStepM = 0.001;
constexpr double kSpeedStepMps = 0.01;
constexpr double kAccelStepMps2 = 0.01;
// The road's polylines: a point every this many metres, at most kRoadMaxPoints per line.
constexpr double kRoadStepM = 0.5;
constexpr double kRoadMaxPoints = 20000.0;
// The placeholder of the template that the data replaces.
constexpr const char* kPlaceholder = "/*TRUCKMPC_REPLAY_DATA*/null";

// A series as integer multiples of `step`, delta-coded: each element is the difference from the
// previous finite one (the first from 0), null where the value is not finite. The decoded
// running sums are exact integers: no error accumulates.
class DeltaSeries {
 public:
  explicit DeltaSeries(double step) : step_(step) {}
  void push(double v) {
    if (!std::isfinite(v)) {
      a_.push_back(nullptr);
      return;
    }
    const long long q = std::llround(v / step_);
    a_.push_back(q - prev_);
    prev_ = q;
  }
  Json& json() { return a_; }

 private:
  double step_;
  long long prev_ = 0;
  Json a_ = Json::array();
};

// A polyline as delta-coded [x0, y0, x1, y1, ...] in centimetres from the origin (x and y each
// their own running sum).
Json polyline(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& origin) {
  Json a = Json::array();
  long long px = 0, py = 0;
  for (const auto& p : pts) {
    const long long qx = std::llround((p.x() - origin.x()) / kPosStepM);
    const long long qy = std::llround((p.y() - origin.y()) / kPosStepM);
    a.push_back(qx - px);
    a.push_back(qy - py);
    px = qx;
    py = qy;
  }
  return a;
}

// One step's predicted path in centimetres: the first point from the truck's quantised position
// (qx0, qy0), the second from the first, then second differences (the points are nearly evenly
// spaced, so these are a few centimetres). Null when a point is not finite.
Json predictedFrame(const Eigen::Vector2d* pts, int n, const Eigen::Vector2d& origin, long long qx0,
                    long long qy0) {
  for (int i = 0; i < n; ++i)
    if (!pts[i].allFinite()) return nullptr;
  Json f = Json::array();
  long long px = qx0, py = qy0, vx = 0, vy = 0;
  for (int i = 0; i < n; ++i) {
    const long long qx = std::llround((pts[i].x() - origin.x()) / kPosStepM);
    const long long qy = std::llround((pts[i].y() - origin.y()) / kPosStepM);
    const long long dx = qx - px, dy = qy - py;
    f.push_back(i < 2 ? dx : dx - vx);
    f.push_back(i < 2 ? dy : dy - vy);
    vx = dx;
    vy = dy;
    px = qx;
    py = qy;
  }
  return f;
}

// The path shifted by `offset` to its left at every sample.
std::vector<Eigen::Vector2d> offsetLine(const std::vector<reference::PathPoint>& pts,
                                        double offset) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) {
    out.emplace_back(p.x_m - offset * std::sin(p.heading_rad),
                     p.y_m + offset * std::cos(p.heading_rad));
  }
  return out;
}

// The road: the reference path (dashed centre), the lane edges of the map (OpenDRIVE) or of the
// lane width around it; a lane change's two lanes are straight, either side of its start and end
// lines; with other vehicles, the neighbouring lane on each side too.
Json roadJson(const ScenarioRun& run, const Eigen::Vector2d& origin) {
  const reference::Path& path = run.path;
  const double step = std::max(kRoadStepM, path.length() / kRoadMaxPoints);
  const std::vector<reference::PathPoint> pts = path.sample(step);
  Json lines = Json::array();
  auto add = [&](const char* kind, const std::vector<Eigen::Vector2d>& xy) {
    lines.push_back({{"kind", kind}, {"xy", polyline(xy, origin)}});
  };
  const double w = run.lane_width_m;
  std::vector<Eigen::Vector2d> centre = offsetLine(pts, 0.0);
  add("reference", centre);
  if (!run.lane_left_xy.empty()) {
    add("edge", run.lane_left_xy);
    add("edge", run.lane_right_xy);
  } else if (run.road_type == "lane_change" && !run.control_points.empty()) {
    // The path starts on y = y0 and ends on y = y_end (thesis figure 4.2): both lanes, straight.
    const double x0 = pts.front().x_m, x1 = pts.back().x_m;
    const double y0 = pts.front().y_m, y1 = pts.back().y_m;
    const double lo = std::min(y0, y1) - 0.5 * w, hi = std::max(y0, y1) + 0.5 * w;
    add("edge", {{x0, lo}, {x1, lo}});
    add("edge", {{x0, hi}, {x1, hi}});
    add("lane", {{x0, 0.5 * (y0 + y1)}, {x1, 0.5 * (y0 + y1)}});
  } else {
    add("edge", offsetLine(pts, 0.5 * w));
    add("edge", offsetLine(pts, -0.5 * w));
    if (!run.spec.vehicles.empty()) {
      add("edge", offsetLine(pts, 1.5 * w));
      add("edge", offsetLine(pts, -1.5 * w));
    }
  }
  return {{"lane_width_m", w}, {"mapped_lanes", !run.lane_left_xy.empty()}, {"lines", lines}};
}

}  // namespace

const std::string& replayTemplate() {
  static const std::string text(detail::kReplayTemplate);
  return text;
}

std::string replayJson(const ScenarioRun& run, const sim::RunResult& r) {
  const auto& trace = r.trace;
  const int steps = static_cast<int>(trace.size());
  const int H1 = r.spec.controller.horizon + 1;
  const int decimation = std::max(1, (steps + kReplayMaxFrames - 1) / kReplayMaxFrames);
  const Eigen::Vector2d origin =
      steps > 0 ? Eigen::Vector2d(trace[0].z[kX], trace[0].z[kY]) : Eigen::Vector2d::Zero();
  const auto& ch = run.vehicle.chassis;
  const bool has_pred = r.predicted_xy.size() == static_cast<std::size_t>(steps) * H1;
  const std::size_t nveh = r.spec.vehicles.size();
  const bool has_veh = nveh > 0 && r.vehicle_poses.size() == static_cast<std::size_t>(steps) * nveh;

  DeltaSeries x(kPosStepM), y(kPosStepM), psi(kAngleStepRad), lat(kLatErrStepM), vx(kSpeedStepMps),
      ay(kAccelStepMps2), steer(kAngleStepRad);
  Json pred = Json::array();
  std::vector<DeltaSeries> veh_x(nveh, DeltaSeries(kPosStepM)), veh_y(nveh, DeltaSeries(kPosStepM)),
      veh_psi(nveh, DeltaSeries(kAngleStepRad));
  for (int k = 0; k < steps; k += decimation) {
    const sim::TraceRow& row = trace[k];
    x.push(row.z[kX] - origin.x());
    y.push(row.z[kY] - origin.y());
    psi.push(row.z[kPsi]);
    lat.push(row.lateral_error_m);
    vx.push(row.z[kVx]);
    ay.push(row.lateral_accel_mps2);
    steer.push(row.u[kSteer]);
    if (has_pred) {
      pred.push_back(predictedFrame(&r.predicted_xy[static_cast<std::size_t>(k) * H1], H1, origin,
                                    std::llround((row.z[kX] - origin.x()) / kPosStepM),
                                    std::llround((row.z[kY] - origin.y()) / kPosStepM)));
    }
    for (std::size_t v = 0; has_veh && v < nveh; ++v) {
      const sim::VehiclePose& p = r.vehicle_poses[static_cast<std::size_t>(k) * nveh + v];
      veh_x[v].push(p.x_m - origin.x());
      veh_y[v].push(p.y_m - origin.y());
      veh_psi[v].push(p.heading_rad);
    }
  }
  Json vehicles = Json::array();
  for (std::size_t v = 0; has_veh && v < nveh; ++v) {
    const sim::ScriptedVehicle& sv = r.spec.vehicles[v];
    vehicles.push_back({{"name", sv.name},
                        {"length_m", sv.length_m},
                        {"width_m", sv.width_m},
                        {"x", veh_x[v].json()},
                        {"y", veh_y[v].json()},
                        {"psi", veh_psi[v].json()}});
  }
  Json j;
  j["format"] = "truckmpc-replay";
  j["version"] = 1;
  j["run"] = r.spec.name;
  j["scenario"] = run.scenario;
  j["variant"] = run.variant;
  j["plant"] = sim::toString(r.spec.plant);
  j["vehicle"] = run.vehicle.name;
  j["end"] = sim::toString(r.end);
  j["dt_s"] = r.spec.controller.dt_s;
  j["decimation"] = decimation;
  j["horizon"] = r.spec.controller.horizon;
  j["origin_m"] = {origin.x(), origin.y()};
  j["units"] = {{"position", kPosStepM},
                {"angle", kAngleStepRad},
                {"lateral_error", kLatErrStepM},
                {"speed", kSpeedStepMps},
                {"accel", kAccelStepMps2}};
  j["truck"] = {
      {"front_m", ch.frontBumperM()}, {"rear_m", ch.rearBumperM()}, {"width_m", ch.width_m}};
  j["limits"] = {{"steer_max_rad", r.spec.controller.steer_max_rad},
                 {"lateral_accel_max_mps2", r.spec.controller.lateral_accel_max_mps2}};
  j["road"] = roadJson(run, origin);
  j["frames"] = (steps + decimation - 1) / decimation;  // frame i at t = i dt_s decimation
  j["x"] = x.json();
  j["y"] = y.json();
  j["psi"] = psi.json();
  j["lateral_error"] = lat.json();
  j["vx"] = vx.json();
  j["a_y"] = ay.json();
  j["steer"] = steer.json();
  j["pred"] = has_pred ? pred : Json(nullptr);
  j["vehicles"] = vehicles;
  return j.dump();
}

std::string replayHtml(const ScenarioRun& run, const sim::RunResult& result) {
  std::string data = replayJson(run, result);
  // Inside a <script> element: "</" would end it (a name holding "</script>").
  for (std::size_t p = data.find("</"); p != std::string::npos; p = data.find("</", p + 3)) {
    data.replace(p, 2, "<\\/");
  }
  const std::string& page = replayTemplate();
  const std::size_t at = page.find(kPlaceholder);
  if (at == std::string::npos) {
    throw std::logic_error("replay template: no data placeholder " + std::string(kPlaceholder));
  }
  return page.substr(0, at) + data + page.substr(at + std::string(kPlaceholder).size());
}

void writeReplay(const std::string& dir, const ScenarioRun& run, const sim::RunResult& result) {
  std::filesystem::create_directories(dir);
  writeFileAtomic(dir + "/replay.html", replayHtml(run, result));
}

}  // namespace truckmpc::io
