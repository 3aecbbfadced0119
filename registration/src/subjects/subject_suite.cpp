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

// The registration options of a suite run: under TruthStarts the body fit is held by the 11
// suite markers alone (every marker is a prior there, so none has a place from the mesh); under
// RoughAtlas its places from the mesh are moved 10-30 mm.
RegistrationOptions suite_registration(const BaseBody& base, const SuiteOptions& options,
                                       unsigned seed) {
  RegistrationOptions r = options.registration;
  if (options.priors == SuitePriors::TruthStarts) r.bodyfit.holding_priors = suite_prior_markers();
  if (options.priors == SuitePriors::RoughAtlas) r.bodyfit.places = rough_places(base, seed + 1u);
  return r;
}

// Runs the registration of the suite's frames and scores them, saying each case's mean error.
class SuiteRunner {
 public:
  SuiteRunner(const BaseBody& base, const SuiteOptions& options, unsigned seed)
      : base_(base),
        options_(options),
        reg_(base.mesh, base.body, MarkerSet::cmu41(), suite_priors(base, options.priors, seed),
             suite_registration(base, options, seed)) {}

  CaseErrors frame(const std::string& name, const SubjectFrame& f) const {
    const auto t0 = std::chrono::steady_clock::now();
    const Registration r = reg_.run(f.frame);
    return said(score(name, r, f.truth, base_.mesh.V, since(t0)));
  }

  // options.trial_frames frames of a walk of the subject `shaped`, registered and fused.
  CaseErrors walking_trial(const std::string& name, const Eigen::MatrixX3d& shaped,
                           const MarkerPlacement& placement) const {
    const auto t0 = std::chrono::steady_clock::now();
    const int n = options_.trial_frames;
    std::vector<Registration> frames;
    std::map<std::string, int> truth;
    for (int k = 0; k < n; ++k) {
      const SubjectFrame f =
          place_markers(pose_body(shaped, base_.rig, walking_pose(k, n)), base_.body_faces,
                        base_.landmarks, placement, unsigned(100 + k));
      frames.push_back(reg_.run(f.frame));
      truth = f.truth;
    }
    const Registration fused =
        fuse_registrations(frames, base_.mesh.V, kFusionAgreement * reg_.height());
    CaseErrors c = score(name, fused, truth, base_.mesh.V, since(t0));
    c.frames = std::size_t(n);
    return said(std::move(c));
  }

 private:
  CaseErrors said(CaseErrors c) const {
    if (options_.progress && !c.errors_mm.empty()) {
      double sum = 0.0;
      for (double e : c.errors_mm) sum += e;
      options_.progress(c.name + ": mean " + std::to_string(sum / double(c.errors_mm.size())) +
                        " mm");
    }
    return c;
  }

  const BaseBody& base_;
  const SuiteOptions& options_;
  Registrar reg_;
};

}  // namespace

SuiteReport run_subject_suite(const BaseBody& base, const SuiteOptions& options) {
  const unsigned half_seed = options.half == Half::Development ? 11u : 23u;
  const SuiteRunner run(base, options, half_seed);
  SuiteReport report;
  MarkerPlacement rest;  // the mesh itself: one offset, little noise, nothing missing
  rest.offset_min = rest.offset_max = 0.0095;
  rest.noise = 0.0015;
  rest.max_missing = 0;
  rest.seed = half_seed;
  report.own_rest =
      run.frame("own-rest", place_markers(base.mesh.V, base.body_faces, base.landmarks, rest, 1));

  const auto subject_list = subjects(options.half);
  const auto pose_list = poses(options.half);
  for (std::size_t s = 0; s < subject_list.size(); ++s) {
    const SubjectSpec& subject = subject_list[s];
    const Eigen::MatrixX3d shaped = shaped_vertices(base, subject);
    MarkerPlacement placement;
    placement.seed = half_seed * 101u + unsigned(s);
    for (std::size_t p = 0; p < pose_list.size(); ++p)
      report.shaped.push_back(
          run.frame("shaped/" + subject.name + "/" + pose_list[p].name,
                    place_markers(pose_body(shaped, base.rig, pose_list[p].pose), base.body_faces,
                                  base.landmarks, placement, unsigned(p + 1))));
    if (options.trial_frames > 0)
      report.trials.push_back(run.walking_trial(
          "trial/" + subject.name + "/walk x" + std::to_string(options.trial_frames), shaped,
          placement));
  }
  return report;
}

std::vector<RealTrialReport> run_real_trials(const BaseBody& base,
                                             const std::filesystem::path& data_dir,
                                             const SuiteOptions& options) {
  const Registrar reg(base.mesh, base.body, MarkerSet::cmu41(),
                      suite_priors(base, options.priors, 37u),
                      suite_registration(base, options, 37u));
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
    const auto scored = [&](std::size_t frame, CaseErrors& fixed, CaseErrors& own) {
      const auto [r, seconds] = run(frame);
      const std::string name = t.trial + "/frame " + std::to_string(frame);
      fixed = score(name, r, truth, base.mesh.V, seconds);
      own = score(name, r, own_share_landmarks(base, trial.frame(frame)), base.mesh.V, seconds);
    };
    scored(0, t.first, t.first_own);
    t.chosen_frame = least_flexion_frame(trial, reg.marker_set());
    scored(t.chosen_frame, t.chosen, t.chosen_own);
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
