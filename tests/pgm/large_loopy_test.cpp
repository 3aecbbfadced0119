// Loopy BP with computed potentials at the registration's scale: 24,000 states per variable,
// where one dense pairwise table would take 4.6 GB. Its Bethe log Z must come from the
// potentials' own kernels, never from an expanded table.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "pgm/build.hpp"
#include "pgm/infer/loopy_bp.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"

namespace {

using Point = pgm::DistancePotential::Point;
constexpr int kStates = 24000;

// Peak resident memory of this process so far, bytes (Linux reports kilobytes).
double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * double(u.ru_maxrss);
}

// Three variables of kStates states each: points in a box the size of a person, each
// variable's unary a Gaussian around its own centre, and a distance potential on every edge.
pgm::PairwiseMRF three_variables(const std::vector<std::pair<int, int>>& edges) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.25, 0.25), y(0.0, 1.75), z(-0.15, 0.15);
  std::vector<Point> points(kStates);
  for (auto& p : points) p = {x(rng), y(rng), z(rng)};
  const std::array<Point, 3> centres{{{0.0, 1.4, 0.1}, {0.15, 1.0, 0.1}, {-0.1, 0.5, 0.0}}};
  auto mrf =
      pgm::make_pairwise_mrf(std::vector<int>(3, kStates), edges,
                             [&](int u, int v) -> std::shared_ptr<const pgm::PairwisePotential> {
                               const auto& a = centres[std::size_t(u)];
                               const auto& b = centres[std::size_t(v)];
                               const double d = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
                               return std::make_shared<pgm::DistancePotential>(
                                   points, points, pgm::GaussianProfile{d, 0.035});
                             });
  const double sigma = 0.05;
  for (int v = 0; v < 3; ++v) {
    std::vector<double> unary(kStates);
    for (int s = 0; s < kStates; ++s) {
      const auto& p = points[std::size_t(s)];
      const auto& c = centres[std::size_t(v)];
      const double d2 =
          std::pow(p[0] - c[0], 2) + std::pow(p[1] - c[1], 2) + std::pow(p[2] - c[2], 2);
      unary[std::size_t(s)] = -d2 / (2 * sigma * sigma);
    }
    mrf.set_unary(v, std::move(unary));
  }
  return mrf;
}

}  // namespace

TEST(LargeLoopy, BetheLogZOnAChainIsTreeBPsExactLogZ) {
  // On a tree Bethe is exact. Both runs use the accelerated sum kernels, each of whose entries
  // may lose up to sum_tolerance (1e-6) of its mass: a few times 1e-6 on log Z.
  const auto mrf = three_variables({{0, 1}, {1, 2}});
  pgm::LoopyBPOptions o;
  o.schedule = pgm::LoopySchedule::Flooding;
  o.tolerance = 1e-10;
  o.max_iterations = 20;
  const auto loopy = pgm::loopy_bp(mrf, {}, pgm::Semiring::Sum, o);
  const auto exact = pgm::tree_bp(mrf, {}, pgm::Semiring::Sum);
  ASSERT_TRUE(loopy.converged);
  EXPECT_NEAR(loopy.log_z, exact.log_z, 1e-5);
}

TEST(LargeLoopy, BetheLogZOnACycleNeedsNoDenseTable) {
  const double before = peak_rss_bytes();
  const auto mrf = three_variables({{0, 1}, {1, 2}, {2, 0}});
  pgm::LoopyBPOptions o;
  o.schedule = pgm::LoopySchedule::Flooding;
  o.tolerance = 1e-8;
  o.max_iterations = 30;
  const auto r = pgm::loopy_bp(mrf, {}, pgm::Semiring::Sum, o);
  EXPECT_TRUE(std::isfinite(r.log_z));
  for (const auto& b : r.beliefs) {
    double sum = 0.0;
    for (double p : b) sum += p;
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  // One expanded table would be 4.6 GB; the model, its kernels' indexes and the messages are a
  // few tens of MB.
  EXPECT_LT(peak_rss_bytes() - before, 512.0 * 1024 * 1024);
}
