// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The OpenDRIVE reader against closed forms: line, arc, clothoid (Fresnel integrals checked
// against quadrature written here and tabulated values), poly3, paramPoly3, lane widths and
// offsets by hand, a route's continuity across road links, and one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "reference/detail/fresnel.hpp"
#include "reference/detail/opendrive_geometry.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/opendrive.hpp"

namespace truckmpc::reference {
namespace {

// int_0^x cos / sin (pi t^2 / 2) dt by composite Simpson with Richardson extrapolation on 2^k
// panels: independent of the library's series and continued fraction.
double quadFresnel(double x, bool sine) {
  auto f = [&](double t) {
    return sine ? std::sin(0.5 * kPi * t * t) : std::cos(0.5 * kPi * t * t);
  };
  auto simpson = [&](int n) {
    const double h = x / n;
    double sum = f(0.0) + f(x);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(i * h);
    return sum * h / 3.0;
  };
  const int n = 4096 * static_cast<int>(std::ceil(std::max(1.0, x * x)));
  const double s1 = simpson(n), s2 = simpson(2 * n);
  return s2 + (s2 - s1) / 15.0;
}

TEST(Fresnel, TabulatedValuesAtOne) {
  const detail::Fresnel f = detail::fresnel(1.0);
  EXPECT_NEAR(f.c, 0.7798934003768228, 1e-15);
  EXPECT_NEAR(f.s, 0.4382591473903548, 1e-15);
}

TEST(Fresnel, MatchesQuadratureOnBothBranchesAndIsOdd) {
  for (double x : {0.01, 0.3, 0.9, 1.2, 1.4999, 1.5, 1.7, 2.5, 4.0, 7.3, 12.0}) {
    const detail::Fresnel f = detail::fresnel(x);
    EXPECT_NEAR(f.c, quadFresnel(x, false), 1e-12) << x;
    EXPECT_NEAR(f.s, quadFresnel(x, true), 1e-12) << x;
    const detail::Fresnel g = detail::fresnel(-x);
    EXPECT_EQ(g.c, -f.c);
    EXPECT_EQ(g.s, -f.s);
  }
  // The limits C, S -> 1/2 with the asymptotic tail 1 / (pi x) (A&S 7.3.9-10).
  const detail::Fresnel big = detail::fresnel(1000.0);
  EXPECT_NEAR(big.c, 0.5, 1.0 / (kPi * 1000.0) + 1e-12);
  EXPECT_NEAR(big.s, 0.5, 1.0 / (kPi * 1000.0) + 1e-12);
}

OdrGeometry geometry(OdrGeometryKind k, double length) {
  OdrGeometry g;
  g.x_m = 10.0;
  g.y_m = -5.0;
  g.hdg_rad = 0.4;
  g.length_m = length;
  g.kind = k;
  return g;
}

// A file with one road holding the given planView records and lanes.
std::string roadXml(const std::string& id, double length, const std::string& geometry,
                    const std::string& lanes, const std::string& link = "",
                    const std::string& extra = "") {
  return "<road id=\"" + id + "\" length=\"" + std::to_string(length) + "\" junction=\"-1\"" +
         extra + "><link>" + link + "</link><planView>" + geometry + "</planView><lanes>" + lanes +
         "</lanes></road>";
}
std::string fileXml(const std::string& roads, const std::string& junctions = "") {
  return "<?xml version=\"1.0\"?><OpenDRIVE><header revMajor=\"1\" revMinor=\"6\"/>" + roads +
         junctions + "</OpenDRIVE>";
}
const std::string kTwoLanes =
    "<laneSection s=\"0\"><left><lane id=\"1\" type=\"driving\"><width sOffset=\"0\" a=\"3\" "
    "b=\"0\" c=\"0\" d=\"0\"/></lane></left><center><lane id=\"0\" type=\"none\"/></center>"
    "<right><lane id=\"-1\" type=\"driving\"><width sOffset=\"0\" a=\"3.5\" b=\"0\" c=\"0\" "
    "d=\"0\"/></lane></right></laneSection>";

TEST(OpenDriveGeometry, LineEndPointAndHeading) {
  const OdrGeometry g = geometry(OdrGeometryKind::kLine, 50.0);
  const OdrPose p = evaluateGeometry(g, 50.0);
  EXPECT_NEAR(p.x_m, 10.0 + 50.0 * std::cos(0.4), 1e-12);
  EXPECT_NEAR(p.y_m, -5.0 + 50.0 * std::sin(0.4), 1e-12);
  EXPECT_DOUBLE_EQ(p.heading_rad, 0.4);
  EXPECT_EQ(p.curvature_1pm, 0.0);
}

TEST(OpenDriveGeometry, ArcEndPointOnTheCircleAndHeading) {
  for (double k : {0.02, -0.05, 1e-10}) {
    OdrGeometry g = geometry(OdrGeometryKind::kArc, 80.0);
    g.curvature_1pm = k;
    for (double s : {0.0, 13.0, 80.0}) {
      const OdrPose p = evaluateGeometry(g, s);
      EXPECT_NEAR(p.heading_rad, 0.4 + s * k, 1e-14);
      // The centre of the circle is 1/k to the left of the start.
      const double cx = 10.0 - std::sin(0.4) / k, cy = -5.0 + std::cos(0.4) / k;
      const double ex = cx + std::sin(0.4 + s * k) / k, ey = cy - std::cos(0.4 + s * k) / k;
      const double tol = std::abs(k) > 1e-6 ? 1e-10 : 1e-5;  // the circle form cancels at 1e-10
      EXPECT_NEAR(p.x_m, ex, tol) << k << " " << s;
      EXPECT_NEAR(p.y_m, ey, tol) << k << " " << s;
      EXPECT_NEAR(std::hypot(p.x_m - cx, p.y_m - cy), 1.0 / std::abs(k),
                  std::abs(k) > 1e-6 ? 1e-9 : 1e2);
    }
  }
}

// The end of a clothoid from curvature k0 to k1 over L, by the test's own quadrature of
// (cos, sin)(hdg + k0 u + c u^2 / 2).
void clothoidByQuadrature(double hdg, double k0, double k1, double L, double& x, double& y) {
  const double c = (k1 - k0) / L;
  const int n = 200000;
  const double h = L / n;
  x = y = 0.0;
  auto th = [&](double u) { return hdg + k0 * u + 0.5 * c * u * u; };
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    x += w * std::cos(th(i * h));
    y += w * std::sin(th(i * h));
  }
  x *= h / 3.0;
  y *= h / 3.0;
}

TEST(OpenDriveGeometry, ClothoidFromZeroCurvatureEndsAtTheFresnelPoint) {
  // kappa = c l from 0: x = sqrt(pi/c) C(L sqrt(c/pi)), y = sqrt(pi/c) S(.) for hdg 0.
  const double L = 50.0, k1 = 0.007, c = k1 / L;
  OdrGeometry g = geometry(OdrGeometryKind::kSpiral, L);
  g.x_m = g.y_m = g.hdg_rad = 0.0;
  g.curv_start_1pm = 0.0;
  g.curv_end_1pm = k1;
  const OdrPose p = evaluateGeometry(g, L);
  const double a = std::sqrt(kPi / c), tau = L / a;
  EXPECT_NEAR(p.x_m, a * quadFresnel(tau, false), 1e-9);
  EXPECT_NEAR(p.y_m, a * quadFresnel(tau, true), 1e-9);
  EXPECT_NEAR(p.heading_rad, 0.5 * k1 * L, 1e-15);
  EXPECT_NEAR(p.curvature_1pm, k1, 1e-15);
  // mpmath's quad at 30 digits: x = 49.8470919509411939..., y = 2.91029267208804627...
  EXPECT_NEAR(p.x_m, 49.8470919509411940, 1e-11);
  EXPECT_NEAR(p.y_m, 2.91029267208804628, 1e-11);
  // curves.xodr's first spiral ends where its next record (an arc) starts, to the 3.8e-6 m the
  // file's authoring tool achieved (its point is (99.847088389870, 2.910293999255)).
  OdrGeometry f = g;
  f.x_m = 50.0;
  f.hdg_rad = 1.2414513861358500e-12;
  const OdrPose e = evaluateGeometry(f, L);
  EXPECT_NEAR(e.x_m, 9.9847088389870123e+01, 1e-5);
  EXPECT_NEAR(e.y_m, 2.9102939992549182e+00, 1e-5);
  EXPECT_NEAR(e.heading_rad, 1.7500000000124150e-01, 1e-12);
}

TEST(OpenDriveGeometry, ClothoidFromNonZeroCurvatureBothSignsAndTinyRates) {
  struct Case {
    double k0, k1, L;
  };
  for (const Case& cs : {Case{0.007, 0.0, 32.9}, Case{-0.01, 0.02, 120.0}, Case{0.05, -0.03, 60.0},
                         Case{0.01, 0.0100001, 100.0}, Case{-0.2, -0.1, 10.0}}) {
    OdrGeometry g = geometry(OdrGeometryKind::kSpiral, cs.L);
    g.curv_start_1pm = cs.k0;
    g.curv_end_1pm = cs.k1;
    double x = 0.0, y = 0.0;
    clothoidByQuadrature(g.hdg_rad, cs.k0, cs.k1, cs.L, x, y);
    const OdrPose p = evaluateGeometry(g, cs.L);
    EXPECT_NEAR(p.x_m, g.x_m + x, 1e-9) << cs.k0 << " " << cs.k1;
    EXPECT_NEAR(p.y_m, g.y_m + y, 1e-9) << cs.k0 << " " << cs.k1;
    EXPECT_NEAR(p.heading_rad, g.hdg_rad + 0.5 * (cs.k0 + cs.k1) * cs.L, 1e-13);
    EXPECT_NEAR(p.curvature_1pm, cs.k1, 1e-15);
  }
}

TEST(OpenDriveGeometry, ParamPoly3ArcLengthAndNormalizedGiveTheSameCurve) {
  // A straight line written as paramPoly3: u = 3/5 p, v = 4/5 p over [0, 25] (arcLength), and
  // u = 15 p, v = 20 p over [0, 1] (normalized): both run 25 m along atan2(4, 3) from the local
  // origin, at unit arc-length speed.
  OdrGeometry a = geometry(OdrGeometryKind::kParamPoly3, 25.0);
  a.bu = 0.6, a.bv = 0.8, a.normalized = false;
  OdrGeometry n = geometry(OdrGeometryKind::kParamPoly3, 25.0);
  n.bu = 15.0, n.bv = 20.0, n.normalized = true;
  ASSERT_TRUE(detail::prepareGeometry(a));
  ASSERT_TRUE(detail::prepareGeometry(n));
  for (double s : {0.0, 7.5, 25.0}) {
    const double h = 0.4 + std::atan2(4.0, 3.0);
    for (const OdrGeometry* g : {&a, &n}) {
      const OdrPose p = evaluateGeometry(*g, s);
      EXPECT_NEAR(p.x_m, 10.0 + s * std::cos(h), 1e-12);
      EXPECT_NEAR(p.y_m, -5.0 + s * std::sin(h), 1e-12);
      EXPECT_NEAR(p.heading_rad, h, 1e-14);
    }
  }
  // A record built by hand (no arc-length table) is evaluated the same.
  OdrGeometry raw = n;
  raw.arc_table_m.clear();
  EXPECT_NEAR(evaluateGeometry(raw, 7.5).x_m, evaluateGeometry(n, 7.5).x_m, 1e-14);
  // A parabola u = p, v = p^2 / 2 (normalized over p in [0, 1]): arc length
  // (sqrt(2) + asinh(1)) / 2; at its end the heading is 0.4 + pi/4 and kappa = 1 / 2^(3/2).
  OdrGeometry q = geometry(OdrGeometryKind::kParamPoly3, 0.5 * (std::sqrt(2.0) + std::asinh(1.0)));
  q.bu = 1.0, q.cv = 0.5, q.normalized = true;
  ASSERT_TRUE(detail::prepareGeometry(q));
  EXPECT_NEAR(q.arc_table_m.back(), q.length_m, 1e-13);
  const OdrPose e = evaluateGeometry(q, q.length_m);
  EXPECT_NEAR(e.x_m, 10.0 + std::cos(0.4) - 0.5 * std::sin(0.4), 1e-12);
  EXPECT_NEAR(e.y_m, -5.0 + std::sin(0.4) + 0.5 * std::cos(0.4), 1e-12);
  EXPECT_NEAR(e.heading_rad, 0.4 + kPi / 4.0, 1e-12);
  EXPECT_NEAR(e.curvature_1pm, 1.0 / std::pow(2.0, 1.5), 1e-12);
  // Half the arc length is reached at the p where (p sqrt(1+p^2) + asinh p) / 2 = L / 2.
  const OdrPose m = evaluateGeometry(q, 0.5 * q.length_m);
  const double pm = std::tan(m.heading_rad - 0.4);  // dv/du = p
  EXPECT_NEAR(0.5 * (pm * std::sqrt(1 + pm * pm) + std::asinh(pm)), 0.5 * q.length_m, 1e-10);
}

TEST(OpenDriveGeometry, Poly3IsParametrisedByArcLength) {
  // v(u) = u^2 / 2 (c = 0.5): the same parabola as above, now reached by u.
  OdrGeometry g = geometry(OdrGeometryKind::kPoly3, 0.5 * (std::sqrt(2.0) + std::asinh(1.0)));
  g.c = 0.5;
  ASSERT_TRUE(detail::prepareGeometry(g));
  EXPECT_NEAR(g.param_end, 1.0, 1e-12);
  const OdrPose e = evaluateGeometry(g, g.length_m);
  EXPECT_NEAR(e.x_m, 10.0 + std::cos(0.4) - 0.5 * std::sin(0.4), 1e-11);
  EXPECT_NEAR(e.y_m, -5.0 + std::sin(0.4) + 0.5 * std::cos(0.4), 1e-11);
  EXPECT_NEAR(e.curvature_1pm, 1.0 / std::pow(2.0, 1.5), 1e-11);
  // dkappa/ds of the parabola at u: -3 u / (1 + u^2)^3 (d/du (1+u^2)^(-3/2) / (ds/du)).
  EXPECT_NEAR(e.curvature_rate_1pm2, -3.0 / 8.0, 1e-10);
}

TEST(OpenDriveLanes, WidthPolynomialsAndLaneOffsetByHand) {
  // laneOffset 0.5 + 0.01 s; lane -1: width 3 + 0.02 ds (sOffset 0) then 4 - 0.001 ds^2 from
  // sOffset 50; lane -2: 3.5; lane 1: 2 + 0.001 ds^3.
  const std::string lanes =
      "<laneOffset s=\"0\" a=\"0.5\" b=\"0.01\" c=\"0\" d=\"0\"/><laneSection s=\"0\"><left>"
      "<lane id=\"1\" type=\"driving\"><width sOffset=\"0\" a=\"2\" b=\"0\" c=\"0\" d=\"0.001\"/>"
      "</lane></left><right><lane id=\"-1\" type=\"driving\"><width sOffset=\"0\" a=\"3\" "
      "b=\"0.02\" c=\"0\" d=\"0\"/><width sOffset=\"50\" a=\"4\" b=\"0\" c=\"-0.001\" d=\"0\"/>"
      "</lane><lane id=\"-2\" type=\"driving\"><width sOffset=\"0\" a=\"3.5\" b=\"0\" c=\"0\" "
      "d=\"0\"/></lane></right></laneSection>";
  const OpenDriveNetwork net =
      parseOpenDrive(fileXml(roadXml("1", 100.0,
                                     "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"100\">"
                                     "<line/></geometry>",
                                     lanes)),
                     "lanes.xodr");
  const OdrRoad& r = net.roads[0];
  OdrRoad::LaneEdges e;
  for (double s : {0.0, 20.0, 49.0, 60.0, 100.0}) {
    const double off = 0.5 + 0.01 * s;
    const double w1 = s < 50.0 ? 3.0 + 0.02 * s : 4.0 - 0.001 * (s - 50.0) * (s - 50.0);
    ASSERT_TRUE(r.laneEdges(0, -2, s, e));
    EXPECT_NEAR(e.inner_m, off - w1, 1e-12) << s;
    EXPECT_NEAR(e.outer_m, off - w1 - 3.5, 1e-12) << s;
    ASSERT_TRUE(r.laneEdges(0, 1, s, e));
    EXPECT_NEAR(e.inner_m, off, 1e-12);
    EXPECT_NEAR(e.outer_m, off + 2.0 + 0.001 * s * s * s, 1e-9);
  }
  EXPECT_FALSE(r.laneEdges(0, -3, 10.0, e));
  // The centre line of lane -1 on the straight: y = offset - w1 / 2, heading atan(dy/ds).
  const auto pts = laneCentreLine(net, {"1"}, -1, 1.0);
  for (const LaneSample& p : pts) {
    const double s = p.road_s_m;
    const double w1 = s < 50.0 ? 3.0 + 0.02 * s : 4.0 - 0.001 * (s - 50.0) * (s - 50.0);
    const double dw = s < 50.0 ? 0.02 : -0.002 * (s - 50.0);
    EXPECT_NEAR(p.x_m, s, 1e-12);
    EXPECT_NEAR(p.y_m, 0.5 + 0.01 * s - 0.5 * w1, 1e-12);
    EXPECT_NEAR(p.heading_rad, std::atan(0.01 - 0.5 * dw), 1e-12);
    EXPECT_NEAR(p.left_y_m, 0.5 + 0.01 * s, 1e-12);
    EXPECT_NEAR(p.right_y_m, 0.5 + 0.01 * s - w1, 1e-12);
  }
}

// The samples: ascending s, spacing <= ds, chord ~ arc, continuous heading.
void expectWellSampled(const std::vector<LaneSample>& pts, double ds) {
  ASSERT_GE(pts.size(), 2u);
  EXPECT_EQ(pts.front().s_m, 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double d = pts[i].s_m - pts[i - 1].s_m;
    EXPECT_GT(d, 0.0) << i;
    EXPECT_LE(d, ds * (1.0 + 1e-9)) << i;
    const double chord = std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    // chord = arc (1 - kappa^2 arc^2 / 24 + ...).
    const double k = std::max(std::abs(pts[i].curvature_1pm), std::abs(pts[i - 1].curvature_1pm));
    EXPECT_NEAR(chord, d, d * (k * k * d * d / 24.0 + 1e-6) + 1e-9) << i;
    EXPECT_LT(std::abs(pts[i].heading_rad - pts[i - 1].heading_rad), 2.0 * k * d + 1e-6) << i;
  }
}

TEST(OpenDriveLanes, ArcLaneCentreIsTheOffsetCircle) {
  // An arc of radius 50 (left turn); lane -1 (width 4) has radius 52, lane 1 (width 3, driven
  // against s) radius 48.5, turning right as seen by its driver.
  const OpenDriveNetwork net = parseOpenDrive(
      fileXml(roadXml("7", 100.0,
                      "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"100\">"
                      "<arc curvature=\"0.02\"/></geometry>",
                      "<laneSection s=\"0\"><left><lane id=\"1\" type=\"driving\"><width "
                      "sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane></left><right><lane "
                      "id=\"-1\" type=\"driving\"><width sOffset=\"0\" a=\"4\" b=\"0\" c=\"0\" "
                      "d=\"0\"/></lane></right></laneSection>")),
      "arc.xodr");
  const auto right = laneCentreLine(net, {"7"}, -1, 0.5);
  expectWellSampled(right, 0.5);
  for (const LaneSample& p : right) {
    EXPECT_NEAR(std::hypot(p.x_m, p.y_m - 50.0), 52.0, 1e-9);
    EXPECT_NEAR(p.curvature_1pm, 1.0 / 52.0, 1e-12);
  }
  EXPECT_NEAR(right.back().s_m, 52.0 * 2.0, 1e-9);  // 100 m at radius 50 is 2 rad
  const auto left = laneCentreLine(net, {"7"}, 1, 0.5);
  expectWellSampled(left, 0.5);
  EXPECT_NEAR(left.front().x_m, 48.5 * std::sin(2.0), 1e-9);  // starts at the road's end
  EXPECT_NEAR(left.back().x_m, 0.0, 1e-9);
  for (const LaneSample& p : left) {
    EXPECT_NEAR(std::hypot(p.x_m, p.y_m - 50.0), 48.5, 1e-9);
    EXPECT_NEAR(p.curvature_1pm, -1.0 / 48.5, 1e-12);
  }
  EXPECT_NEAR(left.back().heading_rad - left.front().heading_rad, -2.0, 1e-9);
}

TEST(OpenDriveRoute, TwoLinkedRoadsAreContinuousAcrossTheLink) {
  // Road A: a clothoid 0 -> 0.02 over 40 m; road B: an arc of 0.02 from A's end, written to
  // 1e-12. Lane -1 runs A then B.
  OdrGeometry g = geometry(OdrGeometryKind::kSpiral, 40.0);
  g.x_m = g.y_m = g.hdg_rad = 0.0;
  g.curv_end_1pm = 0.02;
  const OdrPose e = evaluateGeometry(g, 40.0);
  char geo[256];
  std::snprintf(geo, sizeof geo,
                "<geometry s=\"0\" x=\"%.17g\" y=\"%.17g\" hdg=\"%.17g\" length=\"60\"><arc "
                "curvature=\"0.02\"/></geometry>",
                e.x_m, e.y_m, e.heading_rad);
  const std::string xml = fileXml(
      roadXml("A", 40.0,
              "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"40\"><spiral curvStart=\"0\" "
              "curvEnd=\"0.02\"/></geometry>",
              kTwoLanes,
              "<successor elementType=\"road\" elementId=\"B\" contactPoint=\"start\"/>") +
      roadXml("B", 60.0, geo, kTwoLanes,
              "<predecessor elementType=\"road\" elementId=\"A\" contactPoint=\"end\"/>"));
  const OpenDriveNetwork net = parseOpenDrive(xml, "two.xodr");
  const auto pts = laneCentreLine(net, {"A", "B"}, -1, 0.5);
  expectWellSampled(pts, 0.5);
  // Both sides of the link: the last sample of A is the first of B.
  std::size_t k = 0;
  while (pts[k].route_index == 0) ++k;
  const OdrRoad& ra = *net.road("A");
  const OdrRoad& rb = *net.road("B");
  OdrRoad::LaneEdges ea, eb;
  ASSERT_TRUE(ra.laneEdges(0, -1, 40.0, ea));
  ASSERT_TRUE(rb.laneEdges(0, -1, 0.0, eb));
  const OdrPose pa = ra.referenceLine(40.0), pb = rb.referenceLine(0.0);
  EXPECT_LT(std::hypot(pa.x_m - pb.x_m, pa.y_m - pb.y_m), 1e-9);
  EXPECT_LT(std::abs(pa.heading_rad - pb.heading_rad), 1e-12);
  EXPECT_NEAR(pts[k - 1].road_s_m, 40.0, 1e-12);
  const double tb = 0.5 * (eb.inner_m + eb.outer_m);
  EXPECT_LT(std::hypot(pts[k - 1].x_m - (pb.x_m - tb * std::sin(pb.heading_rad)),
                       pts[k - 1].y_m - (pb.y_m + tb * std::cos(pb.heading_rad))),
            1e-9);
  EXPECT_NEAR(ea.inner_m + ea.outer_m, eb.inner_m + eb.outer_m, 1e-12);
  EXPECT_NEAR(pts.back().curvature_1pm, 1.0 / (50.0 + 1.75), 1e-12);
  // The reverse route on lane 1.
  const auto back = laneCentreLine(net, {"B", "A"}, 1, 0.5);
  expectWellSampled(back, 0.5);
  EXPECT_NEAR(back.back().x_m, 0.0, 1e-9);
  EXPECT_NEAR(back.back().y_m, 1.5, 1e-9);
}

TEST(OpenDriveRoute, SoderledenRouteThroughADirectJunctionIsContinuous) {
  const OpenDriveNetwork net = readOpenDrive(dataPath("data/opendrive/soderleden.xodr"));
  ASSERT_EQ(net.roads.size(), 5u);
  const auto pts = laneCentreLine(net, {"2", "0"}, -1, 0.5);
  expectWellSampled(pts, 0.5);
  // Position and heading jumps at every geometry, section and road boundary: neighbours differ by
  // their spacing and curvature only.
  double worst_gap = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double d = pts[i].s_m - pts[i - 1].s_m;
    const double chord = std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    worst_gap = std::max(worst_gap, std::abs(chord - d));
  }
  std::printf("[figure] soderleden 2 -> 0 lane -1: %zu samples, %.1f m, max |chord - arc| %.2e m\n",
              pts.size(), pts.back().s_m, worst_gap);
  EXPECT_LT(worst_gap, 1e-6);
  // At the link: the heading turns by the curvature over the step only.
  int links = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (pts[i].route_index == pts[i - 1].route_index) continue;
    ++links;
    const double d = pts[i].s_m - pts[i - 1].s_m;
    const double turn = 0.5 * (pts[i].curvature_1pm + pts[i - 1].curvature_1pm) * d;
    EXPECT_LT(std::abs(pts[i].heading_rad - pts[i - 1].heading_rad - turn),
              1e-6 + std::abs(pts[i].curvature_1pm - pts[i - 1].curvature_1pm) * d);
  }
  EXPECT_EQ(links, 1);
  // The link itself: the end of road 2's lane -1 and the start of road 0's lane -1.
  const OdrRoad& r2 = *net.road("2");
  const OdrRoad& r0 = *net.road("0");
  const OdrPose a = r2.referenceLine(r2.length_m), b = r0.referenceLine(0.0);
  std::printf("[figure] soderleden link 2 -> 0: reference lines %.2e m, %.2e rad apart\n",
              std::hypot(a.x_m - b.x_m, a.y_m - b.y_m),
              std::abs(wrapAngle(a.heading_rad - b.heading_rad)));
  EXPECT_LT(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 1e-6);
  EXPECT_LT(std::abs(wrapAngle(a.heading_rad - b.heading_rad)), 1e-6);
}

TEST(OpenDriveRoute, ThroughTheConnectingRoadOfAJunction) {
  // A (0..20 along +X) -> junction J -> connecting road C (a left quarter circle of radius 20,
  // lane -1 linked to B's lane -2) -> B (30 m along +Y). The route names C; A reaches C by J's
  // connection, C reaches B by its own successor link.
  const std::string lanes1 =
      "<laneSection s=\"0\"><right><lane id=\"-1\" type=\"driving\"><link><successor "
      "id=\"-1\"/></link><width sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane>"
      "</right></laneSection>";
  const std::string lanesC =
      "<laneSection s=\"0\"><right><lane id=\"-1\" type=\"driving\"><link><successor "
      "id=\"-2\"/></link><width sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane>"
      "</right></laneSection>";
  const std::string lanesB =
      "<laneSection s=\"0\"><right><lane id=\"-1\" type=\"driving\"><width sOffset=\"0\" "
      "a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane><lane id=\"-2\" type=\"driving\"><width "
      "sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane></right></laneSection>";
  const double q = 10.0 * kPi;  // a quarter of a circle of radius 20
  char c_geo[200], b_geo[200], c_len[32];
  std::snprintf(c_len, sizeof c_len, "%.17g", q);
  std::snprintf(c_geo, sizeof c_geo,
                "<geometry s=\"0\" x=\"20\" y=\"0\" hdg=\"0\" length=\"%.17g\"><arc "
                "curvature=\"0.05\"/></geometry>",
                q);
  // B's lane -2 (centre 4.5 m right of its reference line) continues C's lane -1, which ends
  // at (41.5, 20) heading +Y: B's reference line starts at (37, 20).
  std::snprintf(b_geo, sizeof b_geo,
                "<geometry s=\"0\" x=\"37\" y=\"20\" hdg=\"%.17g\" length=\"30\"><line/>"
                "</geometry>",
                0.5 * kPi);
  const std::string xml = fileXml(
      roadXml("A", 20.0,
              "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"20\"><line/></geometry>",
              lanes1, "<successor elementType=\"junction\" elementId=\"J\"/>") +
          "<road id=\"C\" length=\"" + c_len +
          "\" junction=\"J\"><link><predecessor elementType=\"road\" elementId=\"A\" "
          "contactPoint=\"end\"/><successor elementType=\"road\" elementId=\"B\" "
          "contactPoint=\"start\"/></link><planView>" +
          c_geo + "</planView><lanes>" + lanesC + "</lanes></road>" +
          roadXml("B", 30.0, b_geo, lanesB,
                  "<predecessor elementType=\"junction\" elementId=\"J\"/>"),
      "<junction id=\"J\" name=\"\"><connection id=\"0\" incomingRoad=\"A\" "
      "connectingRoad=\"C\" contactPoint=\"start\"><laneLink from=\"-1\" "
      "to=\"-1\"/></connection></junction>");
  const OpenDriveNetwork net = parseOpenDrive(xml, "junction.xodr");
  const auto pts = laneCentreLine(net, {"A", "C", "B"}, -1, 0.5);
  expectWellSampled(pts, 0.5);
  EXPECT_EQ(pts.back().lane_id, -2);
  // Lane -1 of C: radius 21.5 about (20, 20); it ends at (41.5, 20) where B's lane -2 starts.
  for (const LaneSample& p : pts) {
    if (p.route_index == 1) {
      EXPECT_NEAR(std::hypot(p.x_m - 20.0, p.y_m - 20.0), 21.5, 1e-9);
    }
  }
  EXPECT_NEAR(pts.back().x_m, 41.5, 1e-9);
  EXPECT_NEAR(pts.back().y_m, 50.0, 1e-9);
  EXPECT_NEAR(pts.back().heading_rad, 0.5 * kPi, 1e-12);
  EXPECT_NEAR(pts.back().s_m, 20.0 + 0.5 * kPi * 21.5 + 30.0, 1e-8);
  // Without the connecting road the route is broken.
  EXPECT_THROW((void)laneCentreLine(net, {"A", "B"}, -1, 0.5), std::invalid_argument);
}

TEST(OpenDriveRoute, LeftHandTrafficDrivesLeftLanesAlongS) {
  const OpenDriveNetwork net = parseOpenDrive(
      fileXml(roadXml("L", 50.0,
                      "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"50\"><line/>"
                      "</geometry>",
                      kTwoLanes, "", " rule=\"LHT\"")),
      "lht.xodr");
  const auto left = laneCentreLine(net, {"L"}, 1, 1.0);
  EXPECT_NEAR(left.front().x_m, 0.0, 1e-12);
  EXPECT_NEAR(left.back().x_m, 50.0, 1e-12);
  EXPECT_NEAR(left.front().y_m, 1.5, 1e-12);
  const auto right = laneCentreLine(net, {"L"}, -1, 1.0);
  EXPECT_NEAR(right.front().x_m, 50.0, 1e-12);
  EXPECT_NEAR(right.front().y_m, -1.75, 1e-12);
  EXPECT_NEAR(std::abs(wrapAngle(right.front().heading_rad - kPi)), 0.0, 1e-12);
  // Its edges seen by its driver, who drives towards -X: the left edge is the outer one.
  EXPECT_NEAR(right.front().left_y_m, -3.5, 1e-12);
  EXPECT_NEAR(right.front().right_y_m, 0.0, 1e-12);
}

TEST(OpenDriveRoute, ALaneThatEndsIsReportedNotJumped) {
  // soderleden road 0: lane -3 narrows to 0 at s = 100 and continues as lane -2, 1.75 m away.
  const OpenDriveNetwork net = readOpenDrive(dataPath("data/opendrive/soderleden.xodr"));
  try {
    (void)laneCentreLine(net, {"1", "5", "0"}, -1, 1.0);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("road '0' at s = 100 m (lane -2): the lane centre jumps 1.75 m "
                                   "(from lane -3 to lane -2)"),
        std::string::npos)
        << e.what();
  }
  // The junction's laneLink -1 -> -3 is followed into road 0 up to there.
  const auto pts = laneCentreLine(net, {"1", "5"}, -1, 1.0);
  expectWellSampled(pts, 1.0);
}

TEST(OpenDriveRoute, RecordsShorterThanAMillimetreLeaveNoNearDuplicateSamples) {
  const OpenDriveNetwork net = parseOpenDrive(
      fileXml(roadXml("T", 20.0,
                      "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/>"
                      "</geometry><geometry s=\"10\" x=\"10\" y=\"0\" hdg=\"0\" "
                      "length=\"0.00001\"><line/></geometry><geometry s=\"10.00001\" "
                      "x=\"10.00001\" y=\"0\" hdg=\"0\" length=\"9.99999\"><line/></geometry>",
                      kTwoLanes)),
      "tiny.xodr");
  const auto pts = laneCentreLine(net, {"T"}, -1, 1.0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    EXPECT_GE(pts[i].s_m - pts[i - 1].s_m, 1e-3) << i;
    EXPECT_LE(pts[i].s_m - pts[i - 1].s_m, 1.0 + 1e-3) << i;
  }
  EXPECT_NEAR(pts.back().x_m, 20.0, 1e-12);
}

TEST(OpenDriveRoute, ShippedSamplesAreReadAndEveryDrivingLaneSampled) {
  for (const char* f : {"e6mini.xodr", "jolengatan.xodr", "curves.xodr", "circle_300m.xodr",
                        "curve_r100.xodr", "two_plus_one.xodr", "soderleden.xodr"}) {
    const OpenDriveNetwork net = readOpenDrive(dataPath(std::string("data/opendrive/") + f));
    EXPECT_FALSE(net.roads.empty()) << f;
  }
  const OpenDriveNetwork e6 = readOpenDrive(dataPath("data/opendrive/e6mini.xodr"));
  for (int lane : {-2, -3, -4, 2, 3, 4}) {
    const auto pts = laneCentreLine(e6, {"0"}, lane, 1.0);
    expectWellSampled(pts, 1.0);
  }
}

void expectError(const std::string& xml, const std::string& needle) {
  try {
    (void)parseOpenDrive(xml, "bad.xodr");
    FAIL() << "no error for " << needle;
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("bad.xodr:", 0), 0u) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(OpenDriveErrors, BadFilesGiveOneLineNamedErrors) {
  const std::string line =
      "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/></geometry>";
  expectError(
      fileXml(roadXml("3", 10.0,
                      line + "<geometry s=\"10\" x=\"0\" y=\"0\" hdg=\"0\"><line/></geometry>",
                      kTwoLanes)),
      "road[id=3].planView.geometry[1].@length: missing");
  expectError(
      fileXml(roadXml(
          "3", 10.0,
          "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><clothoid/></geometry>",
          kTwoLanes)),
      "road[id=3].planView.geometry[0].clothoid: unknown geometry; allowed: line, arc");
  expectError(fileXml(roadXml(
                  "3", 10.0,
                  "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"zero\" length=\"10\"><line/></geometry>",
                  kTwoLanes)),
              "road[id=3].planView.geometry[0].@hdg: = 'zero' is not a number");
  expectError(fileXml(roadXml("3", 10.0,
                              "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><spiral "
                              "curvStart=\"0\"/></geometry>",
                              kTwoLanes)),
              "road[id=3].planView.geometry[0].spiral.@curvEnd: missing");
  expectError(
      fileXml(roadXml(
          "3", 10.0,
          "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><paramPoly3 aU=\"0\" bU=\"1\" "
          "cU=\"0\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"0\" pRange=\"percent\"/></geometry>",
          kTwoLanes)),
      "paramPoly3.@pRange: = 'percent' is not allowed; allowed: arcLength, normalized");
  expectError(
      fileXml(roadXml(
          "3", 10.0, line,
          "<laneSection s=\"0\"><right><lane id=\"1\" type=\"driving\"/></right></laneSection>")),
      "road[id=3].lanes.laneSection[0].right.lane[0].@id: = 1 is not allowed");
  expectError(fileXml(roadXml("3", 10.0, line, kTwoLanes, "", " rule=\"middle\"")),
              "road[id=3].@rule: = 'middle' is not allowed; allowed: RHT, LHT");
  expectError(fileXml(roadXml("3", 10.0, line, kTwoLanes) + roadXml("3", 10.0, line, kTwoLanes)),
              "road[id=3]: repeats an earlier road's id");
  expectError("<OpenDRIVE><road id=\"1\"", "bad.xodr:1: XML error");
  expectError("<other/>", "OpenDRIVE: missing root element");
}

TEST(OpenDriveErrors, BrokenLinksAndUnknownLanesAreNamed) {
  const std::string line =
      "<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/></geometry>";
  const std::string far =
      "<geometry s=\"0\" x=\"10\" y=\"3\" hdg=\"0\" length=\"10\"><line/></geometry>";
  const OpenDriveNetwork net = parseOpenDrive(
      fileXml(roadXml("a", 10.0, line, kTwoLanes,
                      "<successor elementType=\"road\" elementId=\"b\" contactPoint=\"start\"/>") +
              roadXml("b", 10.0, far, kTwoLanes) + roadXml("c", 10.0, line, kTwoLanes)),
      "links.xodr");
  auto message = [&](const std::vector<std::string>& route, int lane) {
    try {
      (void)laneCentreLine(net, route, lane, 1.0);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"a", "c"}, -1).find("links.xodr: route: road 'a' is not linked to road 'c'"),
            std::string::npos)
      << message({"a", "c"}, -1);
  EXPECT_NE(message({"a", "b"}, -1).find("the lane centre jumps 3 m"), std::string::npos)
      << message({"a", "b"}, -1);
  EXPECT_NE(message({"a"}, -2).find("has no lane -2"), std::string::npos) << message({"a"}, -2);
  EXPECT_NE(message({"x"}, -1).find("route[0] = 'x': no road of that id"), std::string::npos);
  EXPECT_NE(message({"a"}, 0).find("lane 0 is the centre lane"), std::string::npos);
  // A width slope of 100: the lane centre would be 50 times its reference line.
  const OpenDriveNetwork steep = parseOpenDrive(
      fileXml(roadXml("s", 10.0, line,
                      "<laneSection s=\"0\"><right><lane id=\"-1\" type=\"driving\"><width "
                      "sOffset=\"0\" a=\"3\" b=\"100\" c=\"0\" d=\"0\"/></lane></right>"
                      "</laneSection>")),
      "steep.xodr");
  EXPECT_THROW((void)laneCentreLine(steep, {"s"}, -1, 1.0), std::invalid_argument);
  EXPECT_NE(message({"a", "b"}, 1).find("is not linked"), std::string::npos)
      << message({"a", "b"}, 1);
}

TEST(OpenDriveErrors, FilesThatAreNotRegularOrTooLargeAreRefused) {
  EXPECT_THROW((void)readOpenDrive("/nonexistent.xodr"), std::invalid_argument);
  EXPECT_THROW((void)readOpenDrive("/tmp"), std::invalid_argument);
  EXPECT_THROW((void)readOpenDrive("/dev/zero"), std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::reference
