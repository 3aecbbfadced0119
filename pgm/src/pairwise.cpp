#include "pgm/pairwise.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "log_math.hpp"
#include "pgm/error.hpp"

namespace pgm {

using detail::kNegInf;
using detail::max_of;

const char* to_string(MessageKernel kernel) {
  switch (kernel) {
    case MessageKernel::Auto:
      return "auto";
    case MessageKernel::Reference:
      return "reference";
    case MessageKernel::DenseTable:
      return "dense_table";
    case MessageKernel::DenseSimd:
      return "dense_simd";
    case MessageKernel::Spatial:
      return "spatial";
    case MessageKernel::Separable:
      return "separable";
  }
  return "unknown";
}

MessageKernel message_kernel_from_string(const std::string& name) {
  for (auto k : {MessageKernel::Auto, MessageKernel::Reference, MessageKernel::DenseTable,
                 MessageKernel::DenseSimd, MessageKernel::Spatial, MessageKernel::Separable})
    if (name == to_string(k)) return k;
  throw Error("unknown message kernel '" + name +
              "' (expected auto, reference, dense_table, dense_simd, spatial or separable)");
}

double PairwisePotential::max_log_psi() const {
  return INFINITY;
}

MessageKernel PairwisePotential::message(Direction dir, Semiring semiring,
                                         std::span<const double> in, std::span<double> out,
                                         const MessageOptions&) const {
  reference_message(*this, dir, semiring, in, out);
  return MessageKernel::Reference;
}

void reference_message(const PairwisePotential& psi, Direction dir, Semiring semiring,
                       std::span<const double> in, std::span<double> out) {
  const bool forward = dir == Direction::RowToCol;
  const int n_src = forward ? psi.rows() : psi.cols();
  const int n_dst = forward ? psi.cols() : psi.rows();
  if (static_cast<int>(in.size()) != n_src || static_cast<int>(out.size()) != n_dst)
    throw ModelError("message sizes do not match the potential " + psi.name());
  std::vector<int> live;  // source states not ruled out
  for (int s = 0; s < n_src; ++s)
    if (in[static_cast<std::size_t>(s)] != kNegInf) live.push_back(s);
  for (int t = 0; t < n_dst; ++t) {
    double m = kNegInf;
    for (int s : live) {
      const double v =
          in[static_cast<std::size_t>(s)] + (forward ? psi.log_psi(s, t) : psi.log_psi(t, s));
      m = std::max(m, v);
    }
    if (semiring == Semiring::Sum && m != kNegInf) {
      double sum = 0.0;
      for (int s : live)
        sum += std::exp(in[static_cast<std::size_t>(s)] +
                        (forward ? psi.log_psi(s, t) : psi.log_psi(t, s)) - m);
      m += std::log(sum);
    }
    out[static_cast<std::size_t>(t)] = m;
  }
}

TablePotential::TablePotential(int rows, int cols, std::vector<double> log_values,
                               std::size_t budget_bytes)
    : rows_(rows), cols_(cols), log_(std::move(log_values)) {
  if (rows < 1 || cols < 1) throw ModelError("a table potential needs at least one row and column");
  checked_table_bytes(VarSet{{0, rows}, {1, cols}}, budget_bytes);
  if (log_.size() != std::size_t(rows) * std::size_t(cols))
    throw ModelError("a " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " table potential needs " +
                     std::to_string(std::size_t(rows) * std::size_t(cols)) + " values, got " +
                     std::to_string(log_.size()));
  max_ = max_of(log_);
}

TablePotential::TablePotential(const TableFactor& factor, int first) : rows_(1), cols_(1) {
  const VarSet& s = factor.scope();
  if (s.size() != 2 || !s.contains(first))
    throw ModelError("a table potential needs a factor over two variables, one of them the first");
  if (s[0].id == first) {
    rows_ = s[0].card;
    cols_ = s[1].card;
    log_.assign(factor.log_values().begin(), factor.log_values().end());
    max_ = max_of(log_);
    return;
  }
  // Transpose: the factor is row-major over (s[0], s[1]) and rows must index s[1].
  rows_ = s[1].card;
  cols_ = s[0].card;
  log_.resize(factor.size());
  for (std::size_t i = 0; i < std::size_t(rows_); ++i)
    for (std::size_t j = 0; j < std::size_t(cols_); ++j)
      log_[i * std::size_t(cols_) + j] = factor[j * std::size_t(rows_) + i];
  max_ = max_of(log_);
}

MessageKernel TablePotential::message(Direction dir, Semiring semiring, std::span<const double> in,
                                      std::span<double> out, const MessageOptions& options) const {
  if (options.kernel == MessageKernel::Reference) {
    reference_message(*this, dir, semiring, in, out);
    return MessageKernel::Reference;
  }
  const bool forward = dir == Direction::RowToCol;
  const std::size_t n_src = forward ? std::size_t(rows_) : std::size_t(cols_);
  const std::size_t n_dst = forward ? std::size_t(cols_) : std::size_t(rows_);
  if (in.size() != n_src || out.size() != n_dst)
    throw ModelError("message sizes do not match a " + std::to_string(rows_) + " x " +
                     std::to_string(cols_) + " table potential");
  const std::size_t C = std::size_t(cols_);
  std::fill(out.begin(), out.end(), kNegInf);
  if (forward) {
    // out[j] = (+)_i in[i] + T[i][j]: stream the rows, contiguous in j.
    for (std::size_t i = 0; i < n_src; ++i) {
      if (in[i] == kNegInf) continue;
      const double* row = log_.data() + i * C;
      for (std::size_t j = 0; j < n_dst; ++j) out[j] = std::max(out[j], in[i] + row[j]);
    }
    if (semiring == Semiring::Sum) {
      std::vector<double> sum(n_dst, 0.0);
      for (std::size_t i = 0; i < n_src; ++i) {
        if (in[i] == kNegInf) continue;
        const double* row = log_.data() + i * C;
        for (std::size_t j = 0; j < n_dst; ++j)
          if (out[j] != kNegInf) sum[j] += std::exp(in[i] + row[j] - out[j]);
      }
      for (std::size_t j = 0; j < n_dst; ++j)
        if (out[j] != kNegInf) out[j] += std::log(sum[j]);
    }
  } else {
    // out[i] = (+)_j in[j] + T[i][j]: one contiguous row per output.
    for (std::size_t i = 0; i < n_dst; ++i) {
      const double* row = log_.data() + i * C;
      double m = kNegInf;
      for (std::size_t j = 0; j < n_src; ++j) m = std::max(m, in[j] + row[j]);
      if (semiring == Semiring::Sum && m != kNegInf) {
        double s = 0.0;
        for (std::size_t j = 0; j < n_src; ++j) s += std::exp(in[j] + row[j] - m);
        m += std::log(s);
      }
      out[i] = m;
    }
  }
  return MessageKernel::DenseTable;
}

}  // namespace pgm
