#include "demo_command.hpp"

#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "pgm/error.hpp"
#include "registration/job.hpp"
#include "registration/report.hpp"
#include "registration/synth.hpp"
#include "report.hpp"

namespace mocapreg {

using namespace registration;
namespace fs = std::filesystem;

namespace {

// One frame to register: a pose of one of the bodies, some markers dropped.
struct DemoFrame {
  std::string label, pose;
  std::vector<std::string> drop;
};

struct DemoBody {
  std::string folder;
  double height;
  std::vector<DemoFrame> frames;
  int walk_frames = 0;  // a walking trial after the poses, registered as one fused set
};

const std::vector<DemoBody>& demo_bodies() {
  static const std::vector<DemoBody> bodies{
      {"body_175",
       1.75,
       {{"rest", "rest", {}},
        {"arms_raised", "arms_raised", {}},
        {"walk", "walk", {}},
        {"arms_down", "arms_down", {}},
        {"crouch", "crouch", {}},
        {"walk, 3 missing", "walk", {"LBHD", "RWRB", "LTOE"}}},
       24},
      {"body_190", 1.90, {{"walk, 1.90 m", "walk", {}}}},
  };
  return bodies;
}

// Writes one body's case: its mesh, a trial with one frame per demo frame, truth and priors.
void write_body_case(const fs::path& dir, const DemoBody& spec, const DemoArgs& args) {
  synth::Case c;
  c.body = synth::make_body({spec.height, args.vertices});
  c.lab = synth::lab_transform();
  c.trial.frame_rate = 120.0;
  c.motion.frame_rate = 120.0;
  for (std::size_t k = 0; k < spec.frames.size(); ++k) {
    const DemoFrame& f = spec.frames[k];
    synth::FrameOptions fo;
    fo.drop = f.drop;
    fo.seed = args.seed + unsigned(k);
    fo.lab = c.lab;
    const MotionFrame pose = synth::named_pose(c.body, f.pose);
    const MarkerFrame mf = synth::make_frame(c.body, pose, fo);
    if (c.trial.names.empty()) {
      c.trial.names = mf.names;
      for (const auto& n : mf.names) c.trial.labels.push_back("synth:" + n);
    }
    c.trial.frames.push_back(mf.positions);
    c.trial.valid.push_back(mf.valid);
    c.motion.frames.push_back(pose);
  }
  // A gait cycle at 24 frames, after the poses.
  synth::FrameOptions walk;
  walk.lab = c.lab;
  walk.seed = args.seed + 100;
  const std::vector<MotionFrame> cycle = spec.walk_frames > 0
                                             ? synth::walk_cycle(c.body, spec.walk_frames)
                                             : std::vector<MotionFrame>{};
  const MarkerTrial t = synth::make_trial(c.body, cycle, walk);
  for (std::size_t k = 0; k < cycle.size(); ++k) {
    c.trial.frames.push_back(t.frames[k]);
    c.trial.valid.push_back(t.valid[k]);
    c.motion.frames.push_back(cycle[k]);
  }
  c.priors = synth::rough_priors(c.body, synth::default_prior_markers(), 0.010, 0.030, args.seed);
  synth::write_case(dir, c);
}

// A fresh temporary folder (mkdtemp: no other run can collide with it).
fs::path temporary_folder() {
  std::string pattern = (fs::temp_directory_path() / "mocapreg-demo-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw pgm::Error("demo: cannot create a temporary folder");
  return pattern;
}

// What the demo found: a row per registration, and the errors and confidences over all.
struct DemoResults {
  struct Row {
    std::string label;
    ErrorSummary summary;
    double seconds;
    std::map<std::string, std::vector<double>> by_part;
  };
  std::vector<Row> rows;
  std::vector<double> all_errors, all_confidence, scored_errors;
  std::vector<std::string> part_order;
};

// The request for row k of a body's case in `dir`: one pose, or after them the gait cycle
// fused.
RegistrationRequest demo_request(const DemoArgs& args, const DemoBody& body, const fs::path& dir,
                                 std::size_t k) {
  RegistrationRequest ra = args.request;
  ra.mesh = (dir / "body.obj").string();
  ra.markers = (dir / "trial.c3d").string();
  ra.priors = (dir / "priors.json").string();
  ra.frame = std::to_string(k);
  if (k == body.frames.size())  // every other frame of the gait cycle, fused
    ra.frames = std::to_string(k) + ":" + std::to_string(k + std::size_t(body.walk_frames)) + ":2";
  if (args.skeleton) {
    ra.skeleton = (dir / "skeleton.asf").string();
    ra.motion = (dir / "motion.amc").string();
  }
  return ra;
}

// Writes one body's case, registers its rows and scores them against its truth.
void run_body(const DemoArgs& args, const DemoBody& body, const fs::path& dir,
              DemoResults& results) {
  const auto t0 = std::chrono::steady_clock::now();
  write_body_case(dir, body, args);
  if (!args.quiet)
    std::cerr << "mocapreg: wrote " << dir.string() << " in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s\n";
  const TruthFile truth = read_truth(dir / "truth.json");
  if (results.part_order.empty()) results.part_order = truth.parts;
  TriMesh mesh = read_mesh(dir / "body.obj");
  const std::size_t rows_here = body.frames.size() + (body.walk_frames > 0 ? 1 : 0);
  for (std::size_t k = 0; k < rows_here; ++k) {
    const TrialRegistration out = register_trial(demo_request(args, body, dir, k));
    write_result(dir / ("result_" + std::to_string(k) + ".json"), out.result, out.info);
    std::map<std::string, int> found;
    for (const auto& m : out.result.markers) found[m.name] = m.vertex;
    const auto errors = marker_errors(found, truth.markers, mesh.V, truth.height_m);
    const auto parts = true_parts(errors, truth);
    const std::string label =
        k == body.frames.size() ? "walk, " + std::to_string(body.walk_frames / 2) + " frames fused"
                                : body.frames[k].label;
    DemoResults::Row row{label, summarise(errors), out.result.seconds, {}};
    for (std::size_t e = 0; e < errors.size(); ++e) {
      row.by_part[parts[e]].push_back(errors[e].error_mm);
      results.all_errors.push_back(errors[e].error_mm);
      const PlacedMarker* placed = out.result.find(errors[e].name);
      if (placed && placed->confidence >= 0.0) {
        results.all_confidence.push_back(placed->confidence);
        results.scored_errors.push_back(errors[e].error_mm);
      }
    }
    if (!args.quiet)
      std::cerr << "mocapreg: " << row.label << ": median " << row.summary.median_mm << " mm, "
                << out.result.seconds << " s\n";
    if (!args.report.empty() && &body == &demo_bodies().front() && body.frames[k].pose == "walk" &&
        body.frames[k].drop.empty())
      write_report(args.report, mesh,
                   make_report(out.result, "mocapreg demo: " + body.folder + ", " + row.label,
                               &truth.markers));
    results.rows.push_back(std::move(row));
  }
}

// The median error per body part and row.
void print_parts_table(const DemoResults& results) {
  std::cout << "\nMedian error per body part (mm; '-' where the pose has no marker there):\n";
  char cell[64];
  std::snprintf(cell, sizeof cell, "%-16s", "part");
  std::cout << cell;
  for (std::size_t k = 0; k < results.rows.size(); ++k) {
    std::snprintf(cell, sizeof cell, " %7s", ("#" + std::to_string(k + 1)).c_str());
    std::cout << cell;
  }
  std::cout << "\n";
  for (const std::string& part : results.part_order) {
    std::snprintf(cell, sizeof cell, "%-16s", part.c_str());
    std::cout << cell;
    for (const DemoResults::Row& r : results.rows) {
      const auto it = r.by_part.find(part);
      if (it == r.by_part.end())
        std::snprintf(cell, sizeof cell, " %7s", "-");
      else
        std::snprintf(cell, sizeof cell, " %7.1f", summarise(it->second).median_mm);
      std::cout << cell;
    }
    std::cout << "\n";
  }
  for (std::size_t k = 0; k < results.rows.size(); ++k)
    std::cout << (k ? ", " : "  ") << "#" << k + 1 << " " << results.rows[k].label;
  std::cout << "\n";
}

}  // namespace

int run_demo(const DemoArgs& args) {
  validate(args.request.options);  // before any output
  if (!args.report.empty()) require_report(args.report);
  const fs::path root = args.keep.empty() ? temporary_folder() : fs::path(args.keep);
  const bool remove_after = args.keep.empty();
  std::cout << "mocapreg demo: generated bodies with ground truth, method '"
            << to_string(args.request.options.method) << "'"
            << (args.skeleton ? " with the skeleton's rotations" : "")
            << (args.request.marker_set.empty() ? "" : ", marker set " + args.request.marker_set)
            << ", rough priors (10-30 mm off) for " << synth::default_prior_markers().size()
            << " markers\n  cases in " << root.string()
            << (remove_after ? " (removed at the end; --keep DIR keeps them)" : "") << "\n\n";
  DemoResults results;
  try {
    for (const DemoBody& body : demo_bodies()) run_body(args, body, root / body.folder, results);
  } catch (...) {
    if (remove_after) fs::remove_all(root);
    throw;
  }
  std::cout << "Error = distance on the template from the found vertex to the true one, mm for "
               "a 1.75 m body.\n\n";
  print_summary_header(std::cout, "pose");
  for (const DemoResults::Row& r : results.rows)
    print_summary_row(std::cout, r.label, r.summary, r.seconds);
  print_summary_row(std::cout, "all", summarise(results.all_errors));
  std::cout << describe_confidence(results.all_confidence, results.scored_errors);
  print_parts_table(results);
  if (!args.report.empty())
    std::cout << "\nReport of the walking pose (open it in a browser): " << args.report << "\n";
  if (remove_after) fs::remove_all(root);
  return 0;
}

}  // namespace mocapreg
