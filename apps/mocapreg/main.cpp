// mocapreg: registers motion-capture markers on a mesh (seed paper, section 3), on pgm.
// Exit codes: 0 done, 2 bad input (a one-line message naming the file), 1 internal error.

#include <omp.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <new>

#include "../common/cli_main.hpp"
#include "batch_command.hpp"
#include "demo_command.hpp"
#include "evaluate_command.hpp"
#include "pgm/error.hpp"
#include "priors_command.hpp"
#include "register_command.hpp"
#include "registration/file_info.hpp"
#include "report_command.hpp"
#include "suite_command.hpp"

namespace {

// An option read by one of the library's from_string functions, which also says what is wrong
// with a bad value; its default is the value's to_string.
template <class T, class Parse, class Name>
CLI::Option* add_named_option(CLI::App* cmd, const std::string& name, T& value, Parse parse,
                              Name to_name, const std::string& help) {
  const auto check = [parse](std::string& text) {
    try {
      parse(text);
      return std::string();
    } catch (const pgm::Error& e) {
      return std::string(e.what());
    }
  };
  return cmd
      ->add_option_function<std::string>(
          name, [&value, parse](const std::string& text) { value = parse(text); }, help)
      ->check(CLI::Validator(check, ""))
      ->default_str(to_name(value));
}

void add_mesh_units_option(CLI::App* cmd, registration::LengthUnit& units) {
  add_named_option(
      cmd, "--mesh-units", units, registration::length_unit_from_string,
      [](registration::LengthUnit u) { return registration::to_string(u); }, "mesh length unit");
}

// The options both `register` and `demo` take: the method and its tuning, bound to the
// library's own options (whose defaults they show, and which check them).
void add_method_options(CLI::App* cmd, registration::RegistrationRequest& r) {
  using namespace registration;
  RegistrationOptions& o = r.options;
  add_named_option(
      cmd, "--method", o.method, method_from_string, [](Method m) { return to_string(m); },
      "registration method: auto (articulated with a skeleton, else bodyfit), paper, "
      "articulated or bodyfit");
  cmd->add_option("--marker-set", r.marker_set, "marker set JSON (default: built-in CMU41)");
  cmd->add_option("--delta-frac", o.paper.delta_frac,
                  "eq. 2 delta as a fraction of the mesh height")
      ->capture_default_str();
  cmd->add_option("--sigma-frac", o.paper.sigma_frac,
                  "eq. 1 sigma as a fraction of the mesh height")
      ->capture_default_str();
  add_named_option(
      cmd, "--kernel", o.paper.kernel, pgm::message_kernel_from_string,
      [](pgm::MessageKernel k) { return pgm::to_string(k); }, "message kernel");
  cmd->add_option("--marker-offset", o.articulated.marker_offset,
                  "articulated: how far markers sit off the skin, metres of the subject")
      ->capture_default_str();
  cmd->add_option("--joint-weight", o.articulated.joint_weight,
                  "articulated: pull holding segments together at their joints (0: none)")
      ->capture_default_str();
  cmd->add_option("--scale-range", o.articulated.fit_scale_range,
                  "articulated: search the scale within this fraction of step 1's (0: keep it)")
      ->capture_default_str();
  cmd->add_flag("--mesh-places,!--no-mesh-places", o.bodyfit.mesh_places,
                "bodyfit: markers the priors do not name start and hold the fit at the places "
                "`mocapreg priors` proposes for them (on by default)");
  cmd->add_option("--start-pull", o.bodyfit.start_pull,
                  "bodyfit: share of the way from the fit to a held marker's start (its prior or "
                  "place) that its answer is sought at (0: the fit alone)")
      ->capture_default_str();
}

CLI::App* add_register_command(CLI::App& app, mocapreg::RegisterArgs& reg) {
  CLI::App* r = app.add_subcommand("register", "register one frame of a marker file on a mesh");
  registration::RegistrationRequest& req = reg.request;
  r->add_option("--mesh", req.mesh, "mesh file (OBJ, PLY, glTF, FBX, ...)")->required();
  r->add_option("--markers", req.markers, "marker file (C3D, TRC, CSV)")->required();
  r->add_option("--priors", req.priors,
                "JSON {\"CLAV\": vertex, ...}: first-step priors (default: proposed from the "
                "mesh, as `mocapreg priors` does)");
  r->add_option("-o,--output", reg.output, "RESULT.json to write")->required();
  r->add_option("--frame", req.frame, "0-based frame index, or 'auto' (least limb flexion)")
      ->capture_default_str();
  r->add_option("--frames", req.frames,
                "A:B:STEP: register frames A, A+STEP, ... before B (0-based) and fuse them; "
                "auto:N: the N frames whose poses differ most");
  r->add_option("--skeleton", req.skeleton, "ASF skeleton (with --motion): bone rotations as M_p");
  r->add_option("--motion", req.motion, "AMC motion, frame-aligned with the marker file");
  r->add_option("--mesh-group", req.mesh_groups,
                "restrict vertices to these face groups (repeatable)");
  add_mesh_units_option(r, req.mesh_units);
  r->add_option("--export-ply", reg.export_ply,
                "PLY of the mesh with found (red) and prior (blue) points");
  r->add_option("--export-glb", reg.export_glb,
                "glTF binary of the mesh with the found vertices as spheres (green trusted, red "
                "flagged, orange no confidence) and the priors (blue)");
  r->add_option("--report", reg.report,
                "an HTML page of the result to open in a browser (offline): the mesh, the found "
                "vertices by confidence, the priors and the fitted markers, a table");
  add_method_options(r, req);
  r->add_flag("-q,--quiet", reg.quiet, "no progress on standard error");
  return r;
}

CLI::App* add_demo_command(CLI::App& app, mocapreg::DemoArgs& demo) {
  CLI::App* d =
      app.add_subcommand("demo", "register generated bodies with ground truth; print accuracy");
  d->add_option("--vertices", demo.vertices, "vertices of the generated body")
      ->check(CLI::Range(1000, 500000))
      ->capture_default_str();
  d->add_option("--seed", demo.seed, "noise and prior seed")->capture_default_str();
  d->add_option("--keep", demo.keep, "write the generated cases to this folder and keep them");
  d->add_option("--report", demo.report,
                "an HTML page of the walking pose's registration, with each marker's error");
  d->add_flag("--skeleton,!--no-skeleton", demo.skeleton,
              "register with the generated skeleton's motion (bone rotations; default) or from "
              "the markers alone");
  add_method_options(d, demo.request);
  d->add_flag("-q,--quiet", demo.quiet, "no progress on standard error");
  return d;
}

CLI::App* add_suite_command(CLI::App& app, mocapreg::SuiteArgs& suite) {
  CLI::App* s = app.add_subcommand(
      "suite", "evaluate on subjects the project did not make (MakeHuman shapes, CMU trials)");
  s->add_option("--data", suite.data, "the shared data folder")->capture_default_str();
  s->add_option("--half", suite.half, "dev (to tune on) or test (to report)")
      ->check(CLI::IsMember({"dev", "test"}))
      ->capture_default_str();
  s->add_option("--trial-frames", suite.trial_frames,
                "frames of each fused walking trial (0: none)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  s->add_flag("--real,!--no-real", suite.real, "also the real CMU trials");
  s->add_flag("--compare,!--no-compare", suite.compare, "also the paper's method");
  s->add_flag("--per-case", suite.per_case, "a row and the marker errors per case");
  s->add_option(
       "--priors", suite.priors,
       "step-1 priors: rough (11 markers 10-30 mm off, as clicked), proposed (the same "
       "markers as `mocapreg priors` finds them), truth (every landmark, and the body "
       "fit held to each: a ceiling) or truth-starts (every landmark, the fit held by the "
       "11 only: what the fit does by itself from exact starts) or rough-atlas (rough, and "
       "the mesh's proposals for the other markers moved 10-30 mm too: a template whose "
       "rules miss). Under all but the last, the body fit completes the priors from the "
       "mesh")
      ->check(CLI::IsMember({"rough", "proposed", "truth", "truth-starts", "rough-atlas"}))
      ->capture_default_str();
  add_method_options(s, suite.request);
  s->add_flag("-q,--quiet", suite.quiet, "no progress on standard error");
  return s;
}

CLI::App* add_evaluate_command(CLI::App& app, mocapreg::EvaluateArgs& eval) {
  CLI::App* e = app.add_subcommand("evaluate", "errors of a RESULT.json against a truth file");
  e->add_option("result", eval.result, "RESULT.json")->required();
  e->add_option("--truth", eval.truth, "truth JSON {\"markers\": {\"CLAV\": vertex, ...}}")
      ->required();
  e->add_option("--mesh", eval.mesh, "the mesh the result refers to")->required();
  add_mesh_units_option(e, eval.mesh_options.units);
  e->add_option("--report", eval.report, "an HTML page of the result with each marker's error");
  return e;
}

CLI::App* add_priors_command(CLI::App& app, mocapreg::PriorsArgs& pri) {
  CLI::App* c = app.add_subcommand(
      "priors", "propose the first step's priors from a mesh of a standing humanoid");
  c->add_option("--mesh", pri.mesh, "mesh file (OBJ, PLY, glTF, FBX, ...)")->required();
  c->add_option("--mesh-group", pri.mesh_groups,
                "the face groups markers may land on (repeatable)");
  add_mesh_units_option(c, pri.mesh_options.units);
  c->add_option("--up", pri.up, "the mesh's up axis: auto (detected), +Y, +Z, -Y, ...")
      ->capture_default_str();
  c->add_option("--front", pri.front, "the way the body faces: auto (detected), +Z, -Y, ...")
      ->capture_default_str();
  c->add_option("-o,--output", pri.output,
                "PRIORS.json to write: the paper's 11 step-1 markers, as `register` without "
                "--priors takes them (the body fit proposes the others' places itself)")
      ->required();
  c->add_flag("--all", pri.all, "write all 41 proposals to PRIORS.json (each then a prior)");
  c->add_option("--report", pri.report, "an HTML page of all 41 proposals on the mesh");
  return c;
}

CLI::App* add_batch_command(CLI::App& app, mocapreg::BatchArgs& batch) {
  CLI::App* b = app.add_subcommand(
      "batch",
      "register every trial of a manifest CSV (trial,mesh,priors[,frames,mesh_group,"
      "mesh_units]) into a folder; rerunning resumes");
  b->add_option("manifest", batch.manifest, "MANIFEST.csv")->required();
  b->add_option("-o,--output", batch.output, "OUTDIR: one RESULT.json per trial")->required();
  b->add_option("--shard", batch.shard,
                "I/N: rows I, I+N, ... (0-based), for a Slurm array job or GNU parallel")
      ->capture_default_str();
  b->add_option("--jobs", batch.jobs, "rows registered at once")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_method_options(b, batch.request);
  b->add_flag("-q,--quiet", batch.quiet, "no line per row on standard error");
  return b;
}

CLI::App* add_report_command(CLI::App& app, mocapreg::ReportArgs& rep) {
  CLI::App* c = app.add_subcommand(
      "report", "an HTML page of a RESULT.json on its mesh, to open in a browser (offline)");
  c->add_option("result", rep.result, "RESULT.json")->required();
  c->add_option("--mesh", rep.mesh, "the mesh the result refers to")->required();
  add_mesh_units_option(c, rep.mesh_options.units);
  c->add_option("--truth", rep.truth, "truth JSON: each marker's error and true vertex too");
  c->add_option("-o,--output", rep.output, "RESULT.html to write")->required();
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocapreg: unsupervised registration of motion-capture markers on a 3D mesh"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("--threads", threads, "OpenMP threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  mocapreg::RegisterArgs reg;
  const CLI::App* r = add_register_command(app, reg);
  mocapreg::DemoArgs demo;
  const CLI::App* d = add_demo_command(app, demo);
  mocapreg::EvaluateArgs eval;
  const CLI::App* e = add_evaluate_command(app, eval);
  mocapreg::BatchArgs batch;
  const CLI::App* b = add_batch_command(app, batch);
  mocapreg::PriorsArgs pri;
  const CLI::App* p = add_priors_command(app, pri);
  mocapreg::ReportArgs rep;
  const CLI::App* h = add_report_command(app, rep);
  mocapreg::SuiteArgs suite;
  const CLI::App* s = add_suite_command(app, suite);
  std::string info_file, info_asf;
  CLI::App* i = app.add_subcommand("info", "summarise a C3D, TRC, CSV, ASF, AMC or mesh file");
  i->add_option("file", info_file, "the file")->required();
  i->add_option("--asf", info_asf, "the skeleton an AMC file needs");

  return cli_main::parse_and_run(app, "mocapreg", argc, argv, [&] {
    if (threads > 0) omp_set_num_threads(threads);
    if (*r) return mocapreg::run_register(reg);
    if (*d) return mocapreg::run_demo(demo);
    if (*e) return mocapreg::run_evaluate(eval);
    if (*h) return mocapreg::run_report(rep);
    if (*p) return mocapreg::run_priors(pri);
    if (*b) return mocapreg::run_batch(batch);
    if (*s) return mocapreg::run_suite(suite);
    if (*i) {
      std::cout << registration::describe_file(info_file, info_asf);
      return 0;
    }
    return 1;
  });
}
