// pgm-sample: exact samples of a Bayesian network (forward sampling), as the CSV that pgm-learn
// reads; optionally with cells left empty at random. Exit codes: 0 written, 2 bad input, 1
// internal error.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>

#include "../common/cli_main.hpp"
#include "pgm/error.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/learn/bayes_net.hpp"

namespace {

struct Options {
  std::string model, output;
  std::size_t count = 0;
  std::uint64_t seed = 1;
  double missing = 0.0;
};

int run(const Options& o) {
  if (!std::filesystem::exists(o.model)) throw pgm::Error(o.model + ": no such file");
  const pgm::BayesNet net = [&] {
    try {
      return pgm::BayesNet::from_uai(pgm::read_uai_model(o.model));
    } catch (const pgm::ModelError& e) {
      throw pgm::ModelError(o.model + ": " + e.what());
    }
  }();
  // Drawn and written in blocks, so that memory stays small however many samples are asked for.
  constexpr std::size_t kBlock = 1 << 16;
  pgm::Samples block;
  for (std::size_t v = 0; v < net.num_vars(); ++v) block.columns.push_back(int(v));
  // Missing completely at random, from a stream of its own so that the states stay those of
  // the same seed without --missing.
  std::mt19937_64 rng(o.seed ^ 0x5DEECE66Dull);
  std::bernoulli_distribution hidden(o.missing);
  const auto write = [&](std::ostream& out) {
    for (std::size_t first = 0; first == 0 || first < o.count; first += kBlock) {
      block.rows = pgm::forward_sample(net, std::min(kBlock, o.count - first), o.seed, first);
      if (o.missing > 0.0)
        for (auto& row : block.rows)
          for (int& x : row)
            if (hidden(rng)) x = -1;
      pgm::write_samples_csv(out, block, first == 0);
    }
  };
  cli_main::write_output(o.output, write);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pgm-sample: exact samples of a UAI BAYES model (forward sampling), as CSV"};
  Options o;
  app.add_option("model", o.model, "UAI BAYES model")->required();
  app.add_option("-n,--samples", o.count, "how many samples")
      ->required()
      ->check(CLI::Range(std::size_t(0), std::size_t(1) << 30));
  app.add_option("--seed", o.seed, "random seed (the samples depend on it only)")
      ->capture_default_str();
  app.add_option("--missing", o.missing, "share of cells left empty, at random")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("-o,--output", o.output,
                 "CSV file (default: standard output), written atomically");
  return cli_main::parse_and_run(app, "pgm-sample", argc, argv, [&] { return run(o); });
}
