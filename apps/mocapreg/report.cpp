#include "report.hpp"

#include <cstdio>
#include <ostream>

namespace mocapreg {

std::vector<std::string> true_parts(const std::vector<registration::MarkerError>& errors,
                                    const registration::TruthFile& truth) {
  std::vector<std::string> out;
  for (const auto& e : errors) {
    const auto v = std::size_t(e.truth);
    out.push_back(v < truth.vertex_part.size() ? truth.parts[std::size_t(truth.vertex_part[v])]
                                               : "");
  }
  return out;
}

void print_marker_errors(std::ostream& out, const std::vector<registration::MarkerError>& errors,
                         const std::vector<std::string>& parts) {
  char line[160];
  std::snprintf(line, sizeof line, "%-8s %8s %8s %10s  %s\n", "marker", "found", "true", "error_mm",
                "part");
  out << line;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const auto& e = errors[k];
    std::snprintf(line, sizeof line, "%-8s %8d %8d %10.1f  %s\n", e.name.c_str(), e.found, e.truth,
                  e.error_mm, k < parts.size() ? parts[k].c_str() : "");
    out << line;
  }
}

void print_summary_header(std::ostream& out, const std::string& first_column) {
  char line[160];
  std::snprintf(line, sizeof line, "%-22s %7s %9s %7s %7s %8s %8s\n", first_column.c_str(),
                "markers", "median_mm", "<=20mm", "<=50mm", "max_mm", "time_s");
  out << line;
}

void print_summary_row(std::ostream& out, const std::string& label,
                       const registration::ErrorSummary& s, double seconds) {
  char line[160], time[32] = "";
  if (seconds >= 0.0) std::snprintf(time, sizeof time, "%8.2f", seconds);
  std::snprintf(line, sizeof line, "%-22s %7zu %9.1f %6.0f%% %6.0f%% %8.1f %s\n", label.c_str(),
                s.count, s.median_mm, 100.0 * s.within_20mm, 100.0 * s.within_50mm, s.max_mm, time);
  out << line;
}

}  // namespace mocapreg
