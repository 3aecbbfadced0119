// Tree BP at the registration's scale (issue 3): 41 variables of 24,000 states on a minimum
// spanning tree, every edge a DistancePotential, the automatic kernel choosing how to compute.
//
// The reference kernel would need minutes for the 80 messages, so each edge's potential is
// wrapped in a decorator that lets the real potential compute the message and then re-derives,
// with the reference formula over every source, the output at sampled target states (and at the
// best target). It also keeps each message, so every marginal and every message's input can be
// rebuilt from the others: together this shows the result is what reference messages give.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pgm/build.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"

namespace {

using Point = pgm::DistancePotential::Point;

constexpr int kVars = 41;  // the CMU marker set
constexpr int kStates = 24000;
constexpr double kHeight = 1.75;
constexpr int kSampledTargets = 64;
// Max-product kernels evaluate the winning term with the expression log_psi uses, so they agree
// with the reference to rounding; 1e-9 relative still catches a wrong argmax.
constexpr double kMaxRelTol = 1e-9;
// Sum-product: out_exact + log(1 - tol) <= out <= out_exact up to ~1e-13 relative rounding
// (potentials.hpp); 1e-12 relative leaves room for this oracle's own summation.
constexpr double kRoundingRel = 1e-12;
// Marginals rebuilt from the messages add a different summation order's rounding.
constexpr double kMarginalTol = 1e-9;

double distance(const Point& p, const Point& q) {
  const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Points near the surface of a T-pose figure kHeight tall: capsules for torso, head, arms and
// legs (a point on each capsule's axis pushed out by its radius in a random direction).
std::vector<Point> body_like_points(int n, std::mt19937& rng) {
  struct Capsule {
    Point from, to;
    double radius, weight;  // weight: share of the points, about the capsule's area
  };
  const Capsule parts[] = {
      {{0.0, 0.95, 0.0}, {0.0, 1.42, 0.0}, 0.15, 0.30},      // torso
      {{0.0, 1.60, 0.0}, {0.0, 1.66, 0.0}, 0.10, 0.08},      // head
      {{0.20, 1.42, 0.0}, {0.85, 1.42, 0.0}, 0.05, 0.10},    // left arm
      {{-0.20, 1.42, 0.0}, {-0.85, 1.42, 0.0}, 0.05, 0.10},  // right arm
      {{0.10, 0.90, 0.0}, {0.10, 0.05, 0.0}, 0.07, 0.21},    // left leg
      {{-0.10, 0.90, 0.0}, {-0.10, 0.05, 0.0}, 0.07, 0.21},  // right leg
  };
  std::vector<double> weights;
  for (const Capsule& c : parts) weights.push_back(c.weight);
  std::discrete_distribution<int> which(weights.begin(), weights.end());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Point> points;
  points.reserve(std::size_t(n));
  while (int(points.size()) < n) {
    const Capsule& c = parts[which(rng)];
    const double t = u(rng);
    Point dir{g(rng), g(rng), g(rng)};
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (len < 1e-9) continue;
    Point p;
    for (std::size_t a = 0; a < 3; ++a)
      p[a] = c.from[a] + t * (c.to[a] - c.from[a]) + c.radius * dir[a] / len;
    points.push_back(p);
  }
  return points;
}

// log of the sum of exp(v), in long double so this oracle's rounding stays far below the
// tolerances it checks.
double log_sum_exp(const std::vector<double>& v) {
  const double m = *std::max_element(v.begin(), v.end());
  if (m == -std::numeric_limits<double>::infinity()) return m;
  long double sum = 0.0L;
  for (double x : v) sum += std::exp(x - m);
  return m + double(std::log(sum));
}

// A PairwisePotential that forwards to a real one and checks each message against the
// reference formula at fixed sampled targets plus the best target; it keeps every message (input
// and output, as computed, before tree BP normalises it) for the checks that follow the run.
class CheckedPotential final : public pgm::PairwisePotential {
 public:
  struct Record {
    pgm::Direction dir;
    std::vector<double> in, out;
  };

  CheckedPotential(std::shared_ptr<const pgm::PairwisePotential> inner, unsigned seed)
      : inner_(std::move(inner)) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> pick(0, std::max(inner_->rows(), inner_->cols()) - 1);
    for (int k = 0; k < kSampledTargets; ++k) targets_.push_back(pick(rng));
  }

  int rows() const override { return inner_->rows(); }
  int cols() const override { return inner_->cols(); }
  double log_psi(int i, int j) const override { return inner_->log_psi(i, j); }
  double max_log_psi() const override { return inner_->max_log_psi(); }
  std::string name() const override { return "checked " + inner_->name(); }

  pgm::MessageKernel message(pgm::Direction dir, pgm::Semiring semiring, std::span<const double> in,
                             std::span<double> out,
                             const pgm::MessageOptions& options) const override {
    const pgm::MessageKernel ran = inner_->message(dir, semiring, in, out, options);
    const std::string problem = check(dir, semiring, in, out, options);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!problem.empty()) problems_.push_back(problem);
    records_.push_back({dir, {in.begin(), in.end()}, {out.begin(), out.end()}});
    checked_ += targets_.size() + 2;
    return ran;
  }

  const std::vector<std::string>& problems() const { return problems_; }
  const std::vector<Record>& records() const { return records_; }
  std::size_t checked() const { return checked_; }

 private:
  // The reference value of one target: (+) over every source of in[s] + log psi.
  double reference(pgm::Direction dir, pgm::Semiring semiring, std::span<const double> in,
                   int t) const {
    const bool forward = dir == pgm::Direction::RowToCol;
    std::vector<double> terms(in.size());
    for (std::size_t s = 0; s < in.size(); ++s)
      terms[s] = in[s] + (forward ? inner_->log_psi(int(s), t) : inner_->log_psi(t, int(s)));
    return semiring == pgm::Semiring::Max ? *std::max_element(terms.begin(), terms.end())
                                          : log_sum_exp(terms);
  }

  // An empty string when every checked target agrees; otherwise what went wrong first. Under
  // Sum with an absolute tolerance the guarantee is the weighted one of potentials.hpp, checked
  // against a lower bound of the largest weighted entry (the kernel's own), so never too loosely.
  std::string check(pgm::Direction dir, pgm::Semiring semiring, std::span<const double> in,
                    std::span<const double> out, const pgm::MessageOptions& options) const {
    const double tol = options.sum_tolerance;
    const double abs_tol = semiring == pgm::Semiring::Sum ? options.sum_absolute_tolerance : 0.0;
    auto weight = [&](int t) {
      return options.target_weights.empty() ? 0.0 : options.target_weights[std::size_t(t)];
    };
    int best = 0, heaviest = 0;
    for (int t = 0; t < int(out.size()); ++t) {
      if (out[std::size_t(t)] > out[std::size_t(best)]) best = t;
      if (weight(t) + out[std::size_t(t)] > weight(heaviest) + out[std::size_t(heaviest)])
        heaviest = t;
    }
    const double top = weight(heaviest) + out[std::size_t(heaviest)];
    std::vector<int> targets;
    for (int t : targets_)
      if (t < int(out.size())) targets.push_back(t);
    targets.push_back(best);
    targets.push_back(heaviest);
    // The oracle is the slow part (every source per target): one target per thread.
    std::vector<double> exact(targets.size());
#pragma omp parallel for schedule(dynamic)
    for (std::size_t k = 0; k < targets.size(); ++k)
      exact[k] = reference(dir, semiring, in, targets[k]);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const double got = out[std::size_t(targets[k])], want = exact[k];
      const double scale = std::max(1.0, std::abs(want));
      const double w = weight(targets[k]);
      // The share of the exact entry the kernel may drop.
      const double allowed = tol + abs_tol * std::exp(top - w - want);
      bool ok;
      if (semiring == pgm::Semiring::Max)
        ok = std::isfinite(got) && std::abs(got - want) <= kMaxRelTol * scale;
      else  // -inf only where the kernel may drop every term
        ok = got <= want + kRoundingRel * scale &&
             (w == -INFINITY || allowed >= 1.0 ||
              got >= want + std::log1p(-allowed) - kRoundingRel * scale);
      if (!ok) {
        std::ostringstream s;
        s.precision(17);
        s << (semiring == pgm::Semiring::Max ? "max" : "sum") << " message, target " << targets[k]
          << ": kernel " << got << ", reference " << want;
        return s.str();
      }
    }
    return {};
  }

  std::shared_ptr<const pgm::PairwisePotential> inner_;
  std::vector<int> targets_;
  mutable std::mutex mutex_;
  mutable std::vector<std::string> problems_;
  mutable std::vector<Record> records_;
  mutable std::size_t checked_ = 0;
};

struct LargeTree {
  pgm::PairwiseMRF mrf;
  std::vector<std::shared_ptr<CheckedPotential>> edge_psi;  // by edge index
};

// 41 marker-like points (distinct states, their unary centres a little off), the minimum
// spanning tree over them, a = the markers' distance on each edge, delta and sigma as the
// registration uses them (0.02 and 0.03 of the height).
LargeTree make_large_tree() {
  std::mt19937 rng(20240613);
  const auto points = body_like_points(kStates, rng);
  std::vector<int> order(static_cast<std::size_t>(kStates));
  for (int s = 0; s < kStates; ++s) order[std::size_t(s)] = s;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Point> markers;
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Point> centres;
  for (int v = 0; v < kVars; ++v) {
    const Point& p = points[std::size_t(order[std::size_t(v)])];
    markers.push_back(p);
    centres.push_back({p[0] + noise(rng), p[1] + noise(rng), p[2] + noise(rng)});
  }
  std::vector<double> w(std::size_t(kVars * kVars));
  for (int i = 0; i < kVars; ++i)
    for (int j = 0; j < kVars; ++j)
      w[std::size_t(i * kVars + j)] = distance(markers[std::size_t(i)], markers[std::size_t(j)]);
  const auto tree = pgm::minimum_spanning_tree(kVars, w, 0);

  LargeTree lt;
  const double delta = 0.02 * kHeight, sigma = 0.03 * kHeight;
  unsigned seed = 1;
  lt.mrf = pgm::make_pairwise_mrf(
      std::vector<int>(std::size_t(kVars), kStates), tree.edges,
      [&](int u, int v) -> std::shared_ptr<const pgm::PairwisePotential> {
        const pgm::GaussianProfile f{distance(markers[std::size_t(u)], markers[std::size_t(v)]),
                                     delta};
        auto psi = std::make_shared<CheckedPotential>(
            std::make_shared<pgm::DistancePotential>(points, points, f), seed++);
        lt.edge_psi.push_back(psi);
        return psi;
      });
  for (int v = 0; v < kVars; ++v) {
    std::vector<double> u(static_cast<std::size_t>(kStates));
    for (int s = 0; s < kStates; ++s) {
      const double d = distance(points[std::size_t(s)], centres[std::size_t(v)]);
      u[std::size_t(s)] = -d * d / (2.0 * sigma * sigma);
    }
    lt.mrf.set_unary(v, std::move(u));
  }
  return lt;
}

// The message edge e sent to its endpoint `var` (as the kernel computed it), or null.
const std::vector<double>* message_into(const LargeTree& lt, std::size_t e, int var) {
  const auto& edge = lt.mrf.edge(e);
  const pgm::Direction dir = var == edge.v ? pgm::Direction::RowToCol : pgm::Direction::ColToRow;
  const std::vector<double>* found = nullptr;
  for (const auto& r : lt.edge_psi[e]->records())
    if (r.dir == dir) found = &r.out;
  return found;
}

// unary(var) + every message into var but the one over `skip`: a log belief up to a constant.
std::vector<double> gathered(const LargeTree& lt, int var, std::size_t skip) {
  const auto u = lt.mrf.unary(var);
  std::vector<double> b(u.begin(), u.end());
  for (std::size_t e : lt.mrf.edges_of(var)) {
    if (e == skip) continue;
    const auto* m = message_into(lt, e, var);
    if (!m) throw std::runtime_error("no message into variable " + std::to_string(var));
    for (std::size_t x = 0; x < b.size(); ++x) b[x] += (*m)[x];
  }
  return b;
}

// Checks that hold under both semirings: every kernel answer agreed with the reference, each
// message went once each way, its input was built from the other messages, and each belief is
// the normalised product of the unary and the messages, summing to 1.
void check_run(const LargeTree& lt, const pgm::InferenceResult& r) {
  ASSERT_EQ(r.beliefs.size(), std::size_t(kVars));
  std::size_t checked = 0;
  for (std::size_t e = 0; e < lt.edge_psi.size(); ++e) {
    const auto& psi = *lt.edge_psi[e];
    for (const auto& p : psi.problems()) ADD_FAILURE() << "edge " << e << ": " << p;
    ASSERT_EQ(psi.records().size(), 2u) << "edge " << e << " should pass one message each way";
    ASSERT_NE(psi.records()[0].dir, psi.records()[1].dir);
    checked += psi.checked();
    // The input: the source's unary and its other incoming messages, up to a constant.
    const auto& edge = lt.mrf.edge(e);
    for (const auto& rec : psi.records()) {
      const int src = rec.dir == pgm::Direction::RowToCol ? edge.u : edge.v;
      const auto expect = gathered(lt, src, e);
      const double shift = rec.in[0] - expect[0];
      double worst = 0.0;
      for (std::size_t x = 0; x < expect.size(); ++x)
        worst = std::max(
            worst, std::abs(rec.in[x] - expect[x] - shift) / std::max(1.0, std::abs(expect[x])));
      EXPECT_LE(worst, 1e-12) << "edge " << e << ": the input is not the other messages";
    }
  }
  EXPECT_EQ(checked, lt.edge_psi.size() * 2 * (kSampledTargets + 2));

  for (int v = 0; v < kVars; ++v) {
    const auto& belief = r.beliefs[std::size_t(v)];
    ASSERT_EQ(belief.size(), std::size_t(kStates));
    long double total = 0.0L;
    for (double p : belief) total += p;
    EXPECT_NEAR(double(total), 1.0, 1e-9) << "variable " << v;

    auto log_b = gathered(lt, v, std::size_t(-1));
    const double z = log_sum_exp(log_b);
    double worst = 0.0;
    for (std::size_t x = 0; x < log_b.size(); ++x)
      worst = std::max(worst,
                       std::abs(std::exp(log_b[x] - z) - belief[x]) / std::max(belief[x], 1e-290));
    EXPECT_LE(worst, kMarginalTol) << "variable " << v << ": belief differs from its messages";
  }
}

// A potential whose messages are the reference's moved by `shift` at every target: the decorator
// must flag every shift outside the guarantee and accept the ones inside it.
class ShiftedPotential final : public pgm::PairwisePotential {
 public:
  ShiftedPotential(std::shared_ptr<const pgm::PairwisePotential> inner, double shift)
      : inner_(std::move(inner)), shift_(shift) {}
  int rows() const override { return inner_->rows(); }
  int cols() const override { return inner_->cols(); }
  double log_psi(int i, int j) const override { return inner_->log_psi(i, j); }
  std::string name() const override { return "shifted"; }
  pgm::MessageKernel message(pgm::Direction dir, pgm::Semiring semiring, std::span<const double> in,
                             std::span<double> out, const pgm::MessageOptions&) const override {
    pgm::reference_message(*inner_, dir, semiring, in, out);
    for (double& x : out) x += shift_;
    return pgm::MessageKernel::Reference;
  }

 private:
  std::shared_ptr<const pgm::PairwisePotential> inner_;
  double shift_;
};

TEST(LargeTree, CheckerFlagsMessagesOutsideTheGuarantee) {
  std::mt19937 rng(7);
  const auto points = body_like_points(300, rng);
  const auto psi =
      std::make_shared<pgm::DistancePotential>(points, points, pgm::GaussianProfile{0.3, 0.035});
  std::vector<double> in(points.size()), out(points.size());
  for (std::size_t s = 0; s < in.size(); ++s) in[s] = -double(s % 17);
  const double tol = pgm::MessageOptions{}.sum_tolerance;
  struct Case {
    pgm::Semiring semiring;
    double shift;
    bool flagged;
  };
  // Values are -10 or so: a shift of 1e-7 is 1e-8 relative, far above rounding.
  for (const Case& c :
       {Case{pgm::Semiring::Max, 0.0, false}, Case{pgm::Semiring::Max, 1e-7, true},
        Case{pgm::Semiring::Max, -1e-7, true}, Case{pgm::Semiring::Sum, 0.0, false},
        Case{pgm::Semiring::Sum, -0.5 * tol, false}, Case{pgm::Semiring::Sum, -2.0 * tol, true},
        Case{pgm::Semiring::Sum, 1e-9, true}}) {
    const CheckedPotential checked(std::make_shared<ShiftedPotential>(psi, c.shift), 3);
    checked.message(pgm::Direction::RowToCol, c.semiring, in, out, {});
    EXPECT_EQ(!checked.problems().empty(), c.flagged)
        << (c.semiring == pgm::Semiring::Max ? "max" : "sum") << " shifted by " << c.shift;
  }
}

// Both the default run, whose kernels drop what weighs below 1e-5 of each message's largest
// weighted entry, and a run with the relative tolerance alone: each message checked against the
// reference, and the two runs' marginals within 1e-6 of each other (the bound; measured
// 3e-10) and log Z within 1e-6 (measured 4e-8).
TEST(LargeTree, SumProductAt24000StatesMatchesTheReference) {
  LargeTree pruned = make_large_tree();
  const auto r = pgm::tree_bp(pruned.mrf, {}, pgm::Semiring::Sum);
  check_run(pruned, r);
  EXPECT_TRUE(std::isfinite(r.log_z));
  // Every message took an accelerated kernel (auto picks by size: not the reference).
  EXPECT_EQ(r.kernels.count("reference"), 0u);

  LargeTree full = make_large_tree();
  pgm::TreeBPOptions relative_only;
  relative_only.messages.sum_absolute_tolerance = 0.0;
  const auto f = pgm::tree_bp(full.mrf, {}, pgm::Semiring::Sum, relative_only);
  check_run(full, f);
  double worst = 0.0;
  for (int v = 0; v < kVars; ++v)
    for (int x = 0; x < kStates; ++x)
      worst = std::max(worst, std::abs(r.beliefs[std::size_t(v)][std::size_t(x)] -
                                       f.beliefs[std::size_t(v)][std::size_t(x)]));
  EXPECT_LE(worst, 1e-6);
  EXPECT_NEAR(r.log_z, f.log_z, 1e-6);
}

TEST(LargeTree, MaxProductAt24000StatesMatchesTheReference) {
  LargeTree lt = make_large_tree();
  const auto r = pgm::tree_bp(lt.mrf, {}, pgm::Semiring::Max);
  check_run(lt, r);
  EXPECT_EQ(r.kernels.count("reference"), 0u);
  ASSERT_EQ(r.map.size(), std::size_t(kVars));
  // log_z under max is the score of the MAP assignment.
  const double score = lt.mrf.log_score(r.map);
  EXPECT_NEAR(score, r.log_z, kMaxRelTol * std::max(1.0, std::abs(r.log_z)));
  // Each MAP state maximises its max-marginal (ties allowed, to rounding).
  for (int v = 0; v < kVars; ++v) {
    const auto& b = r.beliefs[std::size_t(v)];
    const double top = *std::max_element(b.begin(), b.end());
    EXPECT_GE(b[std::size_t(r.map[std::size_t(v)])], top * (1.0 - kMaxRelTol)) << "variable " << v;
  }
}

}  // namespace
