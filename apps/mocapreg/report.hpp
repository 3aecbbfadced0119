#pragma once
// Accuracy tables for `mocapreg evaluate` and `mocapreg demo`.

#include <iosfwd>
#include <string>
#include <vector>

#include "registration/evaluate.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

// The part name of each marker's true vertex ("" when the truth file has no parts).
std::vector<std::string> true_parts(const std::vector<registration::MarkerError>& errors,
                                    const registration::TruthFile& truth);

void print_marker_errors(std::ostream& out, const std::vector<registration::MarkerError>& errors,
                         const std::vector<std::string>& parts);
// One row: label, count, median, within 20 mm, within 50 mm, max (and seconds when >= 0).
void print_summary_header(std::ostream& out, const std::string& first_column);
void print_summary_row(std::ostream& out, const std::string& label,
                       const registration::ErrorSummary& s, double seconds = -1.0);

}  // namespace mocapreg
