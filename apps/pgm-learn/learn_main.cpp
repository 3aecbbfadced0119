// pgm-learn: learns a Bayesian network's tables from a CSV of samples with missing values (EM),
// writing the network back as a UAI BAYES model. Exit codes: 0 learned, 2 bad input, 1 internal
// error.

#include <omp.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/cli_main.hpp"
#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/learn/em.hpp"

namespace {

struct Options {
  std::string model, data, output, init = "model", trace;
  double clique_mib = 1024.0;
  bool json = false;
  int threads = 0;
  pgm::EmOptions em;
};

int run(Options o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  for (const auto& file : {o.model, o.data})
    if (!std::filesystem::exists(file)) throw pgm::Error(file + ": no such file");
  const auto budget = std::size_t(o.clique_mib * 1024 * 1024);
  o.em.inference.max_clique_bytes = budget;
  const pgm::BayesNet start = [&] {
    const pgm::UaiModel model = pgm::read_uai_model(o.model, budget);
    try {
      return o.init == "uniform" ? pgm::BayesNet::structure_from_uai(model)
                                 : pgm::BayesNet::from_uai(model);
    } catch (const pgm::ModelError& e) {
      throw pgm::ModelError(
          o.model + ": " + e.what() +
          (o.init == "model" ? " (--init uniform takes only the structure)" : ""));
    }
  }();
  const pgm::Samples data = pgm::read_samples_csv(o.data, start.graph().cards());
  const pgm::EmResult r = [&] {
    try {
      return pgm::learn_em(start, data, o.em);
    } catch (const pgm::EvidenceError& e) {
      throw pgm::EvidenceError(o.data + ": " + e.what());
    }
  }();

  pgm::write_uai_model(std::filesystem::path(o.output), r.net.to_uai());
  if (!o.trace.empty())
    pgm::write_file_atomically(o.trace, [&](std::ostream& out) {
      out.precision(17);
      out << "iteration,log_likelihood,objective\n";
      for (std::size_t t = 0; t < r.objective.size(); ++t)
        out << t << ',' << r.log_likelihood[t] << ',' << r.objective[t] << '\n';
    });
  if (o.json) {
    nlohmann::json j{{"samples", data.rows.size()}, {"iterations", r.iterations},
                     {"converged", r.converged},    {"log_likelihood", r.log_likelihood},
                     {"objective", r.objective},    {"output", o.output}};
    std::cout << j.dump(2) << '\n';
  }
  std::cerr << "pgm-learn: " << data.rows.size() << " samples, " << r.iterations
            << " EM iterations, " << (r.converged ? "converged" : "stopped at --max-iter")
            << "; ln P(data) " << r.log_likelihood.front() << " -> " << r.log_likelihood.back()
            << "; wrote " << o.output << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "pgm-learn: a Bayesian network's tables from data with missing values (EM), as a UAI "
      "BAYES model"};
  Options o;
  app.add_option("model", o.model, "UAI BAYES model: the structure (and the starting tables)")
      ->required();
  app.add_option("data", o.data,
                 "CSV of samples: a header of variable indices, a state per cell, empty = missing")
      ->required();
  app.add_option("-o,--output", o.output, "learned model (.uai), written atomically")->required();
  app.add_option("--init", o.init, "starting tables: model (the file's) or uniform")
      ->check(CLI::IsMember({"model", "uniform"}))
      ->capture_default_str();
  app.add_option("--pseudo-count", o.em.pseudo_count,
                 "Dirichlet pseudo-count added to every table entry (0: maximum likelihood)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-iter", o.em.max_iterations, "EM iterations at most")->capture_default_str();
  app.add_option("--tol", o.em.tolerance, "stop when an iteration gains less (relative)")
      ->capture_default_str();
  app.add_option("--trace", o.trace, "CSV of ln P(data) and the objective per iteration");
  app.add_flag("--json", o.json, "print the traces and convergence as JSON");
  app.add_option("--threads", o.threads, "OpenMP threads (default: all cores)");
  app.add_option("--max-clique-mib", o.clique_mib, "junction tree: largest clique table allowed")
      ->capture_default_str();
  return cli_main::parse_and_run(app, "pgm-learn", argc, argv, [&] { return run(o); });
}
