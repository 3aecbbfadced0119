// One frame of 41 CMU markers registered on the generated 24,000-vertex body (issue 4's "under
// 5 s" target): the whole Registrar::run, and its parts as counters (tree BP per step, the rest).

#include <benchmark/benchmark.h>

#include "registration/registrar.hpp"
#include "registration/synth.hpp"

namespace {

using namespace registration;

// Built once for all benchmarks of this binary (seconds of set-up, not what is measured).
const synth::SyntheticBody& body() {
  static const synth::SyntheticBody b = synth::make_body({1.75, 24000});
  return b;
}

void BM_RegisterFrame(benchmark::State& state, const std::string& pose) {
  const synth::SyntheticBody& b = body();
  const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                      synth::rough_priors(b));
  const MarkerFrame frame = synth::make_frame(b, synth::named_pose(b, pose));
  double steps = 0.0, total = 0.0;
  std::size_t messages = 0;
  for (auto _ : state) {
    const Registration r = reg.run(frame);
    benchmark::DoNotOptimize(r.markers.data());
    total += r.seconds;
    for (const StepReport& s : r.steps) {
      steps += s.seconds;
      for (const auto& [kernel, count] : s.kernels) messages += count;
    }
  }
  const double n = double(state.iterations());
  state.counters["vertices"] = double(b.mesh.num_vertices());
  state.counters["steps_s"] = steps / n;
  state.counters["other_s"] = (total - steps) / n;
  state.counters["messages"] = double(messages) / n;
}

BENCHMARK_CAPTURE(BM_RegisterFrame, rest, std::string("rest"))
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_RegisterFrame, walk, std::string("walk"))
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
