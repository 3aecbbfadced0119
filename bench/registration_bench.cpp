// One frame of 41 CMU markers registered on the generated 24,000-vertex body (the targets: under
// 2 s a frame, 10 frames under 10 s): the whole Registrar::run by the paper's method, the
// articulated one and the body fit, and its parts as counters (the paper's steps, the fit, the
// rest); and a walking trial of 10 frames registered and fused.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "registration/evaluate.hpp"
#include "registration/fusion.hpp"
#include "registration/job.hpp"
#include "registration/registrar.hpp"
#include "registration/subjects.hpp"
#include "registration/synth.hpp"

namespace {

using namespace registration;

// Built once for all benchmarks of this binary (seconds of set-up, not what is measured).
const synth::SyntheticBody& body() {
  static const synth::SyntheticBody b = synth::make_body({1.75, 24000});
  return b;
}

// One frame by `method`, with the skeleton's bone rotations when `skeleton`.
void BM_RegisterFrame(benchmark::State& state, Method method, const std::string& pose,
                      bool skeleton) {
  const synth::SyntheticBody& b = body();
  RegistrationOptions options;
  options.method = method;
  const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                      synth::rough_priors(b), options);
  const MotionFrame motion = synth::named_pose(b, pose);
  const MarkerFrame frame = synth::make_frame(b, motion);
  const BoneRotations bones = bone_rotations(b.skeleton, forward_kinematics(b.skeleton, motion));
  double steps = 0.0, fit = 0.0, total = 0.0;
  std::size_t messages = 0;
  for (auto _ : state) {
    const Registration r = reg.run(frame, skeleton ? &bones : nullptr);
    benchmark::DoNotOptimize(r.markers.data());
    total += r.seconds;
    fit += r.fit_seconds;
    for (const StepReport& s : r.steps) {
      steps += s.seconds;
      for (const auto& [kernel, count] : s.kernels) messages += count;
    }
  }
  const double n = double(state.iterations());
  state.counters["vertices"] = double(b.mesh.num_vertices());
  state.counters["steps_s"] = steps / n;  // the paper's steps (tree BP and potentials)
  state.counters["fit_s"] = fit / n;      // the articulated fit or the body fit
  state.counters["other_s"] = (total - steps - fit) / n;
  state.counters["messages"] = double(messages) / n;
}

#define REGISTER_FRAME(name, method, pose, skeleton)                             \
  BENCHMARK_CAPTURE(BM_RegisterFrame, name, method, std::string(pose), skeleton) \
      ->Unit(benchmark::kSecond)                                                 \
      ->UseRealTime()                                                            \
      ->Iterations(2)

REGISTER_FRAME(paper_rest, Method::Paper, "rest", false);
REGISTER_FRAME(paper_walk, Method::Paper, "walk", false);
REGISTER_FRAME(paper_crouch, Method::Paper, "crouch", false);
REGISTER_FRAME(articulated_rest_skeleton, Method::Articulated, "rest", true);
REGISTER_FRAME(articulated_walk_skeleton, Method::Articulated, "walk", true);
REGISTER_FRAME(articulated_crouch_skeleton, Method::Articulated, "crouch", true);
REGISTER_FRAME(articulated_walk_markers_only, Method::Articulated, "walk", false);
REGISTER_FRAME(bodyfit_rest, Method::BodyFit, "rest", false);
REGISTER_FRAME(bodyfit_walk, Method::BodyFit, "walk", false);
REGISTER_FRAME(bodyfit_crouch, Method::BodyFit, "crouch", false);

// Ten frames of a walking cycle, markers only, by the default method, each registered and then
// fused into one vertex per marker (mocapreg register --frames).
void BM_TenFramesFused(benchmark::State& state) {
  const synth::SyntheticBody& b = body();
  const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                      synth::rough_priors(b));
  const MarkerTrial trial = synth::make_trial(b, synth::walk_cycle(b, 10));
  for (auto _ : state) {
    std::vector<Registration> frames;
    for (std::size_t f = 0; f < trial.num_frames(); ++f) frames.push_back(reg.run(trial.frame(f)));
    const Registration fused =
        fuse_registrations(frames, b.mesh.V, kFusionAgreement * reg.height());
    benchmark::DoNotOptimize(fused.markers.data());
  }
  state.counters["frames"] = 10;
}
BENCHMARK(BM_TenFramesFused)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The subjects suite's shaped frames (subjects.hpp: MakeHuman shapes and poses onto base.obj,
// 13,380 candidate vertices) by one method, with its accuracy as counters; needs ../shared/data
// (PGMREG_DATA overrides the folder).
void BM_SubjectSuite(benchmark::State& state, Method method, Half half) {
  const char* env = std::getenv("PGMREG_DATA");
  const std::filesystem::path data =
      env ? env : std::filesystem::path(PGMREG_SOURCE_DIR) / ".." / "shared" / "data";
  if (!std::filesystem::exists(data / "mesh/makehuman/default.mhskel")) {
    state.SkipWithError("shared data not found (../shared/data)");
    return;
  }
  const BaseBody base = load_base_body(data);
  SuiteOptions options;
  options.half = half;
  options.registration.method = method;
  options.trial_frames = 0;
  std::vector<double> errors;
  std::size_t frames = 0;
  for (auto _ : state) {
    const SuiteReport r = run_subject_suite(base, options);
    errors.clear();
    frames = r.shaped.size();
    for (const CaseErrors& c : r.shaped)
      errors.insert(errors.end(), c.errors_mm.begin(), c.errors_mm.end());
  }
  const ErrorSummary s = summarise(errors);
  state.counters["frames"] = double(frames);
  state.counters["median_mm"] = s.median_mm;
  state.counters["within_20mm"] = s.within_20mm;
  state.counters["within_50mm"] = s.within_50mm;
  state.counters["max_mm"] = s.max_mm;
}
BENCHMARK_CAPTURE(BM_SubjectSuite, default_test, Method::Auto, Half::Test)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_SubjectSuite, paper_test, Method::Paper, Half::Test)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
