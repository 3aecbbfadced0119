#include "suite_command.hpp"

#include "progress_line.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "pgm/error.hpp"
#include "registration/evaluate.hpp"
#include "registration/subjects.hpp"
#include "report.hpp"

namespace mocapreg {

using namespace registration;

namespace {

struct Pooled {
  std::vector<double> errors, confidence;
  double seconds = 0.0;
  std::size_t frames = 0;
  void add(const CaseErrors& c) {
    errors.insert(errors.end(), c.errors_mm.begin(), c.errors_mm.end());
    confidence.insert(confidence.end(), c.confidence.begin(), c.confidence.end());
    seconds += c.seconds;
    frames += c.frames;
  }
};

double auc(const Pooled& p) {
  if (p.confidence.empty() || p.confidence.front() < 0.0) return NAN;
  std::vector<double> score;
  std::vector<bool> bad;
  for (std::size_t k = 0; k < p.errors.size(); ++k) {
    score.push_back(1.0 - p.confidence[k]);
    bad.push_back(p.errors[k] > 30.0);
  }
  return roc_auc(score, bad);
}

void header() {
  std::printf("%-30s %-12s %7s %9s %7s %7s %8s %8s %6s\n", "case", "method", "markers", "median_mm",
              "<=20mm", "<=50mm", "max_mm", "s/frame", "AUC30");
}

void row(const std::string& label, const std::string& method, const Pooled& p) {
  const ErrorSummary s = summarise(p.errors);
  std::printf("%-30s %-12s %7zu %9.1f %6.0f%% %6.0f%% %8.1f %8.2f %6.2f\n", label.c_str(),
              method.c_str(), s.count, s.median_mm, 100.0 * s.within_20mm, 100.0 * s.within_50mm,
              s.max_mm, p.frames ? p.seconds / double(p.frames) : 0.0, auc(p));
}

void run_method(const BaseBody& base, const SuiteArgs& args, Method method_value) {
  const std::string method = to_string(method_value);
  SuiteOptions o;
  o.half = args.half == "dev" ? Half::Development : Half::Test;
  o.registration = args.request.options;
  o.registration.method = method_value;
  o.trial_frames = args.trial_frames;
  o.priors = suite_priors_from_string(args.priors);
  if (!args.quiet) o.progress = progress_line("");
  const SuiteReport report = run_subject_suite(base, o);
  Pooled own, shaped, trials;
  own.add(report.own_rest);
  for (const auto& c : report.shaped) shaped.add(c);
  for (const auto& c : report.trials) trials.add(c);
  row("own rest pose", method, own);
  const auto print_errors = [](const CaseErrors& c) {
    std::string line = "    errors:";
    for (std::size_t k = 0; k < c.markers.size(); ++k)
      line += " " + c.markers[k] + "=" + std::to_string(int(std::lround(c.errors_mm[k])));
    std::puts(line.c_str());
  };
  if (args.per_case) print_errors(report.own_rest);
  row("shaped, frame by frame", method, shaped);
  if (!report.trials.empty()) row("shaped, walking trial fused", method, trials);
  if (args.per_case)
    for (const auto& c : report.shaped) {
      Pooled one;
      one.add(c);
      row("  " + c.name.substr(c.name.find('/') + 1), method, one);
      print_errors(c);
    }
  if (!args.real) return;
  // Against the fixed landmarks, and against the subject's own share of the way along the bone
  // for the markers the guide places only somewhere along a segment (own_share_landmarks).
  Pooled first, chosen, first_own, chosen_own;
  std::vector<double> spread;
  double worst = 1.0, worst_own = 1.0;
  std::size_t trusted = 0, trusted_in = 0, trusted_in_own = 0;
  for (const auto& t : run_real_trials(base, args.data, o)) {
    first.add(t.first);
    chosen.add(t.chosen);
    first_own.add(t.first_own);
    chosen_own.add(t.chosen_own);
    spread.insert(spread.end(), t.spread_mm.begin(), t.spread_mm.end());
    for (const CaseErrors* c : {&t.first, &t.chosen})
      worst = std::min(worst, summarise(c->errors_mm).within_50mm);
    for (const CaseErrors* c : {&t.first_own, &t.chosen_own})
      worst_own = std::min(worst_own, summarise(c->errors_mm).within_50mm);
    for (const auto& [fixed, own] : {std::pair{&t.first, &t.first_own}, {&t.chosen, &t.chosen_own}})
      for (std::size_t k = 0; k < fixed->errors_mm.size(); ++k)
        if (fixed->confidence[k] >= kTrustedConfidence) {
          ++trusted;
          trusted_in += fixed->errors_mm[k] <= 50.0;
          trusted_in_own += own->errors_mm[k] <= 50.0;
        }
    if (args.per_case)
      for (const CaseErrors* c : {&t.first, &t.first_own, &t.chosen, &t.chosen_own}) {
        Pooled one;
        one.add(*c);
        row("  " + c->name + (c == &t.first_own || c == &t.chosen_own ? ", own share" : ""), method,
            one);
        print_errors(*c);
      }
  }
  row("real trials, frame 0", method, first);
  row("real trials, least flexion", method, chosen);
  row("real, frame 0, own share", method, first_own);
  row("real, least flexion, own share", method, chosen_own);
  std::sort(spread.begin(), spread.end());
  const auto percent = [](std::size_t n, std::size_t of) {
    return of ? 100.0 * double(n) / double(of) : 0.0;
  };
  std::printf(
      "%-30s %-12s worst trial %.0f%% within 50 mm (own share %.0f%%); median spread over 10 "
      "frames %.1f mm; %zu trusted, %.0f%% of them within 50 mm (own share %.0f%%)\n",
      "real trials", method.c_str(), 100.0 * worst, 100.0 * worst_own,
      spread.empty() ? 0.0 : spread[spread.size() / 2], trusted, percent(trusted_in, trusted),
      percent(trusted_in_own, trusted));
}

}  // namespace

int run_suite(const SuiteArgs& args) {
  if (args.half != "dev" && args.half != "test")
    throw pgm::Error("--half must be dev or test, not '" + args.half + "'");
  if (!args.request.marker_set.empty())
    throw pgm::Error(
        "--marker-set: the suite's landmarks are the CMU41 markers, so it registers "
        "with the built-in set");
  const BaseBody base = load_base_body(args.data);
  std::printf(
      "subjects the project did not make, %s half, onto %s/mesh/base.obj (errors in mm on "
      "it; real trials against the landmarks)\n",
      args.half.c_str(), args.data.c_str());
  header();
  const Method method = args.request.options.method;
  run_method(base, args, method);
  if (args.compare && method != Method::Paper) run_method(base, args, Method::Paper);
  return 0;
}

}  // namespace mocapreg
