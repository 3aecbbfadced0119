#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "../infer/log_kernels.hpp"
#include "lower_envelope.hpp"
#include "message_common.hpp"
#include "pgm/potentials.hpp"

namespace pgm {

namespace {

void check_scalars(const std::vector<double>& v, const char* which) {
  if (v.empty()) throw ModelError(std::string("a separable potential needs ") + which);
  if (v.size() > std::size_t(std::numeric_limits<int>::max()))
    throw ModelError("separable potential: too many states");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw ModelError(std::string("separable potential: ") + which + " value " +
                       std::to_string(i) + " is not finite");
}

std::vector<int> sorted_order(const std::vector<double>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return v[std::size_t(a)] < v[std::size_t(b)]; });
  return order;
}

// The live sources in ascending order of their scalar.
struct SortedLive {
  std::vector<int> state;
  std::vector<double> x, in;
};

SortedLive sorted_live(const std::vector<double>& x, const std::vector<int>& order,
                       std::span<const double> in) {
  SortedLive l;
  for (int s : order) {
    const double v = in[std::size_t(s)];
    if (v == detail::kNegInf) continue;
    l.state.push_back(s);
    l.x.push_back(x[std::size_t(s)]);
    l.in.push_back(v);
  }
  return l;
}

// out[t] = (+)_s in[s] + f(x_s + y_t). Max: the parabola envelope, exact. Sum: the max, then
// the terms inside the window around the peak where they can still matter (sum_cutoff).
void separable_message(const std::vector<double>& x, const std::vector<int>& x_order,
                       const std::vector<double>& y, const GaussianProfile& f, Semiring semiring,
                       std::span<const double> in, std::span<double> out, std::span<int> argmax,
                       double sum_tolerance) {
  const SortedLive live = sorted_live(x, x_order, in);
  if (live.state.empty()) {
    std::fill(out.begin(), out.end(), detail::kNegInf);
    std::fill(argmax.begin(), argmax.end(), -1);
    return;
  }
  const double c = 1.0 / (2.0 * f.delta * f.delta);
  const detail::ParabolaEnvelope envelope(live.x, live.in, c);
  const double max_in = *std::max_element(live.in.begin(), live.in.end());
  const double cut = detail::sum_cutoff(live.state.size(), sum_tolerance);
  const int n_dst = static_cast<int>(out.size());
#pragma omp parallel if (n_dst > 1024)
  {
    std::vector<double> terms(semiring == Semiring::Sum ? live.state.size() : 0);
#pragma omp for schedule(static)
    for (int t = 0; t < n_dst; ++t) {
      const double yt = y[std::size_t(t)];
      const std::size_t k = envelope.best_at(f.a - yt);
      double m = live.in[k] + f(live.x[k] + yt);
      if (semiring == Semiring::Sum) {
        // in_s + f(x_s + y) <= max_in - c (x_s - q)^2: outside q +- w it is below m - cut.
        const double w = std::sqrt(std::max(0.0, max_in - m + cut) / c);
        const double q = f.a - yt;
        const auto lo = std::lower_bound(live.x.begin(), live.x.end(), q - w) - live.x.begin();
        const auto hi = std::upper_bound(live.x.begin(), live.x.end(), q + w) - live.x.begin();
        std::size_t n_terms = 0;
        for (auto s = std::size_t(lo); s < std::size_t(hi); ++s)
          terms[n_terms++] = live.in[s] + f(live.x[s] + yt);
        m += std::log(detail::run_sum_exp(terms.data(), m, n_terms));
      }
      out[std::size_t(t)] = m;
      if (!argmax.empty()) argmax[std::size_t(t)] = live.state[k];
    }
  }
}

}  // namespace

SeparablePotential::SeparablePotential(std::vector<double> g, std::vector<double> h,
                                       GaussianProfile profile)
    : profile_(profile), g_(std::move(g)), h_(std::move(h)) {
  detail::check_profile(profile);
  check_scalars(g_, "row values g");
  check_scalars(h_, "column values h");
  g_order_ = sorted_order(g_);
  h_order_ = sorted_order(h_);
}

MessageKernel SeparablePotential::message(Direction dir, Semiring semiring,
                                          std::span<const double> in, std::span<double> out,
                                          const MessageOptions& options) const {
  detail::check_message_sizes(*this, dir, in, out);
  if (options.kernel == MessageKernel::Reference) {
    reference_message(*this, dir, semiring, in, out);
    return MessageKernel::Reference;
  }
  if (options.kernel != MessageKernel::Auto && options.kernel != MessageKernel::Separable)
    detail::throw_unsupported(*this, options.kernel);
  const bool forward = dir == Direction::RowToCol;
  separable_message(forward ? g_ : h_, forward ? g_order_ : h_order_, forward ? h_ : g_, profile_,
                    semiring, in, out, {}, options.sum_tolerance);
  return MessageKernel::Separable;
}

MessageKernel SeparablePotential::max_message_with_argmax(Direction dir, std::span<const double> in,
                                                          std::span<double> out,
                                                          std::span<int> argmax,
                                                          const MessageOptions& options) const {
  detail::check_message_sizes(*this, dir, in, out);
  if (argmax.size() != out.size())
    throw ModelError("separable potential: the argmax needs one entry per target state");
  if (options.kernel != MessageKernel::Auto && options.kernel != MessageKernel::Separable)
    detail::throw_unsupported(*this, options.kernel);
  const bool forward = dir == Direction::RowToCol;
  separable_message(forward ? g_ : h_, forward ? g_order_ : h_order_, forward ? h_ : g_, profile_,
                    Semiring::Max, in, out, argmax, 0.0);
  return MessageKernel::Separable;
}

}  // namespace pgm
