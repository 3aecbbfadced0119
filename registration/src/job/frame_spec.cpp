// The frame specs of frame_choice.hpp.

#include <algorithm>
#include <optional>

#include "pgm/error.hpp"
#include "registration/frame_choice.hpp"

namespace registration {

namespace {

// `text` as a whole non-negative integer, or nullopt.
std::optional<long long> whole_number(const std::string& text) {
  std::size_t used = 0;
  long long k = -1;
  try {
    k = std::stoll(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || k < 0) return std::nullopt;
  return k;
}

// "A:B" or "A:B:STEP" as numbers, -1 for a part left out; nullopt when malformed.
std::optional<std::vector<long long>> slice_parts(const std::string& text) {
  std::vector<long long> v;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t colon = std::min(text.find(':', at), text.size());
    const std::string part = text.substr(at, colon - at);
    long long x = -1;
    if (!part.empty()) {
      const auto k = whole_number(part);
      if (!k) return std::nullopt;
      x = *k;
    }
    v.push_back(x);
    at = colon + 1;
  }
  if (v.size() < 2 || v.size() > 3 || v[0] < 0) return std::nullopt;
  return v;
}

}  // namespace

std::size_t parse_frame(const std::string& text, const MarkerTrial& trial, const MarkerSet& set,
                        const std::string& file) {
  if (text == "auto") return least_flexion_frame(trial, set);
  const auto k = whole_number(text);
  if (!k) throw pgm::Error("--frame must be a 0-based frame index or 'auto', not '" + text + "'");
  if (std::size_t(*k) >= trial.num_frames())
    throw pgm::Error(file + ": frame " + text + " is out of range (the file has " +
                     std::to_string(trial.num_frames()) + " frames, 0-based)");
  return std::size_t(*k);
}

std::vector<std::size_t> parse_frame_range(const std::string& text, const MarkerTrial& trial,
                                           const MarkerSet& set, const std::string& file) {
  if (text.rfind("auto:", 0) == 0) {  // auto:N, the N most diverse poses
    const auto n = whole_number(text.substr(5));
    if (!n || *n < 1)
      throw pgm::Error("--frames auto:N needs a positive count N, not '" + text + "'");
    return diverse_frames(trial, set, std::size_t(*n));
  }
  const auto v = slice_parts(text);
  const long long step = v && v->size() == 3 ? (*v)[2] : 1;
  if (!v || step < 1)
    throw pgm::Error("--frames must be A:B, A:B:STEP (0-based, B excluded) or auto:N, not '" +
                     text + "'");
  const long long n = static_cast<long long>(trial.num_frames());
  const long long end = (*v)[1] < 0 ? n : std::min((*v)[1], n);
  std::vector<std::size_t> frames;
  for (long long f = (*v)[0]; f < end; f += step) frames.push_back(std::size_t(f));
  if (frames.empty())
    throw pgm::Error(file + ": --frames " + text + " selects no frame (the file has " +
                     std::to_string(n) + ")");
  return frames;
}

}  // namespace registration
