#include "pgm/io/libdai_fg.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "io/table_layout.hpp"
#include "io/tokenizer.hpp"
#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"

namespace pgm {

namespace {

using io_detail::Token;
using io_detail::Tokenizer;

// A factor as the file gives it, before labels are numbered.
struct RawFactor {
  std::vector<long long> labels;
  std::vector<int> cards;
  std::vector<std::pair<std::size_t, double>> entries;  // linear index (first fastest), value
  std::size_t states = 1;
};

struct LabelInfo {
  int card = 0;
  std::size_t factor = 0;
  std::size_t line = 0;
};

std::string factor_name(std::size_t f, std::size_t m) {
  return "factor " + std::to_string(f) + " (of " + std::to_string(m) + ")";
}

FactorGraph parse_fg(Tokenizer& in, std::size_t budget_bytes) {
  const auto m = static_cast<std::size_t>(in.next_int("the number of factors", 0));
  std::vector<RawFactor> raw;
  std::map<long long, LabelInfo> labels;
  // The model's tables all together, checked against the budget as each factor's domain sizes
  // are read, before anything is allocated for it: 30 bytes can declare a 2 GB table.
  const std::size_t max_entries = budget_bytes / sizeof(double);
  std::size_t total = 0;
  for (std::size_t f = 0; f < m; ++f) {
    const std::string name = factor_name(f, m);
    RawFactor factor;
    const auto k = in.next_int("the number of variables of " + name, 0, INT_MAX);
    for (long long j = 0; j < k; ++j) {
      const Token t = in.next("label " + std::to_string(j) + " of " + name);
      const auto label =
          io_detail::parse_int(t, in.file(), "label " + std::to_string(j) + " of " + name, 0);
      for (long long seen : factor.labels)
        if (seen == label)
          in.fail(t.line, name + " lists variable label " + std::to_string(label) + " twice");
      factor.labels.push_back(label);
    }
    const auto over_budget = [&](std::size_t line) {
      throw MemoryBudgetError(in.file() + ":" + std::to_string(line) + ": " + name +
                              " brings the model's tables beyond the budget of " +
                              std::to_string(budget_bytes) + " bytes (" +
                              std::to_string(max_entries) + " entries in all)");
    };
    for (long long j = 0; j < k; ++j) {
      const long long label = factor.labels[static_cast<std::size_t>(j)];
      const Token t = in.next("the domain size of label " + std::to_string(label) + " in " + name);
      const auto card = static_cast<int>(io_detail::parse_int(
          t, in.file(), "the domain size of label " + std::to_string(label) + " in " + name, 1,
          INT_MAX));
      auto [it, fresh] = labels.try_emplace(label, LabelInfo{card, f, t.line});
      if (!fresh && it->second.card != card)
        in.fail(t.line, name + " gives label " + std::to_string(label) + " " +
                            std::to_string(card) + " states, but " +
                            factor_name(it->second.factor, m) + " (line " +
                            std::to_string(it->second.line) + ") gives it " +
                            std::to_string(it->second.card));
      if (factor.states > (max_entries - total) / static_cast<std::size_t>(card))
        over_budget(t.line);
      factor.states *= static_cast<std::size_t>(card);
      factor.cards.push_back(card);
    }
    if (factor.states > max_entries - total) over_budget(in.line());
    total += factor.states;
    const auto nnz = static_cast<std::size_t>(in.next_int(
        "the number of listed entries of " + name, 0, static_cast<long long>(factor.states)));
    std::vector<bool> listed(factor.states, false);
    for (std::size_t e = 0; e < nnz; ++e) {
      // nnz <= states, so states > 0 here.
      const auto index = static_cast<std::size_t>(in.next_int_lazy(
          [&] { return "the index of entry " + std::to_string(e) + " of " + name; }, 0,
          static_cast<long long>(factor.states) - 1));
      if (listed[index])
        in.fail(in.line(), name + " lists table index " + std::to_string(index) + " twice");
      listed[index] = true;
      factor.entries.emplace_back(index, in.next_value_lazy([&] {
        return "the value of entry " + std::to_string(e) + " of " + name;
      }));
    }
    raw.push_back(std::move(factor));
  }
  in.expect_end("after the last factor (the file declares " + std::to_string(m) + " factors)");

  FactorGraph graph;
  std::map<long long, int> index_of;
  for (const auto& [label, info] : labels)
    index_of[label] = graph.add_variable(info.card, std::to_string(label));
  for (const RawFactor& factor : raw) {
    std::vector<Var> scope;
    for (long long label : factor.labels) scope.push_back(graph.var(index_of.at(label)));
    // Each listed entry goes straight to its place in the engine's layout; the file's index
    // lists the first variable fastest.
    const auto stride = io_detail::engine_strides(scope);
    std::vector<double> log_values(factor.states, -INFINITY);
    for (const auto& [index, value] : factor.entries) {
      std::size_t own = 0, rest = index;
      for (std::size_t k = 0; k < scope.size(); ++k) {
        const auto card = static_cast<std::size_t>(scope[k].card);
        own += rest % card * stride[k];
        rest /= card;
      }
      log_values[own] = std::log(value);
    }
    graph.add_factor(TableFactor(VarSet(std::move(scope)), std::move(log_values)));
  }
  return graph;
}

// The labels to write: the names when they are distinct non-negative integers, else the indices.
std::vector<unsigned long long> labels_for(const FactorGraph& graph) {
  std::vector<unsigned long long> labels(graph.num_vars());
  std::map<unsigned long long, int> used;
  bool names_usable = true;
  for (std::size_t v = 0; v < graph.num_vars() && names_usable; ++v) {
    const std::string& name = graph.name(static_cast<int>(v));
    unsigned long long label = 0;
    const auto [ptr, ec] = std::from_chars(name.data(), name.data() + name.size(), label);
    names_usable = !name.empty() && ec == std::errc() && ptr == name.data() + name.size() &&
                   label <= static_cast<unsigned long long>(LLONG_MAX) &&
                   used.emplace(label, static_cast<int>(v)).second;
    labels[v] = label;
  }
  if (!names_usable)
    for (std::size_t v = 0; v < labels.size(); ++v) labels[v] = v;
  return labels;
}

}  // namespace

FactorGraph read_libdai_fg(const std::filesystem::path& file, std::size_t budget_bytes) {
  Tokenizer in(io_detail::read_text(file), file.string(), '#');
  return parse_fg(in, budget_bytes);
}

FactorGraph read_libdai_fg_from(std::istream& stream, const std::string& name,
                                std::size_t budget_bytes) {
  Tokenizer in(io_detail::read_text(stream, name), name, '#');
  return parse_fg(in, budget_bytes);
}

void write_libdai_fg(std::ostream& out, const FactorGraph& graph) {
  const auto labels = labels_for(graph);
  out << "# written by pgm (libDAI factor graph format: first variable changes fastest)\n";
  out << graph.num_factors() << '\n';
  for (const TableFactor& f : graph.factors()) {
    const auto& vars = f.scope().vars();
    out << '\n' << vars.size() << '\n';
    for (std::size_t k = 0; k < vars.size(); ++k)
      out << (k ? " " : "") << labels[static_cast<std::size_t>(vars[k].id)];
    out << '\n';
    for (std::size_t k = 0; k < vars.size(); ++k) out << (k ? " " : "") << vars[k].card;
    out << '\n';
    // Both layouts run over the same (sorted) variables; only the digit order differs. The
    // engine's own strides make the last variable fastest.
    std::vector<std::size_t> own_stride(vars.size());
    std::size_t acc = 1;
    for (std::size_t k = vars.size(); k-- > 0;) {
      own_stride[k] = acc;
      acc *= static_cast<std::size_t>(vars[k].card);
    }
    std::size_t nnz = 0;
    for (double lv : f.log_values()) nnz += lv != -INFINITY;
    out << nnz << '\n';
    std::vector<int> state(vars.size(), 0);
    std::size_t own = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f[own] != -INFINITY) out << i << ' ' << io_detail::format_real(std::exp(f[own])) << '\n';
      // Advance the first-fastest odometer, keeping the engine's index in step.
      for (std::size_t k = 0; k < vars.size(); ++k) {
        if (++state[k] < vars[k].card) {
          own += own_stride[k];
          break;
        }
        own -= own_stride[k] * static_cast<std::size_t>(vars[k].card - 1);
        state[k] = 0;
      }
    }
  }
}

void write_libdai_fg(const std::filesystem::path& file, const FactorGraph& graph) {
  write_file_atomically(file, [&](std::ostream& out) { write_libdai_fg(out, graph); });
}

}  // namespace pgm
