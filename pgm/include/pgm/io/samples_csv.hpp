#pragma once
// Data sets of a model's variables as CSV, for learning (learn/em.hpp) and from sampling: a header
// line naming the columns by variable index (from 0, as in the model file), then one line per
// sample with a state per column. An empty cell is a missing value; a variable with no column
// is missing everywhere (a hidden variable).
//
//   0,1,2
//   1,0,1
//   0,,1
//
// Cells may carry spaces around them; lines end in LF or CRLF; blank lines are skipped. Readers
// throw ParseError naming the file, the line and the column.

#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace pgm {

struct Samples {
  std::vector<int> columns;            // variable ids, each at most once
  std::vector<std::vector<int>> rows;  // one state per column; -1 where missing
};

// Reads samples of variables with these domain sizes: a column naming no variable, a variable
// named twice, a state out of its domain, a line with another number of cells than the header
// are ParseErrors.
Samples read_samples_csv(const std::filesystem::path& file, const std::vector<int>& cards);
Samples read_samples_csv_from(std::istream& in, const std::string& name,
                              const std::vector<int>& cards);

// Writes `samples` (missing values as empty cells), without the header line when `header` is
// false (to append rows in blocks); the path version writes atomically.
void write_samples_csv(std::ostream& out, const Samples& samples, bool header = true);
void write_samples_csv(const std::filesystem::path& file, const Samples& samples);

}  // namespace pgm
