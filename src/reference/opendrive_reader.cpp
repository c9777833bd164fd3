// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Reading .xodr files into an OpenDriveNetwork: every attribute typed and checked, every error one
// line naming the file, the element path and what is allowed.
#include <pugixml.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "common/detail/file_io.hpp"
#include "detail/opendrive_geometry.hpp"
#include "truckmpc/reference/opendrive.hpp"

namespace truckmpc::reference {

namespace {

using truckmpc::detail::quoteForMessage;

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::invalid_argument(file_ + ": " + where + ": " + what);
  }

  // A required finite number.
  double number(const pugi::xml_node& n, const char* name, const std::string& where) const {
    const pugi::xml_attribute a = n.attribute(name);
    const std::string at = where + ".@" + name;
    if (!a) fail(at, "missing; allowed: a finite number");
    return parse(a.value(), at);
  }
  double number(const pugi::xml_node& n, const char* name, const std::string& where,
                double fallback) const {
    return n.attribute(name) ? number(n, name, where) : fallback;
  }
  // A required integer (lane ids).
  int integer(const pugi::xml_node& n, const char* name, const std::string& where) const {
    const std::string at = where + ".@" + name;
    const double v = number(n, name, where);
    if (v != std::floor(v) || std::abs(v) > 1e6) {
      fail(at, "= '" + quoteForMessage(n.attribute(name).value()) +
                   "' is not allowed; allowed: an integer in [-1000000, 1000000]");
    }
    return static_cast<int>(v);
  }
  std::string text(const pugi::xml_node& n, const char* name, const std::string& where) const {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a || a.value()[0] == '\0')
      fail(where + ".@" + name, "missing; allowed: a non-empty string");
    return a.value();
  }
  std::string optText(const pugi::xml_node& n, const char* name,
                      const std::string& fallback) const {
    const pugi::xml_attribute a = n.attribute(name);
    return a ? std::string(a.value()) : fallback;
  }
  // contactPoint: start or end.
  bool contactStart(const pugi::xml_node& n, const std::string& where) const {
    const std::string v = text(n, "contactPoint", where);
    if (v != "start" && v != "end") {
      fail(where + ".@contactPoint",
           "= '" + quoteForMessage(v) + "' is not allowed; allowed: start, end");
    }
    return v == "start";
  }

  OdrCubic cubic(const pugi::xml_node& n, const char* s_name, const std::string& where) const {
    OdrCubic c;
    c.s_m = number(n, s_name, where);
    c.a = number(n, "a", where);
    c.b = number(n, "b", where);
    c.c = number(n, "c", where);
    c.d = number(n, "d", where);
    return c;
  }

  const std::string& file() const { return file_; }

 private:
  double parse(const char* value, const std::string& at) const {
    const char* begin = value;
    while (*begin == ' ' || *begin == '\t' || *begin == '\n' || *begin == '\r') ++begin;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    if (end == begin) {
      fail(at, "= '" + quoteForMessage(value) + "' is not a number; allowed: a finite number");
    }
    while (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r') ++end;
    if (*end != '\0') {
      fail(at, "= '" + quoteForMessage(value) + "' is not a number; allowed: a finite number");
    }
    if (!std::isfinite(v) || errno == ERANGE) {
      fail(at, "= '" + quoteForMessage(value) + "' is not finite; allowed: a finite number");
    }
    return v;
  }
  std::string file_;
};

OdrLink readRoadLink(const Reader& r, const pugi::xml_node& n, const std::string& where) {
  OdrLink link;
  if (!n) return link;
  const std::string type = r.text(n, "elementType", where);
  if (type == "road") {
    link.element = OdrLink::Element::kRoad;
    link.contact_start = r.contactStart(n, where);
  } else if (type == "junction") {
    link.element = OdrLink::Element::kJunction;
  } else {
    r.fail(where + ".@elementType",
           "= '" + quoteForMessage(type) + "' is not allowed; allowed: road, junction");
  }
  link.element_id = r.text(n, "elementId", where);
  return link;
}

void readGeometry(const Reader& r, const pugi::xml_node& g, const std::string& where,
                  OdrGeometry& out) {
  out.s_m = r.number(g, "s", where);
  out.x_m = r.number(g, "x", where);
  out.y_m = r.number(g, "y", where);
  out.hdg_rad = r.number(g, "hdg", where);
  out.length_m = r.number(g, "length", where);
  if (out.length_m < 0.0) r.fail(where + ".@length", "is negative; allowed: >= 0");
  pugi::xml_node shape;
  for (pugi::xml_node c : g.children()) {
    if (c.type() != pugi::node_element) continue;
    if (shape) {
      r.fail(where, "holds two shapes <" + std::string(shape.name()) + "> and <" + c.name() +
                        ">; allowed: exactly one of line, arc, spiral, poly3, paramPoly3");
    }
    shape = c;
  }
  if (!shape) r.fail(where, "holds no shape; allowed: one of line, arc, spiral, poly3, paramPoly3");
  const std::string kind = shape.name();
  const std::string at = where + "." + kind;
  if (kind == "line") {
    out.kind = OdrGeometryKind::kLine;
  } else if (kind == "arc") {
    out.kind = OdrGeometryKind::kArc;
    out.curvature_1pm = r.number(shape, "curvature", at);
  } else if (kind == "spiral") {
    out.kind = OdrGeometryKind::kSpiral;
    out.curv_start_1pm = r.number(shape, "curvStart", at);
    out.curv_end_1pm = r.number(shape, "curvEnd", at);
  } else if (kind == "poly3") {
    out.kind = OdrGeometryKind::kPoly3;
    out.a = r.number(shape, "a", at);
    out.b = r.number(shape, "b", at);
    out.c = r.number(shape, "c", at);
    out.d = r.number(shape, "d", at);
  } else if (kind == "paramPoly3") {
    out.kind = OdrGeometryKind::kParamPoly3;
    out.au = r.number(shape, "aU", at);
    out.bu = r.number(shape, "bU", at);
    out.cu = r.number(shape, "cU", at);
    out.du = r.number(shape, "dU", at);
    out.av = r.number(shape, "aV", at);
    out.bv = r.number(shape, "bV", at);
    out.cv = r.number(shape, "cV", at);
    out.dv = r.number(shape, "dV", at);
    const std::string range = r.optText(shape, "pRange", std::string("normalized"));
    if (range != "arcLength" && range != "normalized") {
      r.fail(at + ".@pRange",
             "= '" + quoteForMessage(range) + "' is not allowed; allowed: arcLength, normalized");
    }
    out.normalized = range == "normalized";
  } else {
    r.fail(where + "." + quoteForMessage(kind),
           "unknown geometry; allowed: line, arc, spiral, poly3, paramPoly3");
  }
  if (!detail::prepareGeometry(out)) {
    r.fail(at, "the curve has no usable arc length (zero or not finite) over its parameter range");
  }
}

void readPlanView(const Reader& r, const pugi::xml_node& road, const std::string& where,
                  OdrRoad& out) {
  const pugi::xml_node pv = road.child("planView");
  if (!pv) r.fail(where + ".planView", "missing; allowed: a planView with geometry records");
  int k = 0;
  for (pugi::xml_node g : pv.children("geometry")) {
    const std::string at = where + ".planView.geometry[" + std::to_string(k++) + "]";
    OdrGeometry geo;
    readGeometry(r, g, at, geo);
    if (!out.plan_view.empty() && geo.s_m < out.plan_view.back().s_m) {
      r.fail(at + ".@s", "= " + std::to_string(geo.s_m) +
                             " is below the previous record's s; allowed: ascending s");
    }
    out.plan_view.push_back(std::move(geo));
  }
  if (out.plan_view.empty()) r.fail(where + ".planView", "has no geometry record; allowed: >= 1");
}

OdrLane readLane(const Reader& r, const pugi::xml_node& n, const std::string& where) {
  OdrLane lane;
  lane.id = r.integer(n, "id", where);
  lane.type = r.optText(n, "type", std::string("none"));
  int k = 0;
  for (pugi::xml_node w : n.children("width")) {
    const std::string at = where + ".width[" + std::to_string(k++) + "]";
    OdrCubic c = r.cubic(w, "sOffset", at);
    if (c.s_m < 0.0) r.fail(at + ".@sOffset", "is negative; allowed: >= 0");
    if (!lane.width.empty() && c.s_m < lane.width.back().s_m) {
      r.fail(at + ".@sOffset", "is below the previous record's; allowed: ascending sOffset");
    }
    lane.width.push_back(c);
  }
  if (lane.width.empty() && n.child("border")) {
    r.fail(where + ".border", "lane border records are not supported; allowed: width records");
  }
  if (const pugi::xml_node link = n.child("link")) {
    if (const pugi::xml_node p = link.child("predecessor")) {
      lane.predecessor = r.integer(p, "id", where + ".link.predecessor");
    }
    if (const pugi::xml_node s = link.child("successor")) {
      lane.successor = r.integer(s, "id", where + ".link.successor");
    }
  }
  return lane;
}

void readLanes(const Reader& r, const pugi::xml_node& road, const std::string& where,
               OdrRoad& out) {
  const pugi::xml_node lanes = road.child("lanes");
  if (!lanes) r.fail(where + ".lanes", "missing; allowed: lanes with at least one laneSection");
  int k = 0;
  for (pugi::xml_node lo : lanes.children("laneOffset")) {
    const std::string at = where + ".lanes.laneOffset[" + std::to_string(k++) + "]";
    OdrCubic c = r.cubic(lo, "s", at);
    if (!out.lane_offset.empty() && c.s_m < out.lane_offset.back().s_m) {
      r.fail(at + ".@s", "is below the previous record's; allowed: ascending s");
    }
    out.lane_offset.push_back(c);
  }
  k = 0;
  for (pugi::xml_node ls : lanes.children("laneSection")) {
    const std::string at = where + ".lanes.laneSection[" + std::to_string(k++) + "]";
    OdrLaneSection sec;
    sec.s_m = r.number(ls, "s", at);
    if (!out.sections.empty() && sec.s_m < out.sections.back().s_m) {
      r.fail(at + ".@s", "is below the previous section's; allowed: ascending s");
    }
    std::set<int> ids;
    for (const char* side : {"left", "right"}) {
      int j = 0;
      for (pugi::xml_node ln : ls.child(side).children("lane")) {
        const std::string lat = at + "." + side + ".lane[" + std::to_string(j++) + "]";
        OdrLane lane = readLane(r, ln, lat);
        const bool left = side[0] == 'l';
        if (left ? lane.id <= 0 : lane.id >= 0) {
          r.fail(lat + ".@id", "= " + std::to_string(lane.id) + " is not allowed; allowed: " +
                                   (left ? "> 0 in <left>" : "< 0 in <right>"));
        }
        if (!ids.insert(lane.id).second) {
          r.fail(lat + ".@id", "= " + std::to_string(lane.id) + " repeats; allowed: unique ids");
        }
        (left ? sec.left : sec.right).push_back(std::move(lane));
      }
    }
    out.sections.push_back(std::move(sec));
  }
  if (out.sections.empty()) r.fail(where + ".lanes", "has no laneSection; allowed: >= 1");
}

OdrRoad readRoad(const Reader& r, const pugi::xml_node& n, int index) {
  OdrRoad road;
  const pugi::xml_attribute id = n.attribute("id");
  const std::string where = id && id.value()[0] != '\0'
                                ? "road[id=" + quoteForMessage(id.value(), 40) + "]"
                                : "road[" + std::to_string(index) + "]";
  road.id = r.text(n, "id", where);
  road.name = r.optText(n, "name", std::string());
  road.length_m = r.number(n, "length", where);
  if (!(road.length_m > 0.0 && road.length_m <= 1e6)) {
    r.fail(where + ".@length", "= " + std::to_string(road.length_m) + "; allowed: (0, 1e6] m");
  }
  road.junction = r.optText(n, "junction", std::string("-1"));
  const std::string rule = r.optText(n, "rule", std::string("RHT"));
  if (rule != "RHT" && rule != "LHT") {
    r.fail(where + ".@rule", "= '" + quoteForMessage(rule) + "' is not allowed; allowed: RHT, LHT");
  }
  road.left_hand_traffic = rule == "LHT";
  if (const pugi::xml_node link = n.child("link")) {
    road.predecessor = readRoadLink(r, link.child("predecessor"), where + ".link.predecessor");
    road.successor = readRoadLink(r, link.child("successor"), where + ".link.successor");
  }
  readPlanView(r, n, where, road);
  readLanes(r, n, where, road);
  return road;
}

OdrJunction readJunction(const Reader& r, const pugi::xml_node& n, int index) {
  OdrJunction j;
  const std::string where = "junction[" + std::to_string(index) + "]";
  j.id = r.text(n, "id", where);
  j.type = r.optText(n, "type", std::string("default"));
  int k = 0;
  for (pugi::xml_node c : n.children("connection")) {
    const std::string at = where + ".connection[" + std::to_string(k++) + "]";
    OdrJunction::Connection conn;
    conn.id = r.optText(c, "id", std::string());
    conn.incoming_road = r.text(c, "incomingRoad", at);
    if (c.attribute("connectingRoad")) {
      conn.connecting_road = r.text(c, "connectingRoad", at);
    } else if (c.attribute("linkedRoad")) {
      conn.connecting_road = r.text(c, "linkedRoad", at);
    } else {
      r.fail(at + ".@connectingRoad", "missing; allowed: connectingRoad or linkedRoad");
    }
    conn.contact_start = r.contactStart(c, at);
    int m = 0;
    for (pugi::xml_node ll : c.children("laneLink")) {
      const std::string lat = at + ".laneLink[" + std::to_string(m++) + "]";
      conn.lane_links.emplace_back(r.integer(ll, "from", lat), r.integer(ll, "to", lat));
    }
    j.connections.push_back(std::move(conn));
  }
  return j;
}

}  // namespace

OpenDriveNetwork parseOpenDrive(const std::string& xml, const std::string& file) {
  const Reader r(file);
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(xml.data(), xml.size(), pugi::parse_default);
  if (!res) {
    // The line of the error, for a one-line message.
    long line = 1;
    for (std::ptrdiff_t i = 0; i < res.offset && i < static_cast<std::ptrdiff_t>(xml.size()); ++i) {
      line += xml[i] == '\n';
    }
    throw std::invalid_argument(file + ":" + std::to_string(line) +
                                ": XML error: " + res.description());
  }
  const pugi::xml_node root = doc.child("OpenDRIVE");
  if (!root) r.fail("OpenDRIVE", "missing root element; allowed: an <OpenDRIVE> document");
  OpenDriveNetwork net;
  net.file = file;
  if (const pugi::xml_node h = root.child("header")) {
    net.rev_major = h.attribute("revMajor") ? r.integer(h, "revMajor", "header") : 1;
    net.rev_minor = h.attribute("revMinor") ? r.integer(h, "revMinor", "header") : 4;
    net.name = r.optText(h, "name", std::string());
    if (net.rev_major != 1) {
      r.fail("header.@revMajor",
             "= " + std::to_string(net.rev_major) + " is not allowed; allowed: 1 (OpenDRIVE 1.x)");
    }
  }
  std::set<std::string> ids;
  int k = 0;
  for (pugi::xml_node n : root.children("road")) {
    OdrRoad road = readRoad(r, n, k++);
    if (!ids.insert(road.id).second) {
      r.fail("road[id=" + quoteForMessage(road.id, 40) + "]", "repeats an earlier road's id");
    }
    net.roads.push_back(std::move(road));
  }
  if (net.roads.empty()) r.fail("OpenDRIVE", "has no road; allowed: >= 1");
  k = 0;
  for (pugi::xml_node n : root.children("junction"))
    net.junctions.push_back(readJunction(r, n, k++));
  return net;
}

OpenDriveNetwork readOpenDrive(const std::string& file) {
  constexpr truckmpc::detail::TextFileLimits kLimits{kMaxOpenDriveFileBytes, 0};
  return parseOpenDrive(truckmpc::detail::readTextFile(file, "OpenDRIVE file", kLimits), file);
}

}  // namespace truckmpc::reference
