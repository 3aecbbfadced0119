#pragma once
// One entry point that picks an algorithm: exact when it fits (tree BP on forests, else the
// junction tree within its memory budget), loopy BP otherwise.

#include <string>

#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/gibbs.hpp"
#include "pgm/infer/junction_tree.hpp"
#include "pgm/infer/loopy_bp.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/infer/trws.hpp"

namespace pgm {

enum class Algorithm { Auto, Tree, JunctionTree, Loopy, BruteForce, Trws, Gibbs };
const char* to_string(Algorithm algorithm);
Algorithm algorithm_from_string(
    const std::string& name);  // "auto", "tree", "jtree", "loopy", "brute", "trws", "gibbs"

struct SolveOptions {
  Algorithm algorithm = Algorithm::Auto;
  TreeBPOptions tree;
  JunctionTreeOptions junction_tree;
  LoopyBPOptions loopy;
  BruteForceOptions brute_force;
  TrwsOptions trws;
  GibbsOptions gibbs;
};

// Runs the chosen algorithm (TRW-S: MAP only, Gibbs: marginals only, else an Error); with Auto,
// InferenceResult::algorithm and ::exact say what ran.
InferenceResult solve(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                      const SolveOptions& options = {});

}  // namespace pgm
