// libFuzzer target: UAI model files (MARKOV, BAYES), from memory, under a model budget that
// keeps every accepted file well inside libFuzzer's memory limit. A model that reads is also
// taken as a Bayesian network, and one that is gets two forward samples.

#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/learn/bayes_net.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader([&] {
    const pgm::UaiModel model =
        pgm::read_uai_model_from(in, "fuzz.uai", fuzz_support::kModelBudgetBytes);
    if (model.type != "BAYES") return;
    (void)pgm::forward_sample(pgm::BayesNet::from_uai(model), 2, 1);
  });
}
