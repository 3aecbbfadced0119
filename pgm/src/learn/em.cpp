#include "pgm/learn/em.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <string>

#include "cpt_layout.hpp"
#include "pgm/error.hpp"

namespace pgm {

namespace {

using Counts = std::vector<std::vector<double>>;  // per factor, in the table's layout

struct DistinctRow {
  std::vector<int> states;  // per column; -1 where missing
  double weight = 0.0;      // how many samples hold it
  std::size_t first = 0;    // the first sample that does, for messages
};

void check_data(const BayesNet& net, const Samples& data) {
  const auto n = static_cast<long long>(net.num_vars());
  std::vector<bool> seen(net.num_vars(), false);
  for (int v : data.columns) {
    if (v < 0 || v >= n)
      throw EvidenceError("the data has a column for variable " + std::to_string(v) +
                          ", the network variables 0 to " + std::to_string(n - 1));
    if (seen[std::size_t(v)])
      throw EvidenceError("the data has two columns for variable " + std::to_string(v));
    seen[std::size_t(v)] = true;
  }
  for (std::size_t r = 0; r < data.rows.size(); ++r) {
    const auto& row = data.rows[r];
    if (row.size() != data.columns.size())
      throw EvidenceError("sample " + std::to_string(r) + " (from 0) has " +
                          std::to_string(row.size()) + " values for " +
                          std::to_string(data.columns.size()) + " columns");
    for (std::size_t c = 0; c < row.size(); ++c)
      if (row[c] < -1 || row[c] >= net.graph().card(data.columns[c]))
        throw EvidenceError("sample " + std::to_string(r) + " (from 0) gives variable " +
                            std::to_string(data.columns[c]) + " the state " +
                            std::to_string(row[c]) + " (it has " +
                            std::to_string(net.graph().card(data.columns[c])) + ")");
  }
}

// Identical samples once each, with their count (in order of first appearance).
std::vector<DistinctRow> distinct_rows(const Samples& data) {
  std::map<std::vector<int>, std::size_t> index;
  std::vector<DistinctRow> out;
  for (std::size_t r = 0; r < data.rows.size(); ++r) {
    const auto [it, fresh] = index.try_emplace(data.rows[r], out.size());
    if (fresh) out.push_back({data.rows[r], 0.0, r});
    out[it->second].weight += 1.0;
  }
  return out;
}

// Only the starting tables can do this: after an M-step, a sample seen in the data has positive
// expected counts, so positive probability.
EvidenceError zero_probability(std::size_t sample) {
  return EvidenceError(
      "sample " + std::to_string(sample) +
      " (from 0) has probability zero under the starting tables: EM needs a start that "
      "gives every sample a positive probability (uniform tables do)");
}

Counts zero_counts(const FactorGraph& g) {
  Counts c;
  for (const auto& f : g.factors()) c.emplace_back(f.size(), 0.0);
  return c;
}

// The E-step over one range of samples with missing values: expected counts and ln P.
double expect_counts(const BayesNet& net, const std::vector<int>& columns,
                     const std::vector<DistinctRow>& rows, std::size_t begin, std::size_t end,
                     const JunctionTreeOptions& options, Counts& counts) {
  double log_likelihood = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const DistinctRow& row = rows[i];
    Evidence e;
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (row.states[c] >= 0) e.observe(columns[c], row.states[c]);
    InferenceResult r;
    try {
      r = junction_tree(net.graph(), e, Semiring::Sum, options);
    } catch (const EvidenceError&) {
      throw zero_probability(row.first);
    }
    log_likelihood += row.weight * r.log_z;
    for (std::size_t f = 0; f < counts.size(); ++f)
      for (std::size_t k = 0; k < counts[f].size(); ++k)
        counts[f][k] += row.weight * r.factor_beliefs[f][k];
  }
  return log_likelihood;
}

}  // namespace

EmResult learn_em(const BayesNet& start, const Samples& data, const EmOptions& options) {
  check_data(start, data);
  if (!(options.pseudo_count >= 0.0) || !std::isfinite(options.pseudo_count))
    throw Error("the pseudo-count must be finite and at least 0, not " +
                std::to_string(options.pseudo_count));
  const std::size_t n = start.num_vars();
  std::vector<DistinctRow> complete, partial;
  for (auto& row : distinct_rows(data)) {
    const bool full = data.columns.size() == n && std::none_of(row.states.begin(), row.states.end(),
                                                               [](int s) { return s < 0; });
    (full ? complete : partial).push_back(std::move(row));
  }
  // Samples with missing values go to a fixed number of blocks, each summed in order and the
  // blocks in order, so the counts do not depend on the number of threads. Blocks hold their own
  // counts: at most 256 MiB of them.
  std::size_t entries = 0;
  for (const auto& f : start.graph().factors()) entries += f.size();
  const std::size_t blocks = std::min<std::size_t>(
      {64, partial.size(),
       std::max<std::size_t>(1, (std::size_t{256} << 20) / 8 / std::max<std::size_t>(entries, 1))});
  JunctionTreeOptions inference = options.inference;
  inference.factor_beliefs = true;

  std::vector<detail::CptLayout> layouts;
  for (std::size_t f = 0; f < start.graph().num_factors(); ++f)
    layouts.emplace_back(start.graph().factor(f), start.child(f));

  EmResult result{start, {}, {}, 0, false};
  while (true) {
    const FactorGraph& g = result.net.graph();
    // E-step.
    Counts counts = zero_counts(g);
    double log_likelihood = 0.0;
    std::vector<int> x(n);
    for (const DistinctRow& row : complete) {
      for (std::size_t c = 0; c < n; ++c) x[std::size_t(data.columns[c])] = row.states[c];
      const double score = g.log_score(x);
      if (score == -std::numeric_limits<double>::infinity()) throw zero_probability(row.first);
      log_likelihood += row.weight * score;
      for (std::size_t f = 0; f < layouts.size(); ++f)
        counts[f][layouts[f].base_of(x) + std::size_t(x[std::size_t(result.net.child(f))]) *
                                              layouts[f].child_stride] += row.weight;
    }
    std::vector<Counts> block_counts(blocks, zero_counts(g));
    std::vector<double> block_log(blocks, 0.0);
    std::vector<std::exception_ptr> block_error(blocks);
#pragma omp parallel for schedule(dynamic)
    for (std::size_t b = 0; b < blocks; ++b) {
      try {
        block_log[b] = expect_counts(result.net, data.columns, partial, b * partial.size() / blocks,
                                     (b + 1) * partial.size() / blocks, inference, block_counts[b]);
      } catch (...) {
        block_error[b] = std::current_exception();
      }
    }
    for (std::size_t b = 0; b < blocks; ++b) {
      if (block_error[b]) std::rethrow_exception(block_error[b]);
      log_likelihood += block_log[b];
      for (std::size_t f = 0; f < counts.size(); ++f)
        for (std::size_t k = 0; k < counts[f].size(); ++k) counts[f][k] += block_counts[b][f][k];
    }
    double log_prior = 0.0;
    if (options.pseudo_count > 0.0)
      for (const auto& f : g.factors())
        for (double v : f.log_values()) log_prior += options.pseudo_count * v;
    const double objective = log_likelihood + log_prior;
    result.log_likelihood.push_back(log_likelihood);
    result.objective.push_back(objective);
    const std::size_t t = result.objective.size();
    if (t >= 2 &&
        objective - result.objective[t - 2] <= options.tolerance * (1.0 + std::abs(objective))) {
      result.converged = true;
      break;
    }
    if (result.iterations == options.max_iterations) break;

    // M-step: each row of each table, its counts plus the pseudo-count, normalised.
    std::vector<TableFactor> tables(g.factors().begin(), g.factors().end());
    for (std::size_t f = 0; f < tables.size(); ++f) {
      const auto& layout = layouts[f];
      auto values = tables[f].log_values();
      layout.for_each_row([&](std::size_t base) {
        double total = 0.0;
        for (int k = 0; k < layout.child_card; ++k)
          total += counts[f][base + std::size_t(k) * layout.child_stride] + options.pseudo_count;
        if (!(total > 0.0)) return;  // no data and no prior: the row stays
        for (int k = 0; k < layout.child_card; ++k) {
          const std::size_t i = base + std::size_t(k) * layout.child_stride;
          values[i] = std::log((counts[f][i] + options.pseudo_count) / total);
        }
      });
    }
    result.net = result.net.with_tables(std::move(tables));
    ++result.iterations;
  }
  return result;
}

}  // namespace pgm
