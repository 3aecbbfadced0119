// The README's library example: a three-variable chain, exact marginals and MAP by tree BP.
#include <cmath>
#include <iostream>
#include <memory>

#include <pgm/graph.hpp>
#include <pgm/infer/tree_bp.hpp>

int main() {
  pgm::PairwiseMRF mrf({2, 2, 3});                     // three variables with 2, 2, 3 states
  mrf.set_unary(0, {std::log(0.3), std::log(0.7)});    // log potentials
  auto agree = std::make_shared<pgm::TablePotential>(  // 2 x 2, log psi(i, j), row-major
      2, 2, std::vector<double>{1.0, -1.0, -1.0, 1.0});
  mrf.add_edge(0, 1, agree);
  mrf.add_edge(1, 2, std::make_shared<pgm::TablePotential>(2, 3, std::vector<double>(6, 0.0)));

  pgm::Evidence evidence;
  evidence.observe(2, 1);  // variable 2 is in state 1

  auto marginals = pgm::tree_bp(mrf, evidence, pgm::Semiring::Sum);
  auto map = pgm::tree_bp(mrf, evidence, pgm::Semiring::Max);
  std::cout << "P(x1 = 1 | e) = " << marginals.beliefs[1][1] << "\n"
            << "log Z = " << marginals.log_z << "\n"
            << "MAP = " << map.map[0] << " " << map.map[1] << " " << map.map[2] << "\n";
  return std::abs(marginals.beliefs[0][0] + marginals.beliefs[0][1] - 1.0) < 1e-12 ? 0 : 1;
}
