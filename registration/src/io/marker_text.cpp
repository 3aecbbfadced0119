// Text marker exports: Motion Analysis TRC (tab-separated) and a plain CSV.
//
// Both give three cells (x, y, z) per marker per frame row. A marker is missing in a frame when
// its three cells are empty or "NaN", or all three are 0 (as C3D has it); one or two empty cells
// out of three is a malformed row. Every error names the file and the line.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/marker_units.hpp"
#include "pgm/error.hpp"
#include "registration/markers.hpp"

namespace registration {

namespace {

constexpr double kMaxCoordinateMetres = 1.0e5;  // farther from the origin is corrupt data

std::string_view trim(std::string_view s) {
  const auto pad = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && pad(s.front())) s.remove_prefix(1);
  while (!s.empty() && pad(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::vector<std::string_view> split(std::string_view line, char delimiter) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t stop = line.find(delimiter, start);
    cells.push_back(trim(line.substr(
        start, stop == std::string_view::npos ? std::string_view::npos : stop - start)));
    if (stop == std::string_view::npos) return cells;
    start = stop + 1;
  }
}

bool blank(std::string_view line) {
  return trim(line).empty();
}

// The file's lines, without line ends (LF or CRLF).
std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pgm::ParseError(path.string(), 0, "cannot open for reading");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw pgm::ParseError(path.string(), 0, "read failed");
  return lines;
}

class LineError {
 public:
  explicit LineError(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void operator()(std::size_t line, const std::string& what) const {
    throw pgm::ParseError(file_, line, what);
  }

 private:
  std::string file_;
};

// A number cell: nullopt when empty or NaN (missing); throws on anything else that is not a
// finite number.
std::optional<double> number_cell(std::string_view cell, std::size_t line, const LineError& fail) {
  if (cell.empty() || lower(cell) == "nan") return std::nullopt;
  std::string_view digits = cell;
  if (digits.front() == '+') digits.remove_prefix(1);  // from_chars takes no leading '+'
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value))
    fail(line, "'" + std::string(cell) + "' is not a finite number");
  return value;
}

long long integer_cell(std::string_view cell, std::size_t line, const LineError& fail,
                       const std::string& what) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size() ||
      std::llabs(value) > 1000000000LL)
    fail(line, what + " '" + std::string(cell) + "' is not an integer");
  return value;
}

double metres_per(const std::string& units, std::size_t line, const LineError& fail) {
  const auto m = detail::metres_per_marker_unit(units);
  if (!m) fail(line, "units '" + units + "' are not a length unit (mm, cm, dm or m)");
  return *m;
}

// Appends one frame row: cells[first_cell + 3k .. +2] are marker k's x, y, z.
void add_frame(const std::vector<std::string_view>& cells, std::size_t first_cell,
               double metres_per_unit, std::size_t line, const LineError& fail,
               MarkerTrial& trial) {
  const std::size_t n = trial.names.size();
  // Rows may stop early (the rest is missing), so a small file could ask for frames x markers
  // samples without bound: refuse beyond 20 million samples (0.5 GB; 41 markers for over an
  // hour at 120 Hz) instead of exhausting memory.
  constexpr std::size_t kMaxSamples = 20'000'000;
  if ((trial.frames.size() + 1) * std::max<std::size_t>(n, 1) > kMaxSamples)
    fail(line, std::to_string(trial.frames.size() + 1) + " frames of " + std::to_string(n) +
                   " markers exceed the reader's limit of " + std::to_string(kMaxSamples) +
                   " samples");
  for (std::size_t c = first_cell + 3 * n; c < cells.size(); ++c)
    if (!cells[c].empty())
      fail(line, "more cells than the " + std::to_string(n) + " markers of the header (cell " +
                     std::to_string(c + 1) + " is '" + std::string(cells[c]) + "')");
  Eigen::Matrix3Xd positions(3, static_cast<Eigen::Index>(n));
  std::vector<std::uint8_t> valid(n, 0);
  for (std::size_t m = 0; m < n; ++m) {
    std::optional<double> xyz[3];
    int present = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = first_cell + 3 * m + k;
      xyz[k] = c < cells.size() ? number_cell(cells[c], line, fail) : std::nullopt;
      present += xyz[k].has_value();
    }
    if (present != 0 && present != 3)
      fail(line, "marker '" + trial.labels[m] + "' has " + std::to_string(present) +
                     " of its 3 coordinates");
    const bool seen = present == 3 && !(*xyz[0] == 0 && *xyz[1] == 0 && *xyz[2] == 0);
    for (Eigen::Index k = 0; k < 3; ++k) {
      const double metres =
          seen ? *xyz[k] * metres_per_unit : std::numeric_limits<double>::quiet_NaN();
      if (seen && std::fabs(metres) > kMaxCoordinateMetres)
        fail(line, "marker '" + trial.labels[m] + "': coordinate " + std::to_string(*xyz[k]) +
                       " is absurd (beyond 100 km)");
      positions(k, static_cast<Eigen::Index>(m)) = metres;
    }
    valid[m] = seen ? 1 : 0;
  }
  trial.frames.push_back(std::move(positions));
  trial.valid.push_back(std::move(valid));
}

// Frame numbers must count up by one: a trial is a contiguous run of frames.
void check_frame_number(long long number, MarkerTrial& trial, std::size_t line,
                        const LineError& fail) {
  if (trial.frames.empty()) {
    trial.first_frame = static_cast<int>(number);
  } else if (number != trial.first_frame + static_cast<long long>(trial.frames.size())) {
    fail(line, "frame " + std::to_string(number) + " where frame " +
                   std::to_string(trial.first_frame + static_cast<long long>(trial.frames.size())) +
                   " was expected (frames must be consecutive)");
  }
}

// An optional second header row under the names: x, y, z (or X1, Y1, Z1, ...) cells only.
bool is_axis_row(const std::vector<std::string_view>& cells) {
  bool any = false;
  for (std::string_view c : cells) {
    if (c.empty()) continue;
    const char axis = static_cast<char>(std::tolower(static_cast<unsigned char>(c.front())));
    if (axis != 'x' && axis != 'y' && axis != 'z') return false;
    if (!std::all_of(c.begin() + 1, c.end(), [](unsigned char d) { return std::isdigit(d); }))
      return false;
    any = true;
  }
  return any;
}

void set_labels(MarkerTrial& trial, std::vector<std::string> labels) {
  trial.labels = std::move(labels);
  trial.names.clear();
  for (const std::string& label : trial.labels) trial.names.push_back(marker_name(label));
}

}  // namespace

MarkerTrial read_trc(const std::filesystem::path& path) {
  const LineError fail(path.string());
  const std::vector<std::string> lines = read_lines(path);
  if (lines.size() < 5)
    fail(lines.size(), "a TRC file needs 5 header lines, this one has " +
                           std::to_string(lines.size()) + " lines");
  if (lower(trim(lines[0])).rfind("pathfiletype", 0) != 0)
    fail(1, "not a TRC file (the first line does not start with PathFileType)");

  // Lines 2 and 3: setting names and their values.
  const auto keys = split(lines[1], '\t');
  const auto values = split(lines[2], '\t');
  std::map<std::string, std::string_view> settings;
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i)
    if (!keys[i].empty()) settings[lower(keys[i])] = values[i];
  const auto setting = [&](const std::string& key) -> std::optional<std::string_view> {
    const auto it = settings.find(key);
    if (it == settings.end() || it->second.empty()) return std::nullopt;
    return it->second;
  };

  MarkerTrial trial;
  const auto rate = setting("datarate") ? setting("datarate") : setting("camerarate");
  if (!rate) fail(3, "no DataRate");
  const auto hz = number_cell(*rate, 3, fail);
  if (!hz || *hz <= 0) fail(3, "DataRate '" + std::string(*rate) + "' is not a positive number");
  trial.frame_rate = *hz;
  trial.source_units = std::string(setting("units").value_or("mm"));
  const double metres_per_unit = metres_per(trial.source_units, 3, fail);
  const auto num_markers = setting("nummarkers");
  if (!num_markers) fail(3, "no NumMarkers");
  const long long markers = integer_cell(*num_markers, 3, fail, "NumMarkers");
  const auto num_frames = setting("numframes");
  const long long frames = num_frames ? integer_cell(*num_frames, 3, fail, "NumFrames") : -1;

  // Line 4: Frame#, Time, then each marker name over its three columns.
  const auto name_cells = split(lines[3], '\t');
  std::vector<std::string> labels;
  for (std::size_t c = 2; c < name_cells.size(); ++c)
    if (!name_cells[c].empty()) labels.emplace_back(name_cells[c]);
  if (static_cast<long long>(labels.size()) != markers)
    fail(4, std::to_string(labels.size()) + " marker names, NumMarkers says " +
                std::to_string(markers));
  set_labels(trial, std::move(labels));
  // Line 5: X1 Y1 Z1 X2 ...
  const auto axis_cells = split(lines[4], '\t');
  if (axis_cells.size() < 3 || lower(axis_cells[2]).rfind('x', 0) != 0)
    fail(5, "expected the X1 Y1 Z1 ... row");

  for (std::size_t i = 5; i < lines.size(); ++i) {
    if (blank(lines[i])) continue;
    const std::size_t line = i + 1;
    const auto cells = split(lines[i], '\t');
    check_frame_number(integer_cell(cells[0], line, fail, "frame number"), trial, line, fail);
    if (cells.size() > 1 && !cells[1].empty())
      number_cell(cells[1], line, fail);  // time: checked, unused
    add_frame(cells, 2, metres_per_unit, line, fail, trial);
  }
  if (frames >= 0 && frames != static_cast<long long>(trial.frames.size()))
    fail(lines.size(), "NumFrames says " + std::to_string(frames) + ", the file has " +
                           std::to_string(trial.frames.size()) + " frame rows");
  return trial;
}

MarkerTrial read_marker_csv(const std::filesystem::path& path) {
  const LineError fail(path.string());
  const std::vector<std::string> lines = read_lines(path);
  MarkerTrial trial;
  trial.source_units = "mm";
  std::size_t i = 0;

  // Leading "# key: value" (or "key = value") settings and blank lines.
  for (; i < lines.size() && (blank(lines[i]) || trim(lines[i]).front() == '#'); ++i) {
    if (blank(lines[i])) continue;
    const std::string_view text = trim(trim(lines[i]).substr(1));
    const std::size_t sep = text.find_first_of(":=");
    if (sep == std::string_view::npos) continue;  // a plain comment
    const std::string key = lower(trim(text.substr(0, sep)));
    const std::string_view value = trim(text.substr(sep + 1));
    if (key == "units") {
      trial.source_units = std::string(value);
    } else if (key == "rate" || key == "frame_rate" || key == "datarate") {
      const auto hz = number_cell(value, i + 1, fail);
      if (!hz || *hz <= 0)
        fail(i + 1, "rate '" + std::string(value) + "' is not a positive number");
      trial.frame_rate = *hz;
    }
  }
  if (i == lines.size()) fail(lines.size(), "no header row (frame,NAME_x,NAME_y,NAME_z,...)");
  const double metres_per_unit = metres_per(trial.source_units, i + 1, fail);

  // Header row: frame[,time], then three columns per marker.
  const std::size_t header_line = i + 1;
  auto header = split(lines[i], ',');
  const std::string first = lower(header[0]);
  if (first != "frame" && first != "frame#" && first != "frames")
    fail(header_line,
         "the header row must start with 'frame', not '" + std::string(header[0]) + "'");
  const bool has_time = header.size() > 1 && lower(header[1]).rfind("time", 0) == 0;
  const std::size_t first_cell = has_time ? 2 : 1;
  while ((header.size() - first_cell) % 3 != 0) header.emplace_back();  // "NAME,," cut short
  std::vector<std::string> labels;
  for (std::size_t c = first_cell; c < header.size(); c += 3) {
    const std::string_view x = header[c], y = header[c + 1], z = header[c + 2];
    const auto axis_suffix = [](std::string_view cell, char axis) {
      return cell.size() > 2 && (cell[cell.size() - 2] == '_' || cell[cell.size() - 2] == '.') &&
             std::tolower(static_cast<unsigned char>(cell.back())) == axis;
    };
    std::string_view name;
    if (axis_suffix(x, 'x') && axis_suffix(y, 'y') && axis_suffix(z, 'z') &&
        x.substr(0, x.size() - 2) == y.substr(0, y.size() - 2) &&
        x.substr(0, x.size() - 2) == z.substr(0, z.size() - 2)) {
      name = x.substr(0, x.size() - 2);
    } else if (!x.empty() && (y.empty() || y == x) && (z.empty() || z == x)) {
      name = x;
    } else {
      fail(header_line,
           "columns " + std::to_string(c + 1) + "-" + std::to_string(c + 3) + " ('" +
               std::string(x) + "', '" + std::string(y) + "', '" + std::string(z) +
               "') are not one marker's NAME_x, NAME_y, NAME_z or NAME spanning three columns");
    }
    labels.emplace_back(name);
  }
  if (labels.empty()) fail(header_line, "the header row names no markers");
  set_labels(trial, std::move(labels));

  for (++i; i < lines.size(); ++i) {
    if (blank(lines[i])) continue;
    const std::size_t line = i + 1;
    const auto cells = split(lines[i], ',');
    if (trial.frames.empty() && cells[0].empty() && is_axis_row(cells)) continue;
    check_frame_number(integer_cell(cells[0], line, fail, "frame number"), trial, line, fail);
    if (has_time && cells.size() > 1 && !cells[1].empty()) number_cell(cells[1], line, fail);
    add_frame(cells, first_cell, metres_per_unit, line, fail, trial);
  }
  return trial;
}

}  // namespace registration
