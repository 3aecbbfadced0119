#pragma once
// One MAP problem of the registration, handed to pgm: markers over candidate points, a Gaussian
// unary around a centre (eq. 1), Gaussian pairwise terms on a path length (eq. 2), some markers
// fixed (earlier answers, as evidence). Before inference, candidates that provably cannot be in
// the MAP are dropped: with unaries normalised to a maximum of 0 and pairwise terms at most 0, an
// assignment with marker k at candidate s scores at most unary_k(s), so s can go when
// unary_k(s) < L, L the score of any feasible assignment. The MAP is unchanged; pgm then runs
// exact max-product tree BP on the smaller model.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "pgm/pairwise.hpp"

namespace registration::detail {

struct MapNode {
  int fixed = -1;                                    // a fixed candidate (evidence), or -1
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the unary's centre when not fixed
  int start = -1;  // a candidate for the feasible assignment (default: nearest the centre)
};

// log psi = -(a - D)^2 / (2 delta^2) with D = |p_i - p_j| (straight), or D = |p_i - first| +
// inner + |last - p_j| (a path through fixed waypoints).
struct MapEdge {
  int u = 0, v = 0;
  double a = 0.0;
  bool straight = true;
  Eigen::Vector3d first = Eigen::Vector3d::Zero(), last = Eigen::Vector3d::Zero();
  double inner = 0.0;
};

struct MapSolution {
  std::vector<int> candidate;                     // per node, an index into the candidate points
  std::size_t states_kept = 0, states_total = 0;  // over the free nodes
  std::map<std::string, std::size_t> kernels;
};

// `points`: the candidates' positions (one row per candidate). Throws pgm::Error on bad sizes.
MapSolution solve_map(const Eigen::MatrixX3d& points, const std::vector<MapNode>& nodes,
                      const std::vector<MapEdge>& edges, double sigma, double delta,
                      pgm::MessageKernel kernel);

}  // namespace registration::detail
