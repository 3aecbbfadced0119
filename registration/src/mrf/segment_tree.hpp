#pragma once
// The MRF tree of the fitting methods (articulated, body fit): markers that share a segment,
// joined by their frame distances (shortest, most rigid first) into a minimum spanning tree
// grown by Prim from the marker set's root marker.

#include <Eigen/Core>
#include <vector>

#include "pgm/build.hpp"
#include "registration/marker_set.hpp"

namespace registration::detail {

// `members`: per segment, its markers as slots into `z` (frame positions); `slot_of_marker`:
// per marker of `set`, its slot or -1.
inline pgm::SpanningTree segment_tree(const MarkerSet& set,
                                      const std::vector<std::vector<int>>& members,
                                      const std::vector<Eigen::Vector3d>& z,
                                      const std::vector<int>& slot_of_marker) {
  std::vector<pgm::WeightedEdge> graph;
  for (const auto& slots : members)
    for (std::size_t a = 0; a < slots.size(); ++a)
      for (std::size_t b = a + 1; b < slots.size(); ++b)
        graph.push_back(
            {slots[a], slots[b], (z[std::size_t(slots[a])] - z[std::size_t(slots[b])]).norm()});
  const int root = set.root_marker() >= 0 ? slot_of_marker[std::size_t(set.root_marker())] : -1;
  return pgm::minimum_spanning_tree(int(z.size()), graph, std::max(root, 0));
}

}  // namespace registration::detail
