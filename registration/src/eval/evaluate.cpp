#include "registration/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pgm/error.hpp"
#include "registration/registration.hpp"

namespace registration {

std::vector<MarkerError> marker_errors(const std::map<std::string, int>& found,
                                       const std::map<std::string, int>& truth,
                                       const Eigen::MatrixX3d& V, double height) {
  if (!(height > 0.0)) throw pgm::Error("evaluate: the template height must be positive");
  const auto check = [&](int v, const std::string& what) {
    if (v < 0 || v >= V.rows())
      throw pgm::Error("evaluate: " + what + " vertex " + std::to_string(v) +
                       " is out of range (the mesh has " + std::to_string(V.rows()) + " vertices)");
  };
  std::vector<MarkerError> out;
  for (const auto& [name, v] : found) {
    const auto t = truth.find(name);
    if (t == truth.end()) continue;
    check(v, name + " found");
    check(t->second, name + " true");
    const double e = (V.row(v) - V.row(t->second)).norm();
    out.push_back({name, v, t->second, e * 1000.0 * 1.75 / height});
  }
  return out;
}

ErrorSummary summarise(const std::vector<double>& errors_mm) {
  ErrorSummary s;
  s.count = errors_mm.size();
  if (errors_mm.empty()) return s;
  std::vector<double> e = errors_mm;
  std::sort(e.begin(), e.end());
  const std::size_t n = e.size();
  s.median_mm = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
  s.max_mm = e.back();
  for (double x : e) {
    s.mean_mm += x / double(n);
    s.within_20mm += x <= 20.0 ? 1.0 / double(n) : 0.0;
    s.within_50mm += x <= 50.0 ? 1.0 / double(n) : 0.0;
  }
  return s;
}

double roc_auc(const std::vector<double>& score, const std::vector<bool>& bad) {
  if (score.size() != bad.size()) throw pgm::Error("roc_auc: sizes differ");
  double wins = 0.0, pairs = 0.0;
  for (std::size_t i = 0; i < score.size(); ++i)
    for (std::size_t j = 0; j < score.size(); ++j)
      if (bad[i] && !bad[j]) {
        pairs += 1.0;
        wins += score[i] > score[j] ? 1.0 : score[i] == score[j] ? 0.5 : 0.0;
      }
  return pairs > 0.0 ? wins / pairs : NAN;
}

ErrorSummary summarise(const std::vector<MarkerError>& errors) {
  std::vector<double> e;
  for (const MarkerError& m : errors) e.push_back(m.error_mm);
  return summarise(e);
}

std::string describe_confidence(const std::vector<double>& confidence,
                                const std::vector<double>& errors_mm) {
  if (confidence.size() != errors_mm.size()) throw pgm::Error("describe_confidence: sizes differ");
  if (confidence.empty()) return "";
  std::vector<double> score;
  std::vector<bool> bad;
  std::size_t flagged = 0, flagged_bad = 0, trusted_bad = 0;
  for (std::size_t i = 0; i < confidence.size(); ++i) {
    score.push_back(1.0 - confidence[i]);
    bad.push_back(errors_mm[i] > 30.0);
    const bool trusted = confidence[i] >= kTrustedConfidence;
    flagged += !trusted;
    flagged_bad += !trusted && bad.back();
    trusted_bad += trusted && bad.back();
  }
  std::ostringstream out;
  out << "confidence of " << confidence.size()
      << " placements: area under the ROC curve for error > 30 mm: " << roc_auc(score, bad)
      << " (nan: none or all bad)\n"
      << flagged << " flagged as not to be trusted (confidence < " << kTrustedConfidence << "), "
      << flagged_bad << " of them over 30 mm; " << trusted_bad << " trusted ones over 30 mm\n";
  return out.str();
}

}  // namespace registration
