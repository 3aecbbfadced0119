// UAI model files: reading and writing.

#include "pgm/io/uai.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "io/table_layout.hpp"
#include "io/tokenizer.hpp"
#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"

namespace pgm {

namespace {

using io_detail::Token;
using io_detail::Tokenizer;

std::string factor_name(std::size_t f, std::size_t m) {
  return "factor " + std::to_string(f) + " (of " + std::to_string(m) + ")";
}

std::string scope_text(const std::vector<Var>& scope) {
  std::string vars, cards;
  for (std::size_t k = 0; k < scope.size(); ++k) {
    if (k) {
      vars += ' ';
      cards += 'x';
    }
    vars += std::to_string(scope[k].id);
    cards += std::to_string(scope[k].card);
  }
  return "scope (" + vars + ") with domain sizes " + (cards.empty() ? "()" : cards);
}

UaiModel parse_model(Tokenizer& in, std::size_t budget_bytes) {
  UaiModel model;
  const Token header = in.next("the header word MARKOV or BAYES");
  std::string type(header.text);
  std::transform(type.begin(), type.end(), type.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (type != "MARKOV" && type != "BAYES")
    in.fail(header.line,
            "expected the header word MARKOV or BAYES, found " + io_detail::quoted(header.text));
  model.type = type;

  const auto n = static_cast<std::size_t>(in.next_int("the number of variables", 0, INT_MAX));
  for (std::size_t v = 0; v < n; ++v) {
    const auto d = in.next_int_lazy(
        [&] { return "the domain size of variable " + std::to_string(v); }, 1, INT_MAX);
    model.graph.add_variable(static_cast<int>(d));
  }

  const auto m = static_cast<std::size_t>(
      in.next_int("the number of factors", 0, std::numeric_limits<long long>::max()));
  std::vector<std::vector<Var>> scopes;
  std::vector<std::size_t> scope_lines;
  std::vector<std::size_t> seen_in(n, SIZE_MAX);  // last factor that named each variable
  for (std::size_t f = 0; f < m; ++f) {
    const auto k = static_cast<std::size_t>(in.next_int_lazy(
        [&] { return "the number of variables in the scope of " + factor_name(f, m); }, 0,
        static_cast<long long>(n)));
    std::vector<Var> scope;
    scope.reserve(k);
    for (std::size_t j = 0; j < k; ++j) {
      // k <= n, so n > 0 here.
      const auto v = static_cast<std::size_t>(in.next_int_lazy(
          [&] { return "variable " + std::to_string(j) + " of the scope of " + factor_name(f, m); },
          0, static_cast<long long>(n) - 1));
      if (seen_in[v] == f)
        in.fail(in.line(), "the scope of " + factor_name(f, m) + " lists variable " +
                               std::to_string(v) + " twice");
      seen_in[v] = f;
      scope.push_back(model.graph.var(static_cast<int>(v)));
    }
    scope_lines.push_back(in.line());
    std::vector<int>& listed = model.scopes.emplace_back();
    for (const Var& v : scope) listed.push_back(v.id);
    scopes.push_back(std::move(scope));
  }

  // All tables together against the budget, before any of them is allocated: a few bytes of
  // scopes can declare gigabytes of tables.
  const std::size_t max_entries = budget_bytes / sizeof(double);
  std::vector<std::size_t> table_states(m);
  std::size_t total = 0;
  for (std::size_t f = 0; f < m; ++f) {
    const auto& scope = scopes[f];
    const auto over_budget = [&] {
      throw MemoryBudgetError(in.file() + ":" + std::to_string(scope_lines[f]) + ": " +
                              factor_name(f, m) + " over " + scope_text(scope) +
                              " brings the model's tables beyond the budget of " +
                              std::to_string(budget_bytes) + " bytes (" +
                              std::to_string(max_entries) + " entries in all)");
    };
    std::size_t states = 1;
    for (const Var& v : scope) {
      if (states > (max_entries - total) / static_cast<std::size_t>(v.card)) over_budget();
      states *= static_cast<std::size_t>(v.card);
    }
    if (states > max_entries - total) over_budget();
    table_states[f] = states;
    total += states;
  }

  for (std::size_t f = 0; f < m; ++f) {
    const auto& scope = scopes[f];
    const std::size_t states = table_states[f];
    const Token count = in.next("the table size of " + factor_name(f, m));
    const auto N =
        io_detail::parse_int(count, in.file(), "the table size of " + factor_name(f, m), 0);
    if (static_cast<unsigned long long>(N) != states)
      in.fail(count.line, factor_name(f, m) + " over " + scope_text(scope) + " needs " +
                              std::to_string(states) + " table entries, but its table says " +
                              std::to_string(N));
    // Each value goes straight to its place in the engine's layout.
    std::vector<double> log_values(states);
    io_detail::for_each_in_uai_order(scope, states, [&](std::size_t i, std::size_t own) {
      log_values[own] = std::log(in.next_value_lazy(
          [&] { return "table entry " + std::to_string(i) + " of " + factor_name(f, m); }));
    });
    model.graph.add_factor(
        TableFactor(VarSet(std::vector<Var>(scope.begin(), scope.end())), std::move(log_values)));
  }
  in.expect_end("after the last table (the header declares " + std::to_string(m) + " factors)");
  return model;
}

}  // namespace

UaiModel read_uai_model(const std::filesystem::path& file, std::size_t budget_bytes) {
  Tokenizer in(io_detail::read_text(file), file.string(), 'c');
  return parse_model(in, budget_bytes);
}

UaiModel read_uai_model_from(std::istream& stream, const std::string& name,
                             std::size_t budget_bytes) {
  Tokenizer in(io_detail::read_text(stream, name), name, 'c');
  return parse_model(in, budget_bytes);
}

namespace {

// The variables of `f` in the order `listed` gives (ascending when empty); checked.
std::vector<Var> listed_scope(const TableFactor& f, const std::vector<int>* listed, std::size_t k) {
  std::vector<Var> scope(f.scope().begin(), f.scope().end());
  if (!listed) return scope;
  std::vector<int> sorted = *listed;
  std::sort(sorted.begin(), sorted.end());
  bool same = sorted.size() == scope.size();
  for (std::size_t j = 0; same && j < scope.size(); ++j) same = sorted[j] == scope[j].id;
  if (!same)
    throw Error("the listed scope of factor " + std::to_string(k) +
                " is not an order of its variables");
  std::vector<Var> out;
  for (int id : *listed)
    out.push_back(
        *std::find_if(scope.begin(), scope.end(), [&](const Var& v) { return v.id == id; }));
  return out;
}

void write_model(std::ostream& out, const FactorGraph& graph, std::string_view type,
                 const std::vector<std::vector<int>>& listed) {
  if (type != "MARKOV" && type != "BAYES")
    throw Error("a UAI model is MARKOV or BAYES, not '" + std::string(type) + "'");
  if (!listed.empty() && listed.size() != graph.num_factors())
    throw Error("the model lists " + std::to_string(listed.size()) + " scopes for " +
                std::to_string(graph.num_factors()) + " factors");
  std::vector<std::vector<Var>> scopes;
  for (std::size_t f = 0; f < graph.num_factors(); ++f)
    scopes.push_back(listed_scope(graph.factor(f), listed.empty() ? nullptr : &listed[f], f));
  out << type << '\n' << graph.num_vars() << '\n';
  for (std::size_t v = 0; v < graph.num_vars(); ++v)
    out << (v ? " " : "") << graph.card(static_cast<int>(v));
  out << '\n' << graph.num_factors() << '\n';
  for (const auto& scope : scopes) {
    out << scope.size();
    for (const Var& v : scope) out << ' ' << v.id;
    out << '\n';
  }
  for (std::size_t f = 0; f < graph.num_factors(); ++f) {
    const TableFactor& factor = graph.factor(f);
    const auto& scope = scopes[f];
    out << '\n' << factor.size() << '\n';
    io_detail::for_each_in_uai_order(scope, factor.size(), [&](std::size_t i, std::size_t own) {
      out << (i ? " " : "") << io_detail::format_real(std::exp(factor[own]));
    });
    out << '\n';
  }
}

}  // namespace

void write_uai_model(std::ostream& out, const FactorGraph& graph, std::string_view type) {
  write_model(out, graph, type, {});
}

void write_uai_model(const std::filesystem::path& file, const FactorGraph& graph,
                     std::string_view type) {
  write_file_atomically(file, [&](std::ostream& out) { write_uai_model(out, graph, type); });
}

void write_uai_model(std::ostream& out, const UaiModel& model) {
  write_model(out, model.graph, model.type, model.scopes);
}

void write_uai_model(const std::filesystem::path& file, const UaiModel& model) {
  write_file_atomically(file, [&](std::ostream& out) { write_uai_model(out, model); });
}

}  // namespace pgm
