#include "registration/fusion.hpp"

#include <algorithm>
#include <map>

#include "pgm/error.hpp"

namespace registration {

Registration fuse_registrations(const std::vector<Registration>& frames, const Eigen::MatrixX3d& V,
                                double agree) {
  if (frames.empty()) throw pgm::Error("fuse_registrations: no frames");
  Registration out = frames.front();
  out.markers.clear();
  out.missing.clear();
  out.seconds = 0.0;
  std::map<std::string, std::vector<const PlacedMarker*>> by_name;
  std::vector<std::string> order;  // first appearance
  for (const Registration& r : frames) {
    out.seconds += r.seconds;
    for (const PlacedMarker& m : r.markers) {
      auto& list = by_name[m.name];
      if (list.empty()) order.push_back(m.name);
      list.push_back(&m);
    }
  }
  for (const std::string& name : order) {
    const auto& list = by_name[name];
    const auto dist = [&](const PlacedMarker* a, const PlacedMarker* b) {
      return (V.row(a->vertex) - V.row(b->vertex)).norm();
    };
    std::size_t best = 0;
    double best_sum = INFINITY;
    for (std::size_t i = 0; i < list.size(); ++i) {
      double sum = 0.0;
      for (const PlacedMarker* other : list) sum += dist(list[i], other);
      if (sum < best_sum) best_sum = sum, best = i;
    }
    PlacedMarker fused = *list.front();
    fused.vertex = list[best]->vertex;
    fused.position = V.row(fused.vertex);
    fused.fitted = list[best]->fitted;
    std::vector<double> d;
    double conf = 0.0;
    std::size_t with_conf = 0, close = 0;
    for (const PlacedMarker* m : list) {
      d.push_back(dist(m, list[best]));
      close += d.back() <= agree;
      if (m->confidence >= 0.0) conf += m->confidence, ++with_conf;
    }
    std::sort(d.begin(), d.end());
    fused.spread = d[d.size() / 2];
    fused.frames = int(list.size());
    const double share = double(close) / double(list.size());
    fused.confidence = with_conf ? conf / double(with_conf) * share : share;
    out.markers.push_back(fused);
  }
  for (const Registration& r : frames)
    for (const std::string& m : r.missing)
      if (!by_name.count(m) &&
          std::find(out.missing.begin(), out.missing.end(), m) == out.missing.end())
        out.missing.push_back(m);
  return out;
}

}  // namespace registration
