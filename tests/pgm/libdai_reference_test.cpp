// libDAI's own regression output for testfast.fg (a 4x4 binary grid): our loopy BP, run with the
// settings libDAI used (tests/aliases.conf: tol 1e-9, maxiter 10000, no damping), must give the
// same marginals, and our exact algorithms the exact ones.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/junction_tree.hpp"
#include "pgm/infer/loopy_bp.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "test_support.hpp"

using namespace pgm;

namespace {

// The marginal lines "# ({x3}, (3.049e-01, 6.951e-01))" of the block headed `method`.
std::map<int, std::vector<double>> block(const std::string& method, double* logz_error = nullptr) {
  std::ifstream in(test_support::data_file("uai/libdai/testfast.out"));
  std::string line;
  bool inside = false;
  std::map<int, std::vector<double>> out;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') {
      if (inside) break;
      const std::string name = line.substr(0, line.find_first_of(" \t"));
      inside = name == method;
      if (inside && logz_error) {
        // Columns: MAX VAR ERR, AVG VAR ERR, MAX FAC ERR, AVG FAC ERR, LOGZ ERROR, MAXDIFF.
        std::istringstream cols(line.substr(name.size()));
        std::string c;
        for (int k = 0; k < 5; ++k) cols >> c;
        *logz_error = std::stod(c);
      }
      continue;
    }
    int label = 0;
    double p0 = 0.0, p1 = 0.0;
    if (inside && std::sscanf(line.c_str(), "# ({x%d}, (%lf, %lf))", &label, &p0, &p1) == 3)
      out[label] = {p0, p1};
  }
  return out;
}

int var_of_label(const FactorGraph& g, int label) {
  for (int v = 0; v < int(g.num_vars()); ++v)
    if (g.name(v) == std::to_string(label)) return v;
  return -1;
}

// The file prints 4 significant digits: values agree to 5e-5 by rounding; 1e-4 is the bar.
constexpr double kPrinted = 1e-4;

void expect_block(const FactorGraph& g, const InferenceResult& r, const std::string& method) {
  const auto ref = block(method);
  ASSERT_EQ(ref.size(), 16u) << method;
  for (const auto& [label, p] : ref) {
    const int v = var_of_label(g, label);
    ASSERT_GE(v, 0);
    EXPECT_NEAR(r.beliefs[std::size_t(v)][0], p[0], kPrinted) << method << " x" << label;
    EXPECT_NEAR(r.beliefs[std::size_t(v)][1], p[1], kPrinted) << method << " x" << label;
  }
}

}  // namespace

TEST(LibdaiReference, LoopyBPMatchesLibdaiBP) {
  SKIP_WITHOUT_DATA("uai/libdai/testfast.out");
  const auto g = read_libdai_fg(test_support::data_file("uai/libdai/testfast.fg"));
  for (auto schedule : {LoopySchedule::Residual, LoopySchedule::Flooding}) {
    LoopyBPOptions o;
    o.schedule = schedule;
    o.tolerance = 1e-9;
    o.max_iterations = 10000;
    const auto r = loopy_bp(g, {}, Semiring::Sum, o);
    ASSERT_TRUE(r.converged);
    expect_block(g, r, schedule == LoopySchedule::Residual ? "BP_SEQMAX" : "BP_PARALL");
    // libDAI's LOGZ ERROR column: Bethe log Z minus exact log Z (natural log), printed +7.187e-04.
    double logz_error = 0.0;
    block("BP", &logz_error);
    const auto exact = junction_tree(g, {}, Semiring::Sum);
    EXPECT_NEAR(r.log_z - exact.log_z, logz_error, 1e-6);
  }
}

TEST(LibdaiReference, ExactMarginalsAndMaxMarginals) {
  SKIP_WITHOUT_DATA("uai/libdai/testfast.out");
  const auto g = read_libdai_fg(test_support::data_file("uai/libdai/testfast.fg"));
  expect_block(g, junction_tree(g, {}, Semiring::Sum), "EXACT");
  expect_block(g, brute_force(g, {}, Semiring::Sum), "EXACT");
  // JTREE ..._MAP blocks are exact max-marginals, normalised to sum 1.
  expect_block(g, junction_tree(g, {}, Semiring::Max), "JTREE_MINFILL_HUGIN_MAP");
  expect_block(g, brute_force(g, {}, Semiring::Max), "JTREE_MINFILL_HUGIN_MAP");
}

TEST(LibdaiReference, LoopyMaxProductMatchesLibdaiMP) {
  SKIP_WITHOUT_DATA("uai/libdai/testfast.out");
  const auto g = read_libdai_fg(test_support::data_file("uai/libdai/testfast.fg"));
  LoopyBPOptions o;
  o.schedule = LoopySchedule::Flooding;
  const auto r = loopy_bp(g, {}, Semiring::Max, o);
  ASSERT_TRUE(r.converged);
  expect_block(g, r, "MP_PARALL");
}
