// Benchmarks of message passing between N-state variables with computed potentials (issue 3):
// one message per kernel (BM_Message), a full tree BP on the 41 CMU markers (BM_TreeBP), and the
// machine's bounds for a dense message (BM_Bound). States are vertices of the project's generated
// body, so the spatial kernels see the point layout a registration sees. See bench/README.md.
// Run: build/bench/pgm_bench --benchmark_filter='BM_(Message|TreeBP|Bound)/'

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pgm/build.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"
#include "registration/synth.hpp"

namespace {

using Point = pgm::DistancePotential::Point;

constexpr int kMaxStates = 24000;
// Scales of the seed paper's potentials, as fractions of the body height: eq. 2's delta (its
// section 4) and a width for eq. 1's unary (the paper leaves sigma open).
constexpr double kDeltaPerHeight = 0.02;
constexpr double kSigmaPerHeight = 0.03;

double distance(const Point& p, const Point& q) {
  const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The generated body, reduced to what the benchmarks need.
struct BodySample {
  double height = 0.0;
  std::vector<Point> vertices;  // every template vertex, in mesh order
  std::vector<int> shuffled;    // a fixed permutation of the vertex indices
  std::vector<std::string> marker_names;
  std::vector<Point> markers;  // the true vertex position of each marker

  const Point& marker(const std::string& name) const {
    const auto it = std::find(marker_names.begin(), marker_names.end(), name);
    if (it == marker_names.end()) throw std::runtime_error("no marker " + name);
    return markers[std::size_t(it - marker_names.begin())];
  }

  // N states: the first N vertices of the fixed permutation, back in mesh order (a mesh's
  // vertex order has the locality a real one has). Smaller N are subsets of larger ones.
  std::vector<Point> states(int n) const {
    std::vector<int> pick(shuffled.begin(), shuffled.begin() + n);
    std::sort(pick.begin(), pick.end());
    std::vector<Point> out;
    out.reserve(pick.size());
    for (int v : pick) out.push_back(vertices[std::size_t(v)]);
    return out;
  }
};

BodySample make_body_sample() {
  registration::synth::BodyOptions options;
  options.target_vertices = kMaxStates + kMaxStates / 10;  // the count is only within a few %
  const auto body = registration::synth::make_body(options);
  BodySample s;
  s.height = body.height;
  const auto& V = body.mesh.V;
  if (V.rows() < kMaxStates) throw std::runtime_error("the generated body has too few vertices");
  for (Eigen::Index v = 0; v < V.rows(); ++v) s.vertices.push_back({V(v, 0), V(v, 1), V(v, 2)});
  s.shuffled.resize(s.vertices.size());
  std::iota(s.shuffled.begin(), s.shuffled.end(), 0);
  std::mt19937 rng(2024);
  std::shuffle(s.shuffled.begin(), s.shuffled.end(), rng);
  for (const auto& name : registration::synth::cmu41_marker_names()) {
    s.marker_names.push_back(name);
    s.markers.push_back(s.vertices[std::size_t(body.marker_vertex.at(name))]);
  }
  return s;
}

// Built once: generating the body takes seconds, and every benchmark reads the same one.
const BodySample& body() {
  static const BodySample sample = make_body_sample();
  return sample;
}

// The seed paper's eq. 1 in log space: -d_i^2 / (2 sigma^2), d_i the distance to `centre`.
std::vector<double> gaussian_unary(const std::vector<Point>& points, const Point& centre,
                                   double sigma) {
  std::vector<double> u(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = distance(points[i], centre);
    u[i] = -d * d / (2.0 * sigma * sigma);
  }
  return u;
}

const char* semiring_name(pgm::Semiring s) {
  return s == pgm::Semiring::Sum ? "sum" : "max";
}

void set_entries_rate(benchmark::State& state, double entries_per_iteration) {
  state.counters["entries_per_s"] =
      benchmark::Counter(entries_per_iteration, benchmark::Counter::kIsIterationInvariantRate);
}

// ---- BM_Message: one message from marker LKNE's variable to LANK's ------------------------------

std::shared_ptr<const pgm::PairwisePotential> message_potential(pgm::MessageKernel kernel,
                                                                const std::vector<Point>& points) {
  const BodySample& b = body();
  const Point &from = b.marker("LKNE"), &to = b.marker("LANK");
  const double delta = kDeltaPerHeight * b.height;
  if (kernel == pgm::MessageKernel::Separable) {
    // A path through a junction w (the shin marker): g_i = |p_i - w|, h_j = |q_j - w|, and the
    // preferred length is that of the markers' own path.
    const Point& w = b.marker("LSHN");
    std::vector<double> g, h;
    for (const Point& p : points) g.push_back(distance(p, w));
    h = g;
    const pgm::GaussianProfile f{distance(from, w) + distance(w, to), delta};
    return std::make_shared<pgm::SeparablePotential>(std::move(g), std::move(h), f);
  }
  auto psi = std::make_shared<pgm::DistancePotential>(
      points, points, pgm::GaussianProfile{distance(from, to), delta});
  if (kernel != pgm::MessageKernel::DenseTable) return psi;
  // The stored table a general library would build: the same values, N^2 doubles.
  const auto n = std::size_t(points.size());
  std::vector<double> table(n * n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) table[i * n + j] = psi->log_psi(int(i), int(j));
  return std::make_shared<pgm::TablePotential>(int(n), int(n), std::move(table));
}

void BM_Message(benchmark::State& state, pgm::Semiring semiring, pgm::MessageKernel kernel, int n) {
  const BodySample& b = body();
  const auto points = b.states(n);
  const auto psi = message_potential(kernel, points);
  const auto in = gaussian_unary(points, b.marker("LKNE"), kSigmaPerHeight * b.height);
  std::vector<double> out(points.size());
  pgm::MessageOptions options;
  // The table potential's own kernel is the dense table; the others are asked for by name.
  options.kernel = kernel == pgm::MessageKernel::DenseTable ? pgm::MessageKernel::Auto : kernel;
  for (auto _ : state) {
    const auto ran = psi->message(pgm::Direction::RowToCol, semiring, in, out, options);
    if (ran != kernel) {
      state.SkipWithError((std::string("kernel ran: ") + pgm::to_string(ran)).c_str());
      break;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_entries_rate(state, double(n) * double(n));
}

// ---- BM_TreeBP: the 41 CMU markers on their minimum spanning tree
// --------------------------------

pgm::PairwiseMRF marker_tree_model(int n) {
  const BodySample& b = body();
  const auto points = b.states(n);
  const int m = int(b.markers.size());
  std::vector<double> w(std::size_t(m) * std::size_t(m), 0.0);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      w[std::size_t(i * m + j)] = distance(b.markers[std::size_t(i)], b.markers[std::size_t(j)]);
  const int clav =
      int(std::find(b.marker_names.begin(), b.marker_names.end(), "CLAV") - b.marker_names.begin());
  const auto tree = pgm::minimum_spanning_tree(m, w, clav);
  const double delta = kDeltaPerHeight * b.height;
  auto mrf = pgm::make_pairwise_mrf(
      std::vector<int>(std::size_t(m), n), tree.edges,
      [&](int u, int v) -> std::shared_ptr<const pgm::PairwisePotential> {
        const double a = distance(b.markers[std::size_t(u)], b.markers[std::size_t(v)]);
        return std::make_shared<pgm::DistancePotential>(points, points,
                                                        pgm::GaussianProfile{a, delta});
      });
  for (int v = 0; v < m; ++v)
    mrf.set_unary(v, gaussian_unary(points, b.markers[std::size_t(v)], kSigmaPerHeight * b.height));
  return mrf;
}

// `relative_only`: without the default absolute tolerance (tree_bp.hpp), as before issue 13's
// weighted pruning: the baseline the default is measured against in the same run.
void BM_TreeBP(benchmark::State& state, pgm::Semiring semiring, pgm::MessageKernel kernel, int n,
               bool relative_only = false) {
  const BodySample& b = body();
  const auto mrf = marker_tree_model(n);
  pgm::TreeBPOptions options;
  options.messages.kernel = kernel;
  if (relative_only) options.messages.sum_absolute_tolerance = 0.0;
  options.root =
      int(std::find(b.marker_names.begin(), b.marker_names.end(), "CLAV") - b.marker_names.begin());
  std::string ran;
  for (auto _ : state) {
    const auto r = pgm::tree_bp(mrf, {}, semiring, options);
    benchmark::DoNotOptimize(r.log_z);
    ran.clear();
    for (const auto& [name, count] : r.kernels) ran += name + ":" + std::to_string(count) + " ";
  }
  state.SetLabel(ran);  // which kernels the messages used (auto picks per edge)
  // Two messages per edge, N^2 entries each.
  set_entries_rate(state, 2.0 * double(mrf.num_edges()) * double(n) * double(n));
}

// ---- BM_Bound: what a dense message can cost at best on this machine ----------------------------

// Reads an N x N float array: the least a message over a stored dense float table costs.
void BM_Bound_memory_stream(benchmark::State& state, int n) {
  const std::size_t entries = std::size_t(n) * std::size_t(n);
  // Not value-initialised: each thread first-touches its own part, as the reads will.
  std::unique_ptr<float[]> table(new float[entries]);
  float* data = table.get();
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < entries; ++k) data[k] = float(k & 1023u) * 1e-3f;
  for (auto _ : state) {
    double total = 0.0;
#pragma omp parallel for simd schedule(static) reduction(+ : total)
    for (std::size_t k = 0; k < entries; ++k) total += data[k];
    benchmark::DoNotOptimize(total);
  }
  set_entries_rate(state, double(entries));
  state.counters["bytes_per_s"] = benchmark::Counter(double(entries * sizeof(float)),
                                                     benchmark::Counter::kIsIterationInvariantRate,
                                                     benchmark::Counter::OneK::kIs1024);
}

struct FloatPoints {
  std::vector<float> x, y, z;
  explicit FloatPoints(const std::vector<Point>& points) {
    for (const Point& p : points) {
      x.push_back(float(p[0]));
      y.push_back(float(p[1]));
      z.push_back(float(p[2]));
    }
  }
};

// max over s of in[s] - (a - |p_s - q|)^2 c, written plainly so the compiler vectorises it (this
// file is compiled with -fno-math-errno, which GCC needs to vectorise sqrt). Always inlined, so
// each caller below compiles it for its own instruction set.
__attribute__((always_inline)) inline float plain_max(const FloatPoints& src, const float* in,
                                                      float qx, float qy, float qz, float a,
                                                      float c) {
  const int n = int(src.x.size());
  const float *x = src.x.data(), *y = src.y.data(), *z = src.z.data();
  float m = -std::numeric_limits<float>::infinity();
#pragma omp simd reduction(max : m)
  for (int s = 0; s < n; ++s) {
    const float dx = x[s] - qx, dy = y[s] - qy, dz = z[s] - qz;
    const float d = a - std::sqrt(dx * dx + dy * dy + dz * dz);
    const float v = in[s] - d * d * c;
    m = v > m ? v : m;
  }
  return m;
}

// The instruction sets of the bound: the project's baseline x86-64 build (SSE2, 4 floats), and
// AVX2 + FMA (8) and AVX-512 (16), which the CPU may have and a kernel may dispatch to.
enum class Isa { Baseline, Avx2, Avx512 };

// out[t] = plain_max(q_t) for every target, OpenMP over targets.
using PlainMessage = void (*)(const FloatPoints&, const float*, float, float, std::span<float>);

void plain_message_baseline(const FloatPoints& p, const float* in, float a, float c,
                            std::span<float> out) {
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < out.size(); ++t)
    out[t] = plain_max(p, in, p.x[t], p.y[t], p.z[t], a, c);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define PGMREG_BENCH_X86_ISAS 1
__attribute__((target("avx2,fma"))) void plain_message_avx2(const FloatPoints& p, const float* in,
                                                            float a, float c,
                                                            std::span<float> out) {
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < out.size(); ++t)
    out[t] = plain_max(p, in, p.x[t], p.y[t], p.z[t], a, c);
}
__attribute__((target("avx512f,avx512dq,avx512vl,fma"))) void plain_message_avx512(
    const FloatPoints& p, const float* in, float a, float c, std::span<float> out) {
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < out.size(); ++t)
    out[t] = plain_max(p, in, p.x[t], p.y[t], p.z[t], a, c);
}
#endif

// The compiler's plain vectorised loop as a max-product message: the compute rate of a dense
// kernel that prunes nothing.
void BM_Bound_vector_loop(benchmark::State& state, int n, Isa isa) {
  PlainMessage run = plain_message_baseline;
#ifdef PGMREG_BENCH_X86_ISAS
  if (isa == Isa::Avx2) run = __builtin_cpu_supports("avx2") ? plain_message_avx2 : nullptr;
  if (isa == Isa::Avx512) run = __builtin_cpu_supports("avx512f") ? plain_message_avx512 : nullptr;
#else
  if (isa != Isa::Baseline) run = nullptr;
#endif
  if (!run) {
    state.SkipWithError("this CPU or build lacks the instruction set");
    return;
  }
  const BodySample& b = body();
  const auto points = b.states(n);
  const FloatPoints pts(points);
  const auto unary = gaussian_unary(points, b.marker("LKNE"), kSigmaPerHeight * b.height);
  const std::vector<float> in(unary.begin(), unary.end());
  const double delta = kDeltaPerHeight * b.height;
  const float a = float(distance(b.marker("LKNE"), b.marker("LANK")));
  const float c = float(1.0 / (2.0 * delta * delta));
  std::vector<float> out(points.size());
  for (auto _ : state) {
    run(pts, in.data(), a, c, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_entries_rate(state, double(n) * double(n));
}

// ---- Registration ------------------------------------------------------------------------------

constexpr int kSizes[] = {1000, 4000, 12000, 24000};

// Every run reports wall-clock time (the kernels are multithreaded). Google Benchmark repeats a
// run until it lasts 0.5 s, so a slow one (seconds per message) runs once; both leave the names
// as registered plus "/real_time".
benchmark::internal::Benchmark* timed(benchmark::internal::Benchmark* b) {
  return b->Unit(benchmark::kMillisecond)->UseRealTime();
}

// The stored table stops where N^2 doubles pass the default 2 GB budget.
bool message_runs(pgm::MessageKernel k, int n) {
  return k != pgm::MessageKernel::DenseTable || n <= 12000;
}

// A sum-product tree run at 24,000 states is 80 messages of a second or more each, so only the
// kernel choice the registration uses (auto) runs there; the forced kernels stop at 12,000 to keep
// the whole binary within minutes. Max-product runs every kernel at every size.
bool tree_runs(pgm::Semiring s, pgm::MessageKernel k, int n) {
  return s == pgm::Semiring::Max || k == pgm::MessageKernel::Auto || n <= 12000;
}

int register_message_benchmarks() {
  using K = pgm::MessageKernel;
  for (auto s : {pgm::Semiring::Sum, pgm::Semiring::Max}) {
    for (auto k : {K::Reference, K::DenseTable, K::DenseSimd, K::Spatial, K::Separable})
      for (int n : kSizes) {
        if (!message_runs(k, n)) continue;
        const std::string name = std::string("BM_Message/") + semiring_name(s) + "/" +
                                 pgm::to_string(k) + "/" + std::to_string(n);
        timed(benchmark::RegisterBenchmark(
            name.c_str(), [s, k, n](benchmark::State& st) { BM_Message(st, s, k, n); }));
      }
    for (auto k : {K::Spatial, K::DenseSimd, K::Auto})
      for (int n : kSizes) {
        if (!tree_runs(s, k, n)) continue;
        const std::string name = std::string("BM_TreeBP/") + semiring_name(s) + "/" +
                                 pgm::to_string(k) + "/" + std::to_string(n);
        timed(benchmark::RegisterBenchmark(
            name.c_str(), [s, k, n](benchmark::State& st) { BM_TreeBP(st, s, k, n); }));
      }
  }
  for (int n : kSizes) {
    const std::string name = "BM_TreeBP/sum/auto_relative_only/" + std::to_string(n);
    timed(benchmark::RegisterBenchmark(name.c_str(), [n](benchmark::State& st) {
      BM_TreeBP(st, pgm::Semiring::Sum, pgm::MessageKernel::Auto, n, true);
    }));
  }
  const int n = kMaxStates;
  // A fixed count: the 2.3 GB array takes seconds to first-touch, once per run of the function.
  timed(benchmark::RegisterBenchmark("BM_Bound/memory_stream/24000", [n](benchmark::State& st) {
    BM_Bound_memory_stream(st, n);
  }))->Iterations(10);
  for (auto [isa, name] :
       {std::pair{Isa::Baseline, "vector_loop"}, std::pair{Isa::Avx2, "vector_loop_avx2"},
        std::pair{Isa::Avx512, "vector_loop_avx512"}})
    timed(benchmark::RegisterBenchmark(
        (std::string("BM_Bound/") + name + "/24000").c_str(),
        [n, isa](benchmark::State& st) { BM_Bound_vector_loop(st, n, isa); }));
  return 0;
}

// Google Benchmark's own macros register through static initialisers in the same way.
[[maybe_unused]] const int kRegistered = register_message_benchmarks();

}  // namespace
