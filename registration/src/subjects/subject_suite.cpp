// The evaluation on subjects the project did not make (subjects.hpp): every case registered
// onto the unshaped base.obj from rough priors, errors measured on it.

#include <chrono>

#include "registration/frame_choice.hpp"
#include "registration/fusion.hpp"
#include "registration/job.hpp"
#include "registration/subjects.hpp"

namespace registration {
namespace {

CaseErrors score(const std::string& name, const Registration& r,
                 const std::map<std::string, int>& truth, const Eigen::MatrixX3d& V,
                 double seconds) {
  CaseErrors c;
  c.name = name;
  c.seconds = seconds;
  for (const auto& [marker, vertex] : truth) {
    const PlacedMarker* m = r.find(marker);
    if (!m) {
      ++c.missing;
      continue;
    }
    c.markers.push_back(marker);
    c.errors_mm.push_back(1000.0 * (V.row(m->vertex) - V.row(vertex)).norm());
    c.confidence.push_back(m->confidence);
  }
  return c;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

SuiteReport run_subject_suite(const BaseBody& base, const SuiteOptions& options) {
  const unsigned half_seed = options.half == Half::Development ? 11u : 23u;
  const Registrar reg(base.mesh, base.body, MarkerSet::cmu41(),
                      rough_priors(base, suite_prior_markers(), half_seed), options.registration);
  const auto say = [&](const CaseErrors& c) {
    if (!options.progress) return;
    double sum = 0.0;
    for (double e : c.errors_mm) sum += e;
    options.progress(c.name + ": mean " +
                     std::to_string(c.errors_mm.empty() ? 0.0 : sum / double(c.errors_mm.size())) +
                     " mm");
  };
  const auto run_one = [&](const std::string& name, const SubjectFrame& f) {
    const auto t0 = std::chrono::steady_clock::now();
    const Registration r = reg.run(f.frame);
    CaseErrors c = score(name, r, f.truth, base.mesh.V, since(t0));
    say(c);
    return c;
  };

  SuiteReport report;
  {
    MarkerPlacement placement;
    placement.offset_min = placement.offset_max = 0.0095;
    placement.noise = 0.0015;
    placement.max_missing = 0;
    placement.seed = half_seed;
    report.own_rest = run_one(
        "own-rest", place_markers(base.mesh.V, base.body_faces, base.landmarks, placement, 1));
  }
  const auto subject_list = subjects(options.half);
  const auto pose_list = poses(options.half);
  for (std::size_t s = 0; s < subject_list.size(); ++s) {
    const SubjectSpec& subject = subject_list[s];
    std::vector<std::pair<const ShapeTarget*, double>> targets;
    for (const auto& [stem, w] : subject.targets) targets.emplace_back(&base.targets.at(stem), w);
    const Eigen::MatrixX3d shaped = apply_targets(base.mesh.V, targets);
    MarkerPlacement placement;
    placement.seed = half_seed * 101u + unsigned(s);
    for (std::size_t p = 0; p < pose_list.size(); ++p) {
      const Eigen::MatrixX3d posed = pose_body(shaped, base.rig, pose_list[p].pose);
      report.shaped.push_back(run_one(
          "shaped/" + subject.name + "/" + pose_list[p].name,
          place_markers(posed, base.body_faces, base.landmarks, placement, unsigned(p + 1))));
    }
    if (options.trial_frames <= 0) continue;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Registration> frames;
    std::map<std::string, int> truth;
    for (int k = 0; k < options.trial_frames; ++k) {
      const Eigen::MatrixX3d posed =
          pose_body(shaped, base.rig, walking_pose(k, options.trial_frames));
      const SubjectFrame f =
          place_markers(posed, base.body_faces, base.landmarks, placement, unsigned(100 + k));
      frames.push_back(reg.run(f.frame));
      truth = f.truth;
    }
    const Registration fused =
        fuse_registrations(frames, base.mesh.V, kFusionAgreement * reg.height());
    report.trials.push_back(
        score("trial/" + subject.name + "/walk x" + std::to_string(options.trial_frames), fused,
              truth, base.mesh.V, since(t0)));
    report.trials.back().frames = std::size_t(options.trial_frames);
    say(report.trials.back());
  }
  return report;
}

std::vector<RealTrialReport> run_real_trials(const BaseBody& base,
                                             const std::filesystem::path& data_dir,
                                             const SuiteOptions& options) {
  const Registrar reg(base.mesh, base.body, MarkerSet::cmu41(),
                      rough_priors(base, suite_prior_markers(), 37u), options.registration);
  const auto truth = base.landmark_vertices();
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "mocap"))
    if (entry.path().extension() == ".c3d") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<RealTrialReport> out;
  for (const auto& file : files) {
    const MarkerTrial trial = read_c3d(file);
    RealTrialReport t;
    t.trial = file.filename().string();
    const auto run = [&](std::size_t frame) {
      const auto t0 = std::chrono::steady_clock::now();
      Registration r = reg.run(trial.frame(frame));
      return std::pair{r, since(t0)};
    };
    const auto [first, first_s] = run(0);
    t.first = score(t.trial + "/frame 0", first, truth, base.mesh.V, first_s);
    t.chosen_frame = least_flexion_frame(trial, reg.marker_set());
    const auto [chosen, chosen_s] = run(t.chosen_frame);
    t.chosen = score(t.trial + "/frame " + std::to_string(t.chosen_frame), chosen, truth,
                     base.mesh.V, chosen_s);
    std::vector<Registration> spread_frames;
    const std::size_t n = trial.num_frames();
    for (std::size_t k = 0; k < 10; ++k) spread_frames.push_back(run(k * (n - 1) / 9).first);
    const Registration fused =
        fuse_registrations(spread_frames, base.mesh.V, kFusionAgreement * reg.height());
    for (const PlacedMarker& m : fused.markers) t.spread_mm.push_back(1000.0 * m.spread);
    if (options.progress)
      options.progress(t.trial + ": frames 0, " + std::to_string(t.chosen_frame) + " and 10 more");
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace registration
