// The dense kernel: every live source against every target, first in float (vectorised), then
// the few sources that float cannot rule out again in double, so the max is exact.

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../infer/log_kernels.hpp"
#include "kd_boxes.hpp"
#include "message_common.hpp"

namespace pgm::detail {

namespace {

constexpr int kChunk = 128;  // sources per float pass (in L1), and per chunk maximum

// A bound on |v_float - v_exact| for v = in + f(|p - q|), from the float roundings of the
// coordinates (relative u), the differences, squares, root and profile (a few u each).
// Generous factors: the bound only decides which sources are re-checked in double.
double float_error_bound(const PointTree& src, const PointTree& dst, const GaussianProfile& f,
                         double max_abs_in) {
  constexpr double u = 0x1p-24;
  const double R = std::max(src.max_abs, dst.max_abs);
  const double S = std::abs(f.a) + 4.0 * R;  // bounds |a - r|: r <= 2 sqrt(3) R
  const double c2 = 1.0 / (2.0 * f.delta * f.delta);
  const double e_s = 32.0 * u * R + 3.0 * u * S;
  const double e_t = c2 * ((2.0 * S + e_s) * e_s + 4.0 * u * (S + e_s) * (S + e_s));
  return e_t + 2.0 * u * max_abs_in + 2.0 * u * c2 * (S + e_s) * (S + e_s);
}

struct LiveSources {
  std::vector<int> state;
  std::vector<float> x, y, z, in;
};

LiveSources gather_live(const PointTree& src, std::span<const double> in) {
  LiveSources l;
  l.state = live_states(in);
  for (int s : l.state) {
    const auto k = std::size_t(s);
    l.x.push_back(src.fx[k]);
    l.y.push_back(src.fy[k]);
    l.z.push_back(src.fz[k]);
    l.in.push_back(static_cast<float>(in[k]));
  }
  return l;
}

// v[k] = in[k] + f(|p_k - q|) in float for every live source, and the max of each chunk of
// kChunk sources (so later scans skip whole chunks); returns the overall max.
float float_values(const LiveSources& l, float qx, float qy, float qz, float a, float neg_c2,
                   float* v, float* chunk_max) {
  const int n = static_cast<int>(l.state.size());
  float overall = -std::numeric_limits<float>::infinity();
  for (int b = 0; b < n; b += kChunk) {
    const int len = std::min(kChunk, n - b);
    const float *x = l.x.data() + b, *y = l.y.data() + b, *z = l.z.data() + b,
                *in = l.in.data() + b;
    float* vb = v + b;
#pragma omp simd
    for (int k = 0; k < len; ++k) {
      const float dx = x[k] - qx, dy = y[k] - qy, dz = z[k] - qz;
      vb[k] = dx * dx + dy * dy + dz * dz;
    }
    for (int k = 0; k < len; ++k) vb[k] = std::sqrt(vb[k]);  // vectorised: -fno-math-errno
    float m = -std::numeric_limits<float>::infinity();
#pragma omp simd reduction(max : m)
    for (int k = 0; k < len; ++k) {
      const float s = a - vb[k];
      vb[k] = in[k] + neg_c2 * s * s;
      m = vb[k] > m ? vb[k] : m;
    }
    chunk_max[b / kChunk] = m;
    overall = std::max(overall, m);
  }
  return overall;
}

// Calls use(k) for every source whose float value is at least `floor`.
template <class Use>
void for_each_at_least(const std::vector<float>& v, const std::vector<float>& chunk_max,
                       double floor, const Use& use) {
  const int n = static_cast<int>(v.size());
  for (int b = 0; b < n; b += kChunk) {
    if (chunk_max[std::size_t(b / kChunk)] < floor) continue;
    const int end = std::min(n, b + kChunk);
    for (int k = b; k < end; ++k)
      if (v[std::size_t(k)] >= floor) use(k);
  }
}

}  // namespace

void dense_simd_message(const PointTree& src, const PointTree& dst, const GaussianProfile& f,
                        Semiring semiring, std::span<const double> in, std::span<double> out,
                        std::span<int> argmax, double sum_tolerance) {
  const LiveSources live = gather_live(src, in);
  const int n_live = static_cast<int>(live.state.size());
  auto exact = [&](int s, int t) {
    return f(point_distance(src.x[std::size_t(s)], src.y[std::size_t(s)], src.z[std::size_t(s)],
                            dst.x[std::size_t(t)], dst.y[std::size_t(t)], dst.z[std::size_t(t)]));
  };
  double max_abs_in = 0.0;
  for (int s : live.state) max_abs_in = std::max(max_abs_in, std::abs(in[std::size_t(s)]));
  const double err = float_error_bound(src, dst, f, max_abs_in);
  // Values beyond float range (a tiny delta, huge messages) would break the float pass.
  const bool float_ok = std::isfinite(err) && max_abs_in < 1e30 &&
                        1.0 / (2.0 * f.delta * f.delta) < 1e30 && std::abs(f.a) < 1e30;
  if (n_live <= kFewLiveSources || !float_ok) {
    direct_message(live.state, semiring, in, out, argmax, exact);
    return;
  }
  // A source whose float value is more than 2 err below the float max cannot be the max.
  const double recheck = 3.0 * err;
  const double cut = sum_cutoff(live.state.size(), sum_tolerance);
  const float a = static_cast<float>(f.a);
  const float neg_c2 = static_cast<float>(-1.0 / (2.0 * f.delta * f.delta));
  const int n_dst = static_cast<int>(out.size());
#pragma omp parallel if (double(n_live) * n_dst > 1e5)
  {
    // This thread's float values, and exact values of the sum terms kept.
    std::vector<float> v(static_cast<std::size_t>(n_live));
    std::vector<float> chunk_max(v.size() / kChunk + 1);
    std::vector<double> terms(semiring == Semiring::Sum ? v.size() : 0);
#pragma omp for schedule(dynamic, 16)
    for (int t = 0; t < n_dst; ++t) {
      const auto ti = std::size_t(t);
      const double fmax = float_values(live, dst.fx[ti], dst.fy[ti], dst.fz[ti], a, neg_c2,
                                       v.data(), chunk_max.data());
      double m = kNegInf;
      int arg = -1;
      for_each_at_least(v, chunk_max, fmax - recheck, [&](int k) {
        const int s = live.state[std::size_t(k)];
        const double e = in[std::size_t(s)] + exact(s, t);
        if (e > m) m = e, arg = s;
      });
      if (semiring == Semiring::Sum) {
        // Terms below m - cut (by a float value err below it) add at most tol of the sum.
        std::size_t n_terms = 0;
        for_each_at_least(v, chunk_max, m - cut - err, [&](int k) {
          const int s = live.state[std::size_t(k)];
          const double e = in[std::size_t(s)] + exact(s, t);
          terms[n_terms++] = e;
        });
        m += std::log(run_sum_exp(terms.data(), m, n_terms));
      }
      out[ti] = m;
      if (!argmax.empty()) argmax[ti] = arg;
    }
  }
}

}  // namespace pgm::detail
