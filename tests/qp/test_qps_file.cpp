// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// QPS reading and writing: a write -> read round trip gives the same problem; the conventions of
// the format (RANGES, UP with a negative value, objective constant) are read as documented;
// malformed files give std::invalid_argument with the line number.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "truckmpc/qp/qps_file.hpp"

namespace truckmpc::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Every kind of row and bound the writer has to express.
QpProblem everyKindOfProblem() {
  QpProblem p;
  const int n = 7;
  p.H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) p.H(i, i) = 1.0 + 0.1 * i;
  p.H(3, 1) = p.H(1, 3) = 0.25;
  p.H(6, 0) = p.H(0, 6) = -1.0 / 3.0;
  p.f.resize(n);
  p.f << 1.0, -2.0, 0.0, 1e-7, 3.141592653589793, 0.0, -1e5;
  p.A_eq.resize(1, n);
  p.A_eq << 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 2.0 / 7.0;
  p.b_eq = Eigen::VectorXd::Constant(1, 0.7);
  p.C = Eigen::MatrixXd::Zero(5, n);
  p.C(0, 0) = 1.0;
  p.C(1, 1) = -2.5;
  p.C(2, 2) = 1.0 / 3.0;
  p.C(3, 3) = 4.0;
  p.C(4, 4) = 1.0;
  p.C(4, 0) = 0.1;
  p.l_c.resize(5);
  p.u_c.resize(5);
  p.l_c << 0.1, -kInf, -1.0 / 3.0, 2.0, -kInf;  // two-sided, upper only, two-sided, equal, free
  p.u_c << 0.7, 5.0, 1.0 / 7.0, 2.0, kInf;
  p.l.resize(n);
  p.u.resize(n);
  p.l << 0.0, -kInf, -kInf, 1.5, 0.0, -2.0, -3.0;  // default, free, upper only (negative),
  p.u << kInf, kInf, -1.0, 1.5, 10.0, kInf, -1.0;  // fixed, [0, 10], lower only, [-3, -1]
  p.objective_constant = -12.5;
  return p;
}

void expectSameProblem(const QpProblem& a, const QpProblem& b) {
  ASSERT_EQ(a.numVariables(), b.numVariables());
  ASSERT_EQ(a.numEqualities(), b.numEqualities());
  ASSERT_EQ(a.numInequalities(), b.numInequalities());
  EXPECT_EQ(a.H, b.H);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.A_eq, b.A_eq);
  EXPECT_EQ(a.b_eq, b.b_eq);
  EXPECT_EQ(a.C, b.C);
  EXPECT_EQ(a.l_c, b.l_c);
  EXPECT_EQ(a.l, b.l);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.objective_constant, b.objective_constant);
  // A two-sided row comes back as l + (u - l): two roundings, each at most half an ulp of the
  // larger magnitude.
  for (int i = 0; i < a.numInequalities(); ++i) {
    if (std::isinf(a.u_c[i])) {
      EXPECT_EQ(a.u_c[i], b.u_c[i]);
    } else {
      const double ulp =
          std::numeric_limits<double>::epsilon() * std::max(std::abs(a.u_c[i]), std::abs(a.l_c[i]));
      EXPECT_NEAR(a.u_c[i], b.u_c[i], 2.0 * ulp) << "row " << i;
    }
  }
}

TEST(QpsFile, WriteReadRoundTrip) {
  const QpProblem p = everyKindOfProblem();
  std::stringstream ss;
  writeQps(ss, p, "ROUNDTRIP");
  const QpsModel back = parseQps(ss, "roundtrip");
  EXPECT_EQ(back.name, "ROUNDTRIP");
  expectSameProblem(p, back.problem);
}

TEST(QpsFile, MarosMeszarosFileRoundTrip) {
  const QpsModel a = readQpsFile(std::string(TRUCKMPC_TEST_DATA_DIR) + "/maros_meszaros/HS118.QPS");
  EXPECT_EQ(a.name, "HS118");
  std::stringstream ss;
  writeQps(ss, a.problem, a.name);
  expectSameProblem(a.problem, parseQps(ss).problem);
}

TEST(QpsFile, ReadsTheConventions) {
  const std::string text =
      "NAME TEST\n"
      "* a comment\n"
      "ROWS\n"
      " N obj\n"
      " E e1\n"
      " E e2\n"
      " L l1\n"
      " G g1\n"
      " G g2\n"
      "COLUMNS\n"
      " x obj 1.0 e1 1.0\n"
      " x e2 1.0 l1 1.0\n"
      " y obj -2.0 g1 1.0\n"
      " y g2 1.0\n"
      "RHS\n"
      " rhs obj 3.5 e1 1.0\n"
      " rhs e2 2.0 l1 4.0\n"
      " rhs g1 -1.0 g2 1e30\n"
      "RANGES\n"
      " rng e2 -0.5 l1 2.0\n"
      " rng g1 3.0\n"
      "BOUNDS\n"
      " UP bnd x -1.0\n"
      " LO bnd y -2.0\n"
      " UP bnd y -1.0\n"
      "QUADOBJ\n"
      " x x 2.0\n"
      " y x 0.5\n"
      "ENDATA\n";
  std::istringstream in(text);
  const QpProblem p = parseQps(in).problem;
  ASSERT_EQ(p.numVariables(), 2);
  ASSERT_EQ(p.numEqualities(), 1);    // e1 only; e2 has a range
  ASSERT_EQ(p.numInequalities(), 4);  // e2, l1, g1, g2
  EXPECT_EQ(p.objective_constant, -3.5);
  EXPECT_EQ(p.b_eq[0], 1.0);
  // e2: E with R < 0 -> [rhs - |R|, rhs]; l1: L -> [rhs - |R|, rhs]; g1: G -> [rhs, rhs + |R|]
  EXPECT_EQ(p.l_c[0], 1.5);
  EXPECT_EQ(p.u_c[0], 2.0);
  EXPECT_EQ(p.l_c[1], 2.0);
  EXPECT_EQ(p.u_c[1], 4.0);
  EXPECT_EQ(p.l_c[2], -1.0);
  EXPECT_EQ(p.u_c[2], 2.0);
  EXPECT_EQ(p.l_c[3], kInf);  // 1e30 is infinite
  // UP < 0 with no lower bound given: lower becomes -inf; with LO given it stays.
  EXPECT_EQ(p.l[0], -kInf);
  EXPECT_EQ(p.u[0], -1.0);
  EXPECT_EQ(p.l[1], -2.0);
  EXPECT_EQ(p.u[1], -1.0);
  EXPECT_EQ(p.H(0, 0), 2.0);
  EXPECT_EQ(p.H(0, 1), 0.5);
  EXPECT_EQ(p.H(1, 0), 0.5);
  EXPECT_EQ(p.f[1], -2.0);
}

TEST(QpsFile, QmatrixListsEveryEntry) {
  const std::string text =
      "NAME Q\nROWS\n N obj\nCOLUMNS\n x obj 1\n y obj 1\nBOUNDS\n FR b x\n MI b y\n"
      " PL b y\nQMATRIX\n x x 2\n x y 1\n y x 1\n y y 4\nENDATA\n";
  std::istringstream in(text);
  const QpProblem p = parseQps(in).problem;
  EXPECT_EQ(p.H(0, 1), 1.0);
  EXPECT_EQ(p.H(1, 0), 1.0);
  EXPECT_EQ(p.H(1, 1), 4.0);
  EXPECT_EQ(p.l[0], -kInf);
  EXPECT_EQ(p.u[1], kInf);
}

// The error names the source and the line of the offending text.
void expectErrorAtLine(const std::string& text, int line, const std::string& what) {
  std::istringstream in(text);
  try {
    parseQps(in, "bad.qps");
    FAIL() << "no exception for: " << what;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.qps:" + std::to_string(line) + ":"), std::string::npos) << msg;
  }
}

TEST(QpsFile, MalformedFilesGiveTheLineNumber) {
  expectErrorAtLine("NAME X\nROWS\n N obj\nFOO\nENDATA\n", 4, "unknown section");
  expectErrorAtLine("NAME X\nROWS\n N obj\nCOLUMNS\n x obj 1.0q\nENDATA\n", 5, "bad number");
  expectErrorAtLine("NAME X\nCOLUMNS\n x obj 1.0\nENDATA\n", 2, "missing ROWS");
  expectErrorAtLine("NAME X\nROWS\n N obj\nCOLUMNS\n x nosuchrow 1.0\nENDATA\n", 5, "unknown row");
  expectErrorAtLine("NAME X\nROWS\n N obj\n Q r\nENDATA\n", 4, "unknown row type");
  expectErrorAtLine("NAME X\nROWS\n N obj\nCOLUMNS\n x obj 1\nBOUNDS\n XX b x 1\nENDATA\n", 7,
                    "unknown bound type");
  expectErrorAtLine("NAME X\nROWS\n N obj\nENDATA\n", 4, "missing COLUMNS");
  EXPECT_THROW(readQpsFile("/nonexistent/file.qps"), std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::qp
