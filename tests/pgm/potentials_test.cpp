#include "pgm/potentials.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>

#include "infer/log_kernels.hpp"
#include "pgm/error.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/tree_bp.hpp"

using namespace pgm;

namespace {

using Points = std::vector<DistancePotential::Point>;

// Max-product kernels evaluate the winning term with the very expression the reference uses, so
// they agree to rounding; 1e-9 relative (well inside the 1e-6 asked for) still catches a wrong
// argmax, which costs at least the spacing between neighbouring values.
constexpr double kMaxTol = 1e-9;
// Sum-product: the kernels promise out_exact + log(1 - tol) <= out <= out_exact; a different
// summation order adds rounding of about n * 1e-16.
constexpr double kRounding = 1e-9;

// Random points in the unit cube.
Points cube_points(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points p(static_cast<std::size_t>(n));
  for (auto& x : p) x = {u(rng), u(rng), u(rng)};
  return p;
}

// Points on a body: noisy cylinders for torso, legs and arms, and a head, 1.7 m tall.
Points body_points(int n, std::mt19937& rng) {
  struct Part {
    std::array<double, 3> base, axis;
    double length, radius;
  };
  const Part parts[] = {{{0.0, 0.0, 0.9}, {0, 0, 1}, 0.55, 0.15},  // torso
                        {{0.1, 0.0, 0.0}, {0, 0, 1}, 0.9, 0.07},   // legs
                        {{-0.1, 0.0, 0.0}, {0, 0, 1}, 0.9, 0.07},
                        {{0.17, 0.0, 1.4}, {1, 0, 0}, 0.6, 0.045},  // arms (T pose)
                        {{-0.17, 0.0, 1.4}, {-1, 0, 0}, 0.6, 0.045},
                        {{0.0, 0.0, 1.5}, {0, 0, 1}, 0.2, 0.09}};  // head
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.004);
  Points p(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Part& part = parts[i % 6];
    const double t = u(rng) * part.length, phi = 2 * std::numbers::pi * u(rng);
    // Two unit vectors orthogonal to the axis (the axes are coordinate axes).
    const std::array<double, 3> e1 =
        part.axis[2] != 0 ? std::array<double, 3>{1, 0, 0} : std::array<double, 3>{0, 1, 0};
    const std::array<double, 3> e2 =
        part.axis[2] != 0 ? std::array<double, 3>{0, 1, 0} : std::array<double, 3>{0, 0, 1};
    for (std::size_t a = 0; a < 3; ++a)
      p[i][a] = part.base[a] + t * part.axis[a] +
                part.radius * (std::cos(phi) * e1[a] + std::sin(phi) * e2[a]) + noise(rng);
  }
  return p;
}

const GaussianProfile kBody{0.3, 0.035};

// A normalised log message with a share of -inf entries (always at least one live entry).
std::vector<double> random_message(int n, std::mt19937& rng, double dead_share,
                                   double spread = 8.0) {
  std::uniform_real_distribution<double> u(-spread, 0.0), coin(0.0, 1.0);
  std::vector<double> m(static_cast<std::size_t>(n));
  for (auto& x : m) x = coin(rng) < dead_share ? -INFINITY : u(rng);
  m[rng() % m.size()] = 0.0;
  return m;
}

// A message peaked around one point, as BP produces once a neighbour is well localised.
std::vector<double> peaked_message(const Points& p, std::size_t centre, double width) {
  std::vector<double> m(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    double d2 = 0;
    for (std::size_t a = 0; a < 3; ++a) d2 += (p[i][a] - p[centre][a]) * (p[i][a] - p[centre][a]);
    m[i] = -d2 / (2 * width * width);
  }
  return m;
}

int n_src(const PairwisePotential& psi, Direction d) {
  return d == Direction::RowToCol ? psi.rows() : psi.cols();
}
int n_dst(const PairwisePotential& psi, Direction d) {
  return d == Direction::RowToCol ? psi.cols() : psi.rows();
}
double pair_value(const PairwisePotential& psi, Direction d, int s, int t) {
  return d == Direction::RowToCol ? psi.log_psi(s, t) : psi.log_psi(t, s);
}

std::vector<double> reference(const PairwisePotential& psi, Direction d, Semiring sr,
                              const std::vector<double>& in) {
  std::vector<double> out(std::size_t(n_dst(psi, d)));
  reference_message(psi, d, sr, in, out);
  return out;
}

void expect_max_matches(const std::vector<double>& ref, const std::vector<double>& out,
                        const char* what) {
  ASSERT_EQ(ref.size(), out.size());
  for (std::size_t t = 0; t < ref.size(); ++t) {
    if (ref[t] == -INFINITY) {
      EXPECT_EQ(out[t], -INFINITY) << what << " target " << t;
      continue;
    }
    EXPECT_NEAR(out[t], ref[t], kMaxTol * std::max(1.0, std::abs(ref[t])))
        << what << " target " << t;
  }
}

void expect_sum_matches(const std::vector<double>& ref, const std::vector<double>& out, double tol,
                        const char* what) {
  ASSERT_EQ(ref.size(), out.size());
  for (std::size_t t = 0; t < ref.size(); ++t) {
    if (ref[t] == -INFINITY) {
      EXPECT_EQ(out[t], -INFINITY) << what << " target " << t;
      continue;
    }
    const double slack = kRounding * std::max(1.0, std::abs(ref[t]));
    EXPECT_LE(out[t], ref[t] + slack) << what << " target " << t;
    EXPECT_GE(out[t], ref[t] + std::log1p(-tol) - slack) << what << " target " << t;
  }
}

// Reference answers for one pair of messages (rows -> cols and cols -> rows), computed once.
struct Expected {
  std::vector<double> in[2], max[2], sum[2];
};

Expected expected(const PairwisePotential& psi, std::vector<double> in_rows,
                  std::vector<double> in_cols) {
  Expected e;
  e.in[0] = std::move(in_rows);
  e.in[1] = std::move(in_cols);
  for (int k = 0; k < 2; ++k) {
    const Direction d = k == 0 ? Direction::RowToCol : Direction::ColToRow;
    e.max[k] = reference(psi, d, Semiring::Max, e.in[k]);
    e.sum[k] = reference(psi, d, Semiring::Sum, e.in[k]);
  }
  return e;
}

// Checks one kernel against the reference in both directions and semirings, and its argmax.
template <class Potential>
void check_kernel(const Potential& psi, MessageKernel kernel, const Expected& e,
                  double tol = 1e-6) {
  for (int k = 0; k < 2; ++k) {
    const Direction d = k == 0 ? Direction::RowToCol : Direction::ColToRow;
    const auto& in = e.in[k];
    ASSERT_EQ(int(in.size()), n_src(psi, d));
    const std::string what = std::string(to_string(kernel)) +
                             (k == 0 ? " rows->cols" : " cols->rows") + " tol " +
                             std::to_string(tol);
    MessageOptions opt;
    opt.kernel = kernel;
    opt.sum_tolerance = tol;
    std::vector<double> out(std::size_t(n_dst(psi, d)));
    EXPECT_EQ(psi.message(d, Semiring::Max, in, out, opt), kernel);
    expect_max_matches(e.max[k], out, (what + " max").c_str());
    EXPECT_EQ(psi.message(d, Semiring::Sum, in, out, opt), kernel);
    expect_sum_matches(e.sum[k], out, tol, (what + " sum").c_str());

    std::vector<int> arg(out.size());
    EXPECT_EQ(psi.max_message_with_argmax(d, in, out, arg, opt), kernel);
    expect_max_matches(e.max[k], out, (what + " argmax variant").c_str());
    for (std::size_t t = 0; t < out.size(); ++t) {
      if (e.max[k][t] == -INFINITY) {
        EXPECT_EQ(arg[t], -1);
        continue;
      }
      ASSERT_GE(arg[t], 0);
      ASSERT_LT(arg[t], n_src(psi, d));
      // The score at the argmax is the reference max (ties allowed).
      const double at = in[std::size_t(arg[t])] + pair_value(psi, d, arg[t], int(t));
      EXPECT_NEAR(at, e.max[k][t], kMaxTol * std::max(1.0, std::abs(e.max[k][t])))
          << what << " argmax of target " << t;
    }
  }
}

template <class Potential>
void check_kernel(const Potential& psi, MessageKernel kernel, std::vector<double> in_rows,
                  std::vector<double> in_cols, double tol = 1e-6) {
  check_kernel(psi, kernel, expected(psi, std::move(in_rows), std::move(in_cols)), tol);
}

void check_distance_kernels(const DistancePotential& psi, std::vector<double> in_rows,
                            std::vector<double> in_cols) {
  const Expected e = expected(psi, std::move(in_rows), std::move(in_cols));
  for (MessageKernel k : {MessageKernel::DenseSimd, MessageKernel::Spatial}) {
    SCOPED_TRACE(to_string(k));
    check_kernel(psi, k, e);
    check_kernel(psi, k, e, 0.0);  // tolerance 0: every term kept
  }
}

}  // namespace

// The vectorised exp of the sum kernels against std::exp over [-700, 0] (below, terms weigh less
// than 1e-304 of the max); 1e-12 relative is far inside the 1e-6 the sum kernels promise and far
// above double rounding.
TEST(RunSumExp, MatchesStdExp) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> wide(-700.0, 0.0), narrow(-1.0, 0.0);
  std::vector<double> v(3000);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = k % 2 ? wide(rng) : narrow(rng);
  v[0] = 0.0;
  v[1] = -700.0;
  for (std::size_t k = 0; k < v.size(); ++k)
    ASSERT_NEAR(detail::run_sum_exp(&v[k], 0.0, 1), std::exp(v[k]), 1e-12 * std::exp(v[k])) << v[k];
  double sum = 0.0;  // a shift m, and more terms than one vector
  for (double x : v) sum += std::exp(x);
  std::vector<double> shifted(v);
  for (double& x : shifted) x += 5.5;
  EXPECT_NEAR(detail::run_sum_exp(shifted.data(), 5.5, shifted.size()), sum, 1e-12 * sum);
  EXPECT_EQ(detail::run_sum_exp(shifted.data(), 5.5, 0), 0.0);
  const double dead = -INFINITY;  // a ruled-out source adds nothing
  EXPECT_EQ(detail::run_sum_exp(&dead, 0.0, 1), 0.0);
}

TEST(FunctionPotential, UsesTheReferenceKernelAndRefusesOthers) {
  const FunctionPotential psi(3, 4, [](int i, int j) { return -0.5 * (i - j) * (i - j); });
  EXPECT_EQ(psi.log_psi(2, 0), -2.0);
  const std::vector<double> in{0.0, -1.0, -INFINITY};
  std::vector<double> out(4);
  EXPECT_EQ(psi.message(Direction::RowToCol, Semiring::Max, in, out, {}), MessageKernel::Reference);
  // Closed form for target 3: max(0 - 4.5, -1 - 2) = -3.
  EXPECT_DOUBLE_EQ(out[3], -3.0);
  MessageOptions opt;
  opt.kernel = MessageKernel::Spatial;
  try {
    psi.message(Direction::RowToCol, Semiring::Max, in, out, opt);
    FAIL() << "no error";
  } catch (const UnsupportedError& e) {
    EXPECT_NE(std::string(e.what()).find("function"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spatial"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FunctionPotential(0, 2, [](int, int) { return 0.0; }), ModelError);
}

TEST(DistancePotential, LogPsiIsTheGaussianProfileOfTheDistance) {
  const DistancePotential psi({{0, 0, 0}, {1, 0, 0}}, {{0, 3, 4}}, GaussianProfile{4.0, 0.5});
  EXPECT_EQ(psi.rows(), 2);
  EXPECT_EQ(psi.cols(), 1);
  EXPECT_NEAR(psi.log_psi(0, 0), -(1.0) / (2 * 0.25), 1e-12);  // r = 5
  EXPECT_NEAR(psi.log_psi(1, 0), -std::pow(4.0 - std::sqrt(26.0), 2) / 0.5, 1e-12);
}

TEST(DistancePotential, KernelsMatchReferenceOnRandomPoints) {
  std::mt19937 rng(1);
  const DistancePotential psi(cube_points(300, rng), cube_points(257, rng),
                              GaussianProfile{0.4, 0.1});
  check_distance_kernels(psi, random_message(300, rng, 0.3), random_message(257, rng, 0.3));
}

TEST(DistancePotential, KernelsMatchReferenceOnBodyPoints) {
  std::mt19937 rng(2);
  const Points body = body_points(1000, rng);
  const DistancePotential psi(body, body, kBody);
  check_distance_kernels(psi, random_message(1000, rng, 0.2), random_message(1000, rng, 0.0, 2.0));
  // Peaked messages span hundreds of log units: the float pass must still find the true max.
  check_distance_kernels(psi, peaked_message(body, 10, 0.05), peaked_message(body, 700, 0.02));
}

TEST(DistancePotential, KernelsMatchReferenceOnDifferentBodySets) {
  std::mt19937 rng(3);
  const DistancePotential psi(body_points(2000, rng), body_points(600, rng), kBody);
  check_distance_kernels(psi, random_message(2000, rng, 0.5), random_message(600, rng, 0.1));
}

// Every source scores 0 up to a tie-break below 1e-5 at the first target, far below the float
// pass's rounding (~1e-3 here): only the exact re-check finds the true max.
TEST(DistancePotential, NearTiesAreResolvedExactly) {
  std::mt19937 rng(9);
  const Points body = body_points(800, rng);
  const Points targets = {body[3], body[400], {0.0, 0.0, 2.0}};
  const DistancePotential psi(body, targets, kBody);
  std::uniform_real_distribution<double> tiny(0.0, 1e-5);
  std::vector<double> in(body.size());
  for (std::size_t s = 0; s < in.size(); ++s) in[s] = -psi.log_psi(int(s), 0) + tiny(rng);
  check_distance_kernels(psi, in, random_message(3, rng, 0.0));
}

TEST(DistancePotential, DegenerateInputs) {
  std::mt19937 rng(4);
  Points dup = body_points(400, rng);
  for (std::size_t i = 0; i < 200; ++i) dup[i + 200] = dup[i];  // every point twice
  const DistancePotential duplicates(dup, dup, kBody);
  check_distance_kernels(duplicates, random_message(400, rng, 0.2), random_message(400, rng, 0.2));

  const Points same(350, {0.1, 0.2, 0.3});
  const DistancePotential all_equal(same, same, GaussianProfile{0.0, 0.1});
  check_distance_kernels(all_equal, random_message(350, rng, 0.1), random_message(350, rng, 0.1));

  const DistancePotential single(cube_points(1, rng), cube_points(1, rng), kBody);
  check_distance_kernels(single, {0.0}, {-3.0});
  const DistancePotential one_row(cube_points(1, rng), cube_points(500, rng), kBody);
  check_distance_kernels(one_row, {0.0}, random_message(500, rng, 0.3));

  // Hard evidence: one live source (the few-live path) and a few dozen (the indexed path).
  const Points body = body_points(1000, rng);
  const DistancePotential psi(body, body, kBody);
  std::vector<double> one(1000, -INFINITY), some(1000, -INFINITY);
  one[17] = 0.0;
  for (int k = 0; k < 40; ++k) some[std::size_t(k * 25)] = -0.1 * k;
  check_distance_kernels(psi, one, some);

  // Nothing live: all -inf.
  const std::vector<double> dead(1000, -INFINITY);
  for (MessageKernel k : {MessageKernel::DenseSimd, MessageKernel::Spatial})
    for (Semiring sr : {Semiring::Max, Semiring::Sum}) {
      MessageOptions opt;
      opt.kernel = k;
      std::vector<double> out(1000, 0.0);
      psi.message(Direction::RowToCol, sr, dead, out, opt);
      for (double v : out) ASSERT_EQ(v, -INFINITY);
    }
}

// Messages as BP produces them for markers (a Gaussian unary around one point, sigma 50 mm) on
// enough body points to use many target groups and runs of the spatial kernel, at a short, a
// typical and a long preferred distance: exact against the reference, both ways.
TEST(DistancePotential, SpatialMatchesReferenceOnGaussianUnaries) {
  std::mt19937 rng(12);
  const Points body = body_points(2000, rng);
  for (double a : {0.0, 0.3, 1.2}) {
    SCOPED_TRACE(a);
    const DistancePotential psi(body, body, GaussianProfile{a, 0.035});
    const Expected e =
        expected(psi, peaked_message(body, 17, 0.05), peaked_message(body, 1500, 0.05));
    check_kernel(psi, MessageKernel::Spatial, e);
  }
}

// With an absolute tolerance and target weights (what the receiver multiplies each entry by),
// the spatial kernel may drop what weighs little: in linear terms, at every target,
//     exp(w_t) (exact_t - out_t) <= tol exp(w_t) exact_t + abs max exp(w) exact,
// out_t never above exact_t, a target of weight -inf left at -inf or its value. Checked at every
// target against the reference, for weights peaked like a neighbour's belief and for none; the
// answer is the same on one thread and two, and it does skip work (some entries move).
TEST(DistancePotential, SpatialSumKeepsTheWeightedAbsoluteGuarantee) {
  std::mt19937 rng(21);
  const Points body = body_points(2500, rng);
  const DistancePotential psi(body, body, kBody);
  const std::vector<double> in = peaked_message(body, 17, 0.05);
  const auto exact = reference(psi, Direction::RowToCol, Semiring::Sum, in);
  std::vector<double> peaked = peaked_message(body, 900, 0.08);
  for (std::size_t t = 0; t < peaked.size(); t += 7) peaked[t] = -INFINITY;
  const double tol = 1e-6, abs_tol = 1e-6;
  const std::vector<double>* weightings[] = {&peaked, nullptr};
  for (const std::vector<double>* w : weightings) {
    SCOPED_TRACE(w ? "peaked weights" : "no weights");
    MessageOptions opt;
    opt.kernel = MessageKernel::Spatial;
    opt.sum_tolerance = tol;
    opt.sum_absolute_tolerance = abs_tol;
    if (w) opt.target_weights = *w;
    auto weight = [&](std::size_t t) { return w ? (*w)[t] : 0.0; };
    double top = -INFINITY;  // the largest weighted exact entry
    for (std::size_t t = 0; t < exact.size(); ++t) top = std::max(top, weight(t) + exact[t]);
    std::vector<double> out(body.size());
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    psi.message(Direction::RowToCol, Semiring::Sum, in, out, opt);
    std::vector<double> two(body.size());
    omp_set_num_threads(2);
    psi.message(Direction::RowToCol, Semiring::Sum, in, two, opt);
    omp_set_num_threads(threads);
    EXPECT_EQ(out, two);
    std::size_t moved = 0;
    for (std::size_t t = 0; t < out.size(); ++t) {
      const double slack = kRounding * std::max(1.0, std::abs(exact[t]));
      EXPECT_LE(out[t], exact[t] + slack) << "target " << t;
      if (weight(t) == -INFINITY) continue;
      // exp(out - exact) >= 1 - tol - abs exp(top - w - exact), up to rounding.
      const double allowed = tol + abs_tol * std::exp(top - weight(t) - exact[t]);
      if (allowed < 1.0) {
        EXPECT_GE(out[t], exact[t] + std::log1p(-allowed) - slack) << "target " << t;
      }
      if (out[t] < exact[t] + std::log1p(-tol) - slack) ++moved;
    }
    EXPECT_GT(moved, 0u) << "nothing was dropped: the test would not see a wrong floor";
  }
  // Weights of the wrong length, NaN or +inf, and a negative tolerance are refused.
  MessageOptions bad;
  bad.sum_absolute_tolerance = 1e-6;
  std::vector<double> out(body.size()), short_weights(10, 0.0), nan_weights(body.size(), 0.0);
  nan_weights[3] = NAN;
  for (const std::vector<double>* w : {&short_weights, &nan_weights}) {
    bad.target_weights = *w;
    EXPECT_THROW(psi.message(Direction::RowToCol, Semiring::Sum, in, out, bad), ModelError);
  }
  bad.target_weights = {};
  bad.sum_absolute_tolerance = -1.0;
  EXPECT_THROW(psi.message(Direction::RowToCol, Semiring::Sum, in, out, bad), ModelError);
}

// Inputs that defeat the kernel's smooth-message bounds: only a small patch live (leaves partly
// dead), values so large that fitting a plane to them overflows, points on a line and on a plane
// (flat leaf frames), and targets on top of sources (distance 0).
TEST(DistancePotential, SpatialMatchesReferenceOnHostileInputs) {
  std::mt19937 rng(13);
  const Points body = body_points(1500, rng);
  const DistancePotential psi(body, body, kBody);
  std::vector<double> patch = peaked_message(body, 40, 0.05);
  for (double& v : patch)
    if (v < -2.0) v = -INFINITY;
  std::vector<double> huge = random_message(1500, rng, 0.1);
  for (double& v : huge) v *= 1e290;
  check_kernel(psi, MessageKernel::Spatial, patch, huge);

  Points line(700), plane(700);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < line.size(); ++i) {
    line[i] = {u(rng), 0.5, 0.5};
    plane[i] = {u(rng), u(rng), 0.25};
  }
  const DistancePotential flat(line, plane, GaussianProfile{0.2, 0.05});
  check_kernel(flat, MessageKernel::Spatial, peaked_message(line, 3, 0.1),
               peaked_message(plane, 5, 0.1));
  const DistancePotential same(plane, plane, GaussianProfile{0.0, 0.02});
  check_kernel(same, MessageKernel::Spatial, peaked_message(plane, 9, 0.1),
               random_message(700, rng, 0.5));
}

// The argmax of the spatial kernel (ties included) does not depend on the number of threads.
TEST(DistancePotential, SpatialArgmaxDoesNotDependOnThreadCount) {
  std::mt19937 rng(14);
  Points body = body_points(1600, rng);
  for (std::size_t i = 0; i < 400; ++i) body[i + 400] = body[i];  // tied sources
  const DistancePotential psi(body, body, kBody);
  const auto in = peaked_message(body, 100, 0.05);
  const int threads = omp_get_max_threads();
  std::vector<double> out1(body.size()), out2(body.size());
  std::vector<int> arg1(body.size()), arg2(body.size());
  omp_set_num_threads(1);
  psi.max_message_with_argmax(Direction::RowToCol, in, out1, arg1, {});
  omp_set_num_threads(2);
  psi.max_message_with_argmax(Direction::RowToCol, in, out2, arg2, {});
  omp_set_num_threads(threads);
  EXPECT_EQ(out1, out2);
  EXPECT_EQ(arg1, arg2);
}

TEST(Potentials, MaxLogPsiBoundsEveryPair) {
  std::mt19937 rng(15);
  const DistancePotential distance(cube_points(30, rng), cube_points(20, rng), kBody);
  const SeparablePotential separable({0.1, 0.2}, {0.3, 0.0}, kBody);
  const TablePotential table(2, 2, {-1.0, 0.5, -INFINITY, 0.25});
  const FunctionPotential function(2, 2, [](int, int) { return 3.0; });
  EXPECT_EQ(table.max_log_psi(), 0.5);
  EXPECT_EQ(function.max_log_psi(), INFINITY);  // unknown
  for (const PairwisePotential* p :
       std::initializer_list<const PairwisePotential*>{&distance, &separable, &table})
    for (int i = 0; i < p->rows(); ++i)
      for (int j = 0; j < p->cols(); ++j)
        EXPECT_LE(p->log_psi(i, j), p->max_log_psi()) << p->name();
  EXPECT_EQ(distance.max_log_psi(), 0.0);
  EXPECT_EQ(separable.max_log_psi(), 0.0);
}

TEST(DistancePotential, AutoPicksByTypeAndSize) {
  std::mt19937 rng(5);
  const DistancePotential small(cube_points(50, rng), cube_points(400, rng), kBody);
  std::vector<double> out_big(400), out_small(50);
  EXPECT_EQ(
      small.message(Direction::RowToCol, Semiring::Max, std::vector<double>(50, 0.0), out_big, {}),
      MessageKernel::DenseSimd);
  EXPECT_EQ(small.message(Direction::ColToRow, Semiring::Max, std::vector<double>(400, 0.0),
                          out_small, {}),
            MessageKernel::Spatial);
  MessageOptions opt;
  opt.kernel = MessageKernel::Reference;
  EXPECT_EQ(
      small.message(Direction::RowToCol, Semiring::Sum, std::vector<double>(50, 0.0), out_big, opt),
      MessageKernel::Reference);
  opt.kernel = MessageKernel::Separable;
  EXPECT_THROW(
      small.message(Direction::RowToCol, Semiring::Sum, std::vector<double>(50, 0.0), out_big, opt),
      UnsupportedError);
}

TEST(DistancePotential, RejectsBadInput) {
  EXPECT_THROW(DistancePotential({{0, 0, NAN}}, {{0, 0, 0}}, kBody), ModelError);
  EXPECT_THROW(DistancePotential({}, {{0, 0, 0}}, kBody), ModelError);
  EXPECT_THROW(DistancePotential({{0, 0, 0}}, {{0, 0, 0}}, GaussianProfile{0.3, 0.0}), ModelError);
  const DistancePotential psi({{0, 0, 0}}, {{0, 0, 0}, {1, 1, 1}}, kBody);
  std::vector<double> out(3);
  EXPECT_THROW(psi.message(Direction::RowToCol, Semiring::Max, std::vector<double>{0.0}, out, {}),
               ModelError);
}

TEST(DistancePotential, ResultsDoNotDependOnThreadCount) {
  std::mt19937 rng(6);
  const Points body = body_points(1200, rng);
  const DistancePotential psi(body, body, kBody);
  const auto in = random_message(1200, rng, 0.2);
  const int threads = omp_get_max_threads();
  for (MessageKernel k : {MessageKernel::DenseSimd, MessageKernel::Spatial})
    for (Semiring sr : {Semiring::Max, Semiring::Sum}) {
      MessageOptions opt;
      opt.kernel = k;
      std::vector<double> one(1200), two(1200);
      omp_set_num_threads(1);
      psi.message(Direction::RowToCol, sr, in, one, opt);
      omp_set_num_threads(2);
      psi.message(Direction::RowToCol, sr, in, two, opt);
      EXPECT_EQ(one, two) << to_string(k);
    }
  omp_set_num_threads(threads);
}

TEST(SeparablePotential, MatchesReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.5);
  std::vector<double> g(900), h(700);
  for (auto& x : g) x = u(rng);
  for (auto& x : h) x = u(rng);
  for (std::size_t i = 0; i < 100; ++i) g[i + 100] = g[i];  // duplicate positions
  const SeparablePotential psi(g, h, kBody);
  EXPECT_DOUBLE_EQ(psi.log_psi(3, 5), kBody(g[3] + h[5]));
  for (double tol : {1e-6, 0.0}) {
    check_kernel(psi, MessageKernel::Separable, random_message(900, rng, 0.3),
                 random_message(700, rng, 0.3), tol);
    check_kernel(psi, MessageKernel::Separable, random_message(900, rng, 0.0, 300.0),
                 random_message(700, rng, 0.0, 0.5), tol);
  }
  // Degenerate: one state, all equal values, one live source, nothing live.
  const SeparablePotential one(std::vector<double>{0.1}, h, kBody);
  check_kernel(one, MessageKernel::Separable, {0.0}, random_message(700, rng, 0.2));
  const SeparablePotential flat(std::vector<double>(300, 0.2), std::vector<double>(200, 0.1),
                                kBody);
  std::vector<double> single_live(300, -INFINITY);
  single_live[42] = -1.0;
  check_kernel(flat, MessageKernel::Separable, single_live, random_message(200, rng, 0.5));
  std::vector<double> out(700);
  psi.message(Direction::RowToCol, Semiring::Sum, std::vector<double>(900, -INFINITY), out, {});
  for (double v : out) EXPECT_EQ(v, -INFINITY);
}

TEST(SeparablePotential, KernelChoice) {
  const SeparablePotential psi({0.0, 0.1}, {0.2, 0.3, 0.4}, kBody);
  std::vector<double> out(3);
  const std::vector<double> in{0.0, -1.0};
  EXPECT_EQ(psi.message(Direction::RowToCol, Semiring::Max, in, out, {}), MessageKernel::Separable);
  MessageOptions opt;
  opt.kernel = MessageKernel::Spatial;
  EXPECT_THROW(psi.message(Direction::RowToCol, Semiring::Max, in, out, opt), UnsupportedError);
  opt.kernel = MessageKernel::Reference;
  EXPECT_EQ(psi.message(Direction::RowToCol, Semiring::Max, in, out, opt),
            MessageKernel::Reference);
  EXPECT_THROW(SeparablePotential({}, {0.1}, kBody), ModelError);
  EXPECT_THROW(SeparablePotential({INFINITY}, {0.1}, kBody), ModelError);
}

// Tree BP on a chain of markers: every kernel gives the reference kernel's answer.
void expect_same_bp(const PairwiseMRF& mrf, std::initializer_list<MessageKernel> kernels) {
  Evidence ev;
  ev.observe(0, 5);
  for (Semiring sr : {Semiring::Sum, Semiring::Max}) {
    TreeBPOptions ref_opt;
    ref_opt.messages.kernel = MessageKernel::Reference;
    const InferenceResult ref = tree_bp(mrf, ev, sr, ref_opt);
    for (MessageKernel k : kernels) {
      SCOPED_TRACE(to_string(k));
      TreeBPOptions opt;
      opt.messages.kernel = k;
      opt.messages.sum_absolute_tolerance = 0.0;
      const InferenceResult got = tree_bp(mrf, ev, sr, opt);
      ASSERT_EQ(got.beliefs.size(), ref.beliefs.size());
      // Each sum message is within 1e-6 relative of exact; over a 5-chain beliefs move by a few
      // 1e-6 relative at most. Max-product is exact, so 1e-5 is loose there.
      for (std::size_t v = 0; v < ref.beliefs.size(); ++v)
        for (std::size_t s = 0; s < ref.beliefs[v].size(); ++s)
          ASSERT_NEAR(got.beliefs[v][s], ref.beliefs[v][s], 1e-5 * ref.beliefs[v][s] + 1e-12)
              << "variable " << v << " state " << s;
      EXPECT_NEAR(got.log_z, ref.log_z, 1e-5);
      if (sr == Semiring::Max) {
        EXPECT_EQ(got.map, ref.map);
      }
      // The default also drops what weighs below 1e-5 of each message's largest weighted entry:
      // every marginal within 1e-6 of the reference's (the bound), and log Z too.
      TreeBPOptions pruned;
      pruned.messages.kernel = k;
      const InferenceResult p = tree_bp(mrf, ev, sr, pruned);
      double worst = 0.0;
      for (std::size_t v = 0; v < ref.beliefs.size(); ++v)
        for (std::size_t s = 0; s < ref.beliefs[v].size(); ++s)
          worst = std::max(worst, std::abs(p.beliefs[v][s] - ref.beliefs[v][s]));
      EXPECT_LE(worst, 1e-6);
      EXPECT_NEAR(p.log_z, ref.log_z, 1e-5);
    }
  }
}

TEST(Potentials, TreeBPOnAChainIsTheSameWithEveryKernel) {
  std::mt19937 rng(8);
  const int n = 400;
  const Points body = body_points(n, rng);
  auto distance = std::make_shared<DistancePotential>(body, body, kBody);
  std::vector<double> g(static_cast<std::size_t>(n)), h(static_cast<std::size_t>(n));
  std::uniform_real_distribution<double> u(0.0, 0.4);
  for (auto& x : g) x = u(rng);
  for (auto& x : h) x = u(rng);
  auto separable = std::make_shared<SeparablePotential>(g, h, kBody);
  PairwiseMRF distances(std::vector<int>(5, n)), separables(std::vector<int>(5, n));
  for (int v = 0; v < 5; ++v) {
    distances.set_unary(v, peaked_message(body, std::size_t(v * 37), 0.3));
    separables.set_unary(v, peaked_message(body, std::size_t(v * 37), 0.3));
  }
  for (int v = 0; v < 4; ++v) {
    distances.add_edge(v, v + 1, distance);
    separables.add_edge(v, v + 1, separable);
  }
  expect_same_bp(distances,
                 {MessageKernel::Auto, MessageKernel::DenseSimd, MessageKernel::Spatial});
  expect_same_bp(separables, {MessageKernel::Auto, MessageKernel::Separable});
}
