#include "pgm/learn/bayes_net.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "cpt_layout.hpp"
#include "pgm/error.hpp"

namespace pgm {

namespace {

std::string factor_text(std::size_t f, int child) {
  return "factor " + std::to_string(f) + " (the table of variable " + std::to_string(child) + ")";
}

// Every variable after its parents (Kahn's algorithm, smallest id first among the ready ones);
// throws ModelError naming a variable on a cycle.
std::vector<int> topological_order(const FactorGraph& graph, const std::vector<int>& child) {
  const std::size_t n = graph.num_vars();
  std::vector<std::vector<int>> children(n);
  std::vector<std::size_t> waiting(n, 0);
  for (std::size_t f = 0; f < graph.num_factors(); ++f)
    for (const Var& v : graph.factor(f).scope())
      if (v.id != child[f]) {
        children[std::size_t(v.id)].push_back(child[f]);
        ++waiting[std::size_t(child[f])];
      }
  std::priority_queue<int, std::vector<int>, std::greater<>> ready;
  for (std::size_t v = 0; v < n; ++v)
    if (waiting[v] == 0) ready.push(int(v));
  std::vector<int> order;
  while (!ready.empty()) {
    const int v = ready.top();
    ready.pop();
    order.push_back(v);
    for (int c : children[std::size_t(v)])
      if (--waiting[std::size_t(c)] == 0) ready.push(c);
  }
  if (order.size() != n)
    for (std::size_t v = 0; v < n; ++v)
      if (waiting[v] > 0)
        throw ModelError("the parent links of the Bayesian network form a cycle through variable " +
                         std::to_string(v));
  return order;
}

}  // namespace

BayesNet::BayesNet(FactorGraph graph, std::vector<int> child)
    : graph_(std::move(graph)), child_(std::move(child)) {
  const std::size_t n = graph_.num_vars();
  if (child_.size() != graph_.num_factors())
    throw ModelError(
        "a Bayesian network names one child per factor: " + std::to_string(child_.size()) +
        " children for " + std::to_string(graph_.num_factors()) + " factors");
  cpt_of_.assign(n, SIZE_MAX);
  for (std::size_t f = 0; f < child_.size(); ++f) {
    const auto& scope = graph_.factor(f).scope();
    if (std::none_of(scope.begin(), scope.end(), [&](const Var& v) { return v.id == child_[f]; }))
      throw ModelError("factor " + std::to_string(f) + " has no variable " +
                       std::to_string(child_[f]) + " to be its child");
    auto& home = cpt_of_[std::size_t(child_[f])];
    if (home != SIZE_MAX)
      throw ModelError("variable " + std::to_string(child_[f]) + " is the child of factors " +
                       std::to_string(home) + " and " + std::to_string(f));
    home = f;
  }
  for (std::size_t v = 0; v < n; ++v)
    if (cpt_of_[v] == SIZE_MAX)
      throw ModelError("variable " + std::to_string(v) +
                       " has no table in the Bayesian network (no factor names it as its child)");
  order_ = pgm::topological_order(graph_, child_);
  for (std::size_t f = 0; f < child_.size(); ++f) {
    const detail::CptLayout layout(graph_.factor(f), child_[f]);
    const auto values = graph_.factor(f).log_values();
    layout.for_each_row([&](std::size_t base) {
      double sum = 0.0;
      for (int k = 0; k < layout.child_card; ++k)
        sum += std::exp(values[base + k * layout.child_stride]);
      if (!(std::abs(sum - 1.0) <= 1e-6))
        throw ModelError(factor_text(f, child_[f]) + " sums to " + std::to_string(sum) +
                         " over its child for parent states " + layout.parents_text(base) +
                         " (a conditional probability table sums to 1)");
    });
  }
}

namespace {

// The graph with each factor uniform over its child (the same scopes and names).
FactorGraph uniform_tables(const FactorGraph& graph, const std::vector<int>& child) {
  FactorGraph uniform(graph.cards());
  for (std::size_t f = 0; f < graph.num_factors(); ++f)
    uniform.add_factor(
        TableFactor(graph.factor(f).scope(), -std::log(double(graph.card(child.at(f))))));
  for (std::size_t v = 0; v < graph.num_vars(); ++v) uniform.set_name(int(v), graph.name(int(v)));
  return uniform;
}

// Each factor's child: the last variable its scope lists.
std::vector<int> children_of(const UaiModel& model) {
  if (model.type != "BAYES")
    throw ModelError("a Bayesian network needs a BAYES model, not " + model.type);
  std::vector<int> child;
  for (std::size_t f = 0; f < model.graph.num_factors(); ++f) {
    if (f >= model.scopes.size() || model.scopes[f].empty())
      throw ModelError("factor " + std::to_string(f) +
                       " of the BAYES model has no variables, so no child");
    child.push_back(model.scopes[f].back());
  }
  return child;
}

}  // namespace

BayesNet BayesNet::from_uai(const UaiModel& model) {
  return BayesNet(model.graph, children_of(model));
}

BayesNet BayesNet::structure_from_uai(const UaiModel& model) {
  std::vector<int> child = children_of(model);
  FactorGraph g = uniform_tables(model.graph, child);
  return BayesNet(std::move(g), std::move(child));
}

BayesNet BayesNet::with_tables(std::vector<TableFactor> tables) const {
  if (tables.size() != graph_.num_factors())
    throw ModelError("a Bayesian network with " + std::to_string(graph_.num_factors()) +
                     " tables cannot take " + std::to_string(tables.size()));
  FactorGraph g(graph_.cards());
  for (std::size_t f = 0; f < tables.size(); ++f) {
    if (tables[f].scope() != graph_.factor(f).scope())
      throw ModelError("table " + std::to_string(f) + " has another scope than factor " +
                       std::to_string(f) + " of the network");
    g.add_factor(std::move(tables[f]));
  }
  for (std::size_t v = 0; v < g.num_vars(); ++v) g.set_name(int(v), graph_.name(int(v)));
  return BayesNet(std::move(g), child_);
}

BayesNet BayesNet::with_uniform_tables() const {
  return BayesNet(uniform_tables(graph_, child_), child_);
}

UaiModel BayesNet::to_uai() const {
  UaiModel model{"BAYES", graph_, {}};
  for (std::size_t f = 0; f < graph_.num_factors(); ++f) {
    auto& listed = model.scopes.emplace_back();
    for (const Var& v : graph_.factor(f).scope())
      if (v.id != child_[f]) listed.push_back(v.id);
    listed.push_back(child_[f]);
  }
  return model;
}

}  // namespace pgm
