// pgm-infer: answers PR, MAR and MAP queries on UAI (.uai) and libDAI (.fg) models, writing the
// UAI result format (or JSON). Exit codes: 0 answered, 2 bad input or refused, 1 internal error.

#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../common/cli_main.hpp"
#include "pgm/error.hpp"
#include "pgm/infer/solve.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "pgm/io/uai.hpp"

namespace {

struct Options {
  std::string model, evidence, output, task = "MAR", algo = "auto", kernel = "auto";
  std::string schedule = pgm::to_string(pgm::LoopyBPOptions{}.schedule);
  bool json = false;
  int threads = 0;
  double tolerance = 1e-9, damping = 0.0, clique_mib = 1024.0;
  std::size_t max_iterations = 10000;
  pgm::GibbsOptions gibbs;
};

// The model's tables together get the clique budget (--max-clique-mib): a file declaring more is
// refused before its tables are allocated.
pgm::FactorGraph read_model(const std::filesystem::path& path, std::size_t budget_bytes) {
  if (!std::filesystem::exists(path)) throw pgm::Error(path.string() + ": no such file");
  if (path.extension() == ".fg") return pgm::read_libdai_fg(path, budget_bytes);
  return pgm::read_uai_model(path, budget_bytes).graph;
}

nlohmann::json answer_json(pgm::UaiTask task, const pgm::InferenceResult& r) {
  nlohmann::json j;
  switch (task) {
    case pgm::UaiTask::PR:
      j["log10_z"] = r.log_z / std::log(10.0);
      break;
    case pgm::UaiTask::MAR:
      j["marginals"] = r.beliefs;
      break;
    case pgm::UaiTask::MAP:
      j["map"] = r.map;
      j["log10_score"] = r.log_z / std::log(10.0);
      break;
  }
  return j;
}

// The result block for one evidence sample: the UAI solution line without the task header.
std::string solution_line(pgm::UaiTask task, const pgm::InferenceResult& r) {
  std::ostringstream os;
  pgm::write_uai_result(os, task, r);
  const std::string text = os.str();
  return text.substr(text.find('\n') + 1);
}

int run(const Options& o) {
  const auto task = pgm::uai_task_from_name(o.task);
  if (!task) throw pgm::Error("unknown task '" + o.task + "' (expected PR, MAR or MAP)");
  if (o.threads > 0) omp_set_num_threads(o.threads);

  pgm::SolveOptions solve;
  solve.algorithm = pgm::algorithm_from_string(o.algo);
  solve.loopy.schedule = pgm::loopy_schedule_from_string(o.schedule);
  solve.loopy.tolerance = o.tolerance;
  solve.loopy.damping = o.damping;
  solve.loopy.max_iterations = o.max_iterations;
  solve.loopy.messages.kernel = solve.tree.messages.kernel = solve.trws.messages.kernel =
      pgm::message_kernel_from_string(o.kernel);
  solve.trws.max_iterations = o.max_iterations;
  solve.gibbs = o.gibbs;
  if (solve.algorithm == pgm::Algorithm::Gibbs && *task == pgm::UaiTask::PR)
    throw pgm::Error("Gibbs sampling does not estimate Z: use it for MAR");
  if (!(o.clique_mib > 0)) throw pgm::Error("--max-clique-mib must be positive");
  solve.junction_tree.max_clique_bytes = static_cast<std::size_t>(o.clique_mib * 1024 * 1024);

  const auto start = std::chrono::steady_clock::now();
  const pgm::FactorGraph graph = read_model(o.model, solve.junction_tree.max_clique_bytes);
  std::vector<pgm::Evidence> samples{pgm::Evidence{}};
  if (!o.evidence.empty()) {
    if (!std::filesystem::exists(o.evidence)) throw pgm::Error(o.evidence + ": no such file");
    samples = pgm::read_uai_evidence(o.evidence, graph);
  }
  const auto semiring = *task == pgm::UaiTask::MAP ? pgm::Semiring::Max : pgm::Semiring::Sum;

  std::vector<pgm::InferenceResult> results;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    try {
      results.push_back(pgm::solve(graph, samples[s], semiring, solve));
    } catch (const pgm::EvidenceError& e) {
      throw pgm::Error((o.evidence.empty() ? o.model : o.evidence) + ": " + e.what());
    }
    const auto& r = results.back();
    std::cerr << "pgm-infer: " << r.algorithm << (r.exact ? " (exact)" : " (approximate");
    if (!r.exact)
      std::cerr << (r.converged ? ", converged" : ", NOT converged") << " after " << r.iterations
                << " iterations, residual " << r.residual << ")";
    if (r.algorithm == "gibbs")
      std::cerr << ", R-hat " << r.r_hat << ", effective samples " << r.ess;
    if (std::isfinite(r.bound))
      std::cerr << ", bound " << r.bound << " (gap " << r.bound - r.log_z << ")";
    std::cerr << '\n';
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  auto write = [&](std::ostream& out) {
    if (o.json) {
      nlohmann::json j;
      j["task"] = std::string(pgm::uai_task_name(*task));
      j["model"] = o.model;
      j["time_s"] = seconds;
      for (const auto& r : results) {
        nlohmann::json a = answer_json(*task, r);
        a["algorithm"] = r.algorithm;
        a["exact"] = r.exact;
        a["converged"] = r.converged;
        a["iterations"] = r.iterations;
        a["residual"] = r.residual;
        a["kernels"] = r.kernels;
        if (std::isfinite(r.r_hat))  // Gibbs: across chains; null when they stay apart
          a["r_hat"] = r.r_hat;
        else if (r.algorithm == "gibbs")
          a["r_hat"] = nullptr;
        if (std::isfinite(r.ess)) a["effective_samples"] = r.ess;
        if (std::isfinite(r.bound)) {  // TRW-S: the score is within `gap` of the optimum
          a["log10_bound"] = r.bound / std::log(10.0);
          a["log10_gap"] = (r.bound - r.log_z) / std::log(10.0);
        }
        j["answers"].push_back(a);
      }
      out << j.dump(1) << '\n';
    } else if (results.size() == 1) {
      pgm::write_uai_result(out, *task, results[0]);
    } else {
      // UAI 2010 / PIC2011 layout: the task, the number of samples, one solution per sample.
      out << pgm::uai_task_name(*task) << '\n' << results.size() << '\n';
      for (const auto& r : results) out << solution_line(*task, r);
    }
  };
  cli_main::write_output(o.output, write);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pgm-infer: exact and approximate inference on UAI and libDAI models"};
  Options o;
  app.add_option("model", o.model, "model file (.uai or .fg)")->required();
  app.add_option("--evid", o.evidence, "UAI evidence file (any dialect)");
  app.add_option("--task", o.task, "PR (log10 Z), MAR (marginals) or MAP (assignment)")->required();
  app.add_option("--algo", o.algo,
                 "auto, tree, jtree, loopy, brute, trws (MAP only) or gibbs (MAR only)")
      ->capture_default_str();
  app.add_option("-o,--output", o.output, "output file (default: standard output)");
  app.add_flag("--json", o.json, "write JSON with the algorithm, convergence and timing");
  app.add_option("--threads", o.threads, "OpenMP threads (default: all cores)");
  app.add_option("--schedule", o.schedule, "loopy BP schedule: residual or flooding")
      ->capture_default_str();
  app.add_option("--tol", o.tolerance, "loopy BP tolerance (message max-norm)")
      ->capture_default_str();
  app.add_option("--max-iter", o.max_iterations, "loopy BP and TRW-S iteration cap")
      ->capture_default_str();
  app.add_option("--damping", o.damping, "loopy BP damping in [0, 1)")->capture_default_str();
  app.add_option("--chains", o.gibbs.chains, "Gibbs: independent chains")
      ->check(CLI::Range(std::size_t(1), std::size_t(1024)))
      ->capture_default_str();
  app.add_option("--samples", o.gibbs.samples, "Gibbs: kept sweeps per chain")
      ->check(CLI::Range(std::size_t(1), std::size_t(1) << 32))
      ->capture_default_str();
  app.add_option("--burn-in", o.gibbs.burn_in, "Gibbs: sweeps dropped first")
      ->capture_default_str();
  app.add_option("--thin", o.gibbs.thin, "Gibbs: keep every N-th sweep")
      ->check(CLI::Range(std::size_t(1), std::size_t(1) << 20))
      ->capture_default_str();
  app.add_option("--seed", o.gibbs.seed, "Gibbs: chain c uses seed + c")->capture_default_str();
  app.add_option("--block-states", o.gibbs.block_states,
                 "Gibbs: draw each factor of at most this many joint states as a block (0: off)")
      ->capture_default_str();
  app.add_option("--max-clique-mib", o.clique_mib, "junction tree: largest clique table allowed")
      ->capture_default_str();
  app.add_option("--kernel", o.kernel, "message kernel: auto, reference, dense_table, ...")
      ->capture_default_str();
  return cli_main::parse_and_run(app, "pgm-infer", argc, argv, [&] { return run(o); });
}
