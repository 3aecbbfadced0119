// uai_score: compares one pgm-infer answer with a reference answer, for scripts/uai-sweep.
//   uai_score MODEL EVID|- TASK OURS REFERENCE
// Prints the error: |delta log10 Z| (PR), max |delta marginal| (MAR), or the MAP score gap in
// log10 (reference score minus ours; <= 0 means ours is at least as good). REFERENCE is a UAI
// result file or a libDAI `.ref.txt` (log10Z / MAR / log10MAPvalue lines).

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "pgm/error.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "pgm/io/uai.hpp"

namespace {

struct Reference {
  double log10_z = NAN, log10_map = NAN;
  std::vector<std::vector<double>> marginals;
  std::vector<int> map;
};

Reference read_reference(const std::string& path, const pgm::FactorGraph& g) {
  Reference r;
  if (path.size() > 8 && path.substr(path.size() - 8) == ".ref.txt") {
    std::ifstream in(path);
    std::string line;
    r.marginals.resize(g.num_vars());
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      if (key == "log10Z") ls >> r.log10_z;
      if (key == "log10MAPvalue") ls >> r.log10_map;
      if (key == "MAR") {
        std::string label;
        ls >> label;
        for (int v = 0; v < int(g.num_vars()); ++v)
          if (g.name(v) == label)
            for (double p; ls >> p;) r.marginals[std::size_t(v)].push_back(p);
      }
    }
    return r;
  }
  const auto res = pgm::read_uai_result(path);
  const auto& s = res.solutions.at(0);
  r.log10_z = s.log10_z;
  r.marginals = s.marginals;
  r.map = s.assignment;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: uai_score MODEL EVID|- TASK OURS REFERENCE\n";
    return 2;
  }
  try {
    const std::string model = argv[1], evid = argv[2], task = argv[3];
    const pgm::FactorGraph g =
        model.ends_with(".fg") ? pgm::read_libdai_fg(model) : pgm::read_uai_model(model).graph;
    pgm::Evidence ev;
    if (evid != "-") ev = pgm::read_uai_evidence(evid, g).at(0);
    const auto ours = pgm::read_uai_result(argv[4]).solutions.at(0);
    const Reference ref = read_reference(argv[5], g);
    const double ln10 = std::log(10.0);
    if (task == "PR") {
      std::cout << std::abs(ours.log10_z - ref.log10_z) << '\n';
    } else if (task == "MAR") {
      double e = 0.0;
      for (std::size_t v = 0; v < g.num_vars(); ++v)
        for (std::size_t k = 0; k < ref.marginals.at(v).size(); ++k)
          e = std::max(e, std::abs(ours.marginals.at(v).at(k) - ref.marginals[v][k]));
      std::cout << e << '\n';
    } else {
      for (const auto& [v, s] : ev.hard())
        if (ours.assignment.at(std::size_t(v)) != s) throw pgm::Error("MAP ignores the evidence");
      const double mine = g.log_score(ours.assignment) / ln10;
      const double theirs = ref.map.empty() ? ref.log10_map : g.log_score(ref.map) / ln10;
      std::cout << theirs - mine << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "uai_score: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
