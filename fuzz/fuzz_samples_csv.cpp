// libFuzzer target: samples CSV files (pgm-learn's data), for the variables of the evidence
// model, from memory; what reads back is written and read again, and must give the same.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/samples_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<int> cards = fuzz_support::evidence_model().cards();
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader([&] {
    const pgm::Samples s = pgm::read_samples_csv_from(in, "fuzz.csv", cards);
    std::stringstream again;
    pgm::write_samples_csv(again, s);
    const pgm::Samples back = pgm::read_samples_csv_from(again, "again.csv", cards);
    // With one column, a missing cell is a blank line once written, and blank lines are skipped.
    std::vector<std::vector<int>> expected;
    for (const auto& row : s.rows)
      if (s.columns.size() != 1 || row[0] >= 0) expected.push_back(row);
    if (back.columns != s.columns || back.rows != expected) std::abort();
  });
}
