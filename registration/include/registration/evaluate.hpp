#pragma once
// Accuracy of a registration against ground truth: per marker, the distance on the template
// between the found vertex and the true one, in millimetres scaled to a 1.75 m body (so that
// bodies of other heights compare), and summaries of those errors.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace registration {

struct MarkerError {
  std::string name;
  int found = -1, truth = -1;  // vertices
  double error_mm = 0.0;       // |V[found] - V[truth]|, scaled to a 1.75 m body
};

struct ErrorSummary {
  std::size_t count = 0;
  double mean_mm = 0.0, median_mm = 0.0, max_mm = 0.0;
  double within_20mm = 0.0, within_50mm = 0.0;  // fractions of count
};

// Errors of the markers `found` names that `truth` also names (marker -> vertex), with V the
// template's vertices (metres) and `height` its height (metres). Throws pgm::Error on a vertex
// out of range or a non-positive height.
std::vector<MarkerError> marker_errors(const std::map<std::string, int>& found,
                                       const std::map<std::string, int>& truth,
                                       const Eigen::MatrixX3d& V, double height);

ErrorSummary summarise(const std::vector<double>& errors_mm);

// Area under the ROC curve of `score` for telling the `bad` cases from the others: the chance
// that a bad case scores higher than a good one (ties count half). NaN without both kinds.
// For a confidence c, score with 1 - c and call a placement bad when its error is over 30 mm.
double roc_auc(const std::vector<double>& score, const std::vector<bool>& bad);
ErrorSummary summarise(const std::vector<MarkerError>& errors);

// How well confidences (0-1) tell good placements from bad ones (error over 30 mm): the ROC area,
// and how many placements fall under kTrustedConfidence (registration.hpp) and how many bad ones
// do not. Two lines of text for a report; "" when `confidence` is empty.
std::string describe_confidence(const std::vector<double>& confidence,
                                const std::vector<double>& errors_mm);

}  // namespace registration
