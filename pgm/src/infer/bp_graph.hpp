#pragma once
// The bipartite graph belief propagation runs on, shared by tree BP and loopy BP.
//
// Variables carry their unary (with the evidence applied: this is where evidence enters, so the
// model is never copied). Factors are either dense tables of any arity or pairwise potentials,
// both referenced, not copied. Each (factor, variable) membership is an edge with one message in
// each direction.

#include <array>
#include <cstddef>
#include <deque>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/semiring.hpp"

namespace pgm::detail {

struct BPFactor {
  std::vector<int> vars;   // tables: the sorted scope; pairwise: (row var, col var)
  std::vector<int> edges;  // edge of each position in `vars`
  const TableFactor* table = nullptr;
  const PairwisePotential* pair = nullptr;
};

struct BPGraph {
  std::vector<int> cards;
  std::vector<std::vector<double>> unary;  // log, evidence applied
  std::vector<BPFactor> factors;
  std::vector<std::vector<int>> var_edges;  // edges at each variable
  std::vector<int> edge_var, edge_factor, edge_pos;
  double log_constant = 0.0;      // factors over no variables
  std::deque<TableFactor> owned;  // tables made by merging (stable addresses)

  std::size_t num_edges() const { return edge_var.size(); }
};

// A factor graph: factors over one variable fold into unaries, factors over no variable into the
// constant, and each factor whose scope lies inside another's is multiplied into that one, so the
// graph has no spurious short cycles (two factors on the same pair make a cycle otherwise).
BPGraph make_bp_graph(const FactorGraph& graph, const Evidence& evidence);
BPGraph make_bp_graph(const PairwiseMRF& mrf, const Evidence& evidence);

// A factor's log value at a full assignment x (indexed by variable).
double factor_log_value(const BPFactor& f, std::span<const int> x);
// The log score of a full assignment: the constant, the (evidence-applied) unaries, every factor.
double log_score(const BPGraph& g, std::span<const int> x);

// True when the bipartite graph has no cycle.
bool is_forest(const BPGraph& g);

// How many messages each kernel computed, indexed by MessageKernel (cheap to bump per message).
struct KernelCounts {
  std::array<std::size_t, 6> n{};
  void add(MessageKernel k) { ++n[static_cast<std::size_t>(k)]; }
  void add(const KernelCounts& o) {
    for (std::size_t k = 0; k < n.size(); ++k) n[k] += o.n[k];
  }
  std::map<std::string, std::size_t> named() const;  // for InferenceResult::kernels
};

// Message from factor `edge_factor[e]` to variable `edge_var[e]`, unnormalised, given the current
// variable-to-factor messages `v2f` (indexed by edge).
void factor_to_variable(const BPGraph& g, int e, const std::vector<std::vector<double>>& v2f,
                        Semiring semiring, const MessageOptions& options, std::span<double> out,
                        KernelCounts& kernels);

// The same for a pairwise factor, given only the message into it from its other variable.
void pair_to_variable(const BPGraph& g, int e, std::span<const double> in, Semiring semiring,
                      const MessageOptions& options, std::span<double> out, KernelCounts& kernels);

// unary + the sum of `f2v` over the variable's edges, skipping edge `skip` (-1: none).
void variable_sum(const BPGraph& g, int var, const std::vector<std::vector<double>>& f2v, int skip,
                  std::span<double> out);

// Shifts a log message so its max (Max) or log-sum (Sum) is 0; returns the shift.
// Returns -inf and leaves the message when every entry is -inf.
double normalise_log(std::span<double> m, Semiring semiring);

// The best joint state of a table factor's other variables when variable position `fixed_pos` is
// at `fixed_state`, scoring factor + the given messages into the factor (by edge). Writes the
// states into `assignment` (indexed by variable).
void best_completion(const BPGraph& g, int f, int fixed_pos, int fixed_state,
                     const std::vector<std::vector<double>>& v2f, std::vector<int>& assignment);

// The same for a pairwise factor, given only the message into it from its other variable.
void best_pair_completion(const BPGraph& g, int f, int fixed_pos, int fixed_state,
                          std::span<const double> in, std::vector<int>& assignment);

}  // namespace pgm::detail
