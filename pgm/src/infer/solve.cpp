#include "pgm/infer/solve.hpp"

#include <string>

#include "pgm/error.hpp"

namespace pgm {

const char* to_string(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::Auto:
      return "auto";
    case Algorithm::Tree:
      return "tree";
    case Algorithm::JunctionTree:
      return "jtree";
    case Algorithm::Loopy:
      return "loopy";
    case Algorithm::BruteForce:
      return "brute";
    case Algorithm::Trws:
      return "trws";
    case Algorithm::Gibbs:
      return "gibbs";
  }
  return "unknown";
}

Algorithm algorithm_from_string(const std::string& name) {
  for (auto a : {Algorithm::Auto, Algorithm::Tree, Algorithm::JunctionTree, Algorithm::Loopy,
                 Algorithm::BruteForce, Algorithm::Trws, Algorithm::Gibbs})
    if (name == to_string(a)) return a;
  throw Error("unknown algorithm '" + name +
              "' (expected auto, tree, jtree, loopy, brute, trws or gibbs)");
}

InferenceResult solve(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                      const SolveOptions& options) {
  switch (options.algorithm) {
    case Algorithm::Tree:
      return tree_bp(graph, evidence, semiring, options.tree);
    case Algorithm::JunctionTree:
      return junction_tree(graph, evidence, semiring, options.junction_tree);
    case Algorithm::Loopy:
      return loopy_bp(graph, evidence, semiring, options.loopy);
    case Algorithm::BruteForce:
      return brute_force(graph, evidence, semiring, options.brute_force);
    case Algorithm::Trws:
      if (semiring != Semiring::Max) throw Error("TRW-S answers MAP only");
      return trws(graph, evidence, options.trws);
    case Algorithm::Gibbs:
      if (semiring != Semiring::Sum) throw Error("Gibbs sampling answers MAR only");
      return gibbs(graph, evidence, options.gibbs);
    case Algorithm::Auto:
      break;
  }
  // Exact when it fits: trees by BP, small treewidth by the junction tree; loopy BP otherwise.
  if (is_forest(graph)) return tree_bp(graph, evidence, semiring, options.tree);
  const JunctionTreePlan plan = plan_junction_tree(graph, evidence);
  if (plan.largest_clique_bytes() <= options.junction_tree.max_clique_bytes &&
      plan.total_bytes() <= options.junction_tree.max_total_bytes)
    return junction_tree(graph, evidence, semiring, options.junction_tree);
  return loopy_bp(graph, evidence, semiring, options.loopy);
}

}  // namespace pgm
