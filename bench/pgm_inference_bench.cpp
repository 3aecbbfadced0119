// Benchmarks of the inference algorithms (issue 2): tree BP on a 41-node tree with dense table
// potentials, loopy BP on a 100 x 100 Ising grid, and the junction tree on the shared Grids
// instances. Run: build/bench/pgm_bench --benchmark_filter='TreeBPTable|Loopy|JunctionTree'

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "pgm/build.hpp"
#include "pgm/infer/junction_tree.hpp"
#include "pgm/infer/loopy_bp.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/io/uai.hpp"

namespace {

std::vector<double> random_logs(std::size_t n, std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  std::vector<double> v(n);
  for (auto& x : v) x = g(rng);
  return v;
}

// 41 variables with N states on a random tree, one N x N table shared by every edge (as a
// library user would share one function between edges), random unaries.
pgm::PairwiseMRF tree_model(int n_states) {
  std::mt19937 rng(41);
  const int n = 41;
  pgm::PairwiseMRF m(std::vector<int>(n, n_states));
  for (int v = 0; v < n; ++v) m.set_unary(v, random_logs(std::size_t(n_states), rng, 1.0));
  auto psi = std::make_shared<pgm::TablePotential>(
      n_states, n_states, random_logs(std::size_t(n_states) * std::size_t(n_states), rng, 1.0));
  for (int v = 1; v < n; ++v) m.add_edge(int(rng() % unsigned(v)), v, psi);
  return m;
}

void BM_TreeBPTable(benchmark::State& state) {
  const auto semiring = state.range(0) ? pgm::Semiring::Max : pgm::Semiring::Sum;
  const int n_states = int(state.range(1));
  const auto m = tree_model(n_states);
  for (auto _ : state) benchmark::DoNotOptimize(pgm::tree_bp(m, {}, semiring).log_z);
  // Two messages per edge, N^2 entries each.
  state.counters["entries/s"] = benchmark::Counter(2.0 * 40 * double(n_states) * n_states,
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_TreeBPTable)
    ->ArgNames({"max", "N"})
    ->ArgsProduct({{0, 1}, {500, 2000}})
    ->Unit(benchmark::kMillisecond);

pgm::PairwiseMRF ising(int side, double coupling) {
  std::mt19937 rng(100);
  pgm::PairwiseMRF m(std::vector<int>(std::size_t(side * side), 2));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int v = 0; v < side * side; ++v) {
    const double h = 0.3 * u(rng);
    m.set_unary(v, {h, -h});
  }
  for (auto [a, b] : pgm::grid_edges(side, side)) {
    const double j = coupling * u(rng);
    m.add_edge(a, b,
               std::make_shared<pgm::TablePotential>(2, 2, std::vector<double>{j, -j, -j, j}));
  }
  return m;
}

void BM_LoopyIsing100(benchmark::State& state) {
  const auto m = ising(100, 0.4);
  pgm::LoopyBPOptions o;
  o.schedule = state.range(0) ? pgm::LoopySchedule::Residual : pgm::LoopySchedule::Flooding;
  o.tolerance = 1e-6;
  o.max_iterations = 500;
  std::size_t iterations = 0;
  bool converged = false;
  for (auto _ : state) {
    const auto r = pgm::loopy_bp(m, {}, pgm::Semiring::Sum, o);
    iterations = r.iterations;
    converged = r.converged;
  }
  state.counters["iterations"] = double(iterations);
  state.counters["converged"] = converged ? 1 : 0;
}
BENCHMARK(BM_LoopyIsing100)->ArgName("residual")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

std::filesystem::path uai_instance(const std::string& name) {
  return std::filesystem::path(PGMREG_SOURCE_DIR) / ".." / "shared" / "data" / "uai" / "uai2014" /
         name;
}

void BM_JunctionTree(benchmark::State& state, const std::string& name, pgm::Semiring semiring) {
  const auto path = uai_instance(name);
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path.string()).c_str());
    return;
  }
  const auto model = pgm::read_uai_model(path);
  const auto plan = pgm::plan_junction_tree(model.graph, {});
  for (auto _ : state)
    benchmark::DoNotOptimize(pgm::junction_tree(model.graph, {}, semiring).log_z);
  state.counters["width"] = double(plan.width);
  state.counters["clique_entries"] = double(plan.largest_clique_states);
}
BENCHMARK_CAPTURE(BM_JunctionTree, Grids_11_sum, std::string("Grids_11.uai"), pgm::Semiring::Sum)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_JunctionTree, Grids_12_sum, std::string("Grids_12.uai"), pgm::Semiring::Sum)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_JunctionTree, Grids_14_sum, std::string("Grids_14.uai"), pgm::Semiring::Sum)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_JunctionTree, Grids_11_max, std::string("Grids_11.uai"), pgm::Semiring::Max)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
