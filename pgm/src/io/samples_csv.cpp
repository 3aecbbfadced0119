#include "pgm/io/samples_csv.hpp"

#include <charconv>
#include <string_view>

#include "io/tokenizer.hpp"
#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"

namespace pgm {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> cells_of(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

// A non-negative integer below `limit`, or -1 when the text is not one.
long long integer_below(std::string_view s, long long limit) {
  long long x = -1;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || end != s.data() + s.size() || x < 0 || x >= limit) return -1;
  return x;
}

Samples parse(const std::string& text, const std::string& file, const std::vector<int>& cards) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.emplace_back(text.data() + start, end - start);
    start = end + 1;
  }
  if (lines.empty() || trim(lines[0]).empty())
    throw ParseError(file, 1, "expected a header line naming the columns by variable index");
  Samples s;
  std::vector<bool> named(cards.size(), false);
  const auto header = cells_of(lines[0]);
  for (std::size_t c = 0; c < header.size(); ++c) {
    const long long v = integer_below(header[c], static_cast<long long>(cards.size()));
    if (v < 0)
      throw ParseError(file, 1,
                       "column " + std::to_string(c + 1) + " is named " +
                           io_detail::quoted(header[c]) + ", not a variable index from 0 to " +
                           std::to_string(static_cast<long long>(cards.size()) - 1));
    if (named[std::size_t(v)])
      throw ParseError(file, 1,
                       "variable " + std::to_string(v) + " names two columns (column " +
                           std::to_string(c + 1) + ")");
    named[std::size_t(v)] = true;
    s.columns.push_back(int(v));
  }
  s.rows.reserve(lines.size() - 1);
  for (std::size_t l = 1; l < lines.size(); ++l) {
    // A blank line is skipped: a sample with nothing observed tells nothing anyway.
    if (trim(lines[l]).empty()) continue;
    const auto cells = cells_of(lines[l]);
    if (cells.size() != s.columns.size())
      throw ParseError(file, l + 1,
                       "the line has " + std::to_string(cells.size()) + " cells, the header " +
                           std::to_string(s.columns.size()));
    auto& row = s.rows.emplace_back(cells.size(), -1);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].empty()) continue;
      const int v = s.columns[c];
      const long long x = integer_below(cells[c], cards[std::size_t(v)]);
      if (x < 0)
        throw ParseError(file, l + 1,
                         "column " + std::to_string(c + 1) + " (variable " + std::to_string(v) +
                             ") holds " + io_detail::quoted(cells[c]) + ", not a state from 0 to " +
                             std::to_string(cards[std::size_t(v)] - 1) + " or an empty cell");
      row[c] = int(x);
    }
  }
  return s;
}

}  // namespace

Samples read_samples_csv(const std::filesystem::path& file, const std::vector<int>& cards) {
  return parse(io_detail::read_text(file), file.string(), cards);
}

Samples read_samples_csv_from(std::istream& in, const std::string& name,
                              const std::vector<int>& cards) {
  return parse(io_detail::read_text(in, name), name, cards);
}

void write_samples_csv(std::ostream& out, const Samples& samples, bool header) {
  if (header) {
    for (std::size_t c = 0; c < samples.columns.size(); ++c)
      out << (c ? "," : "") << samples.columns[c];
    out << '\n';
  }
  for (const auto& row : samples.rows) {
    if (row.size() != samples.columns.size())
      throw Error("a sample with " + std::to_string(row.size()) + " states for " +
                  std::to_string(samples.columns.size()) + " columns");
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out << ',';
      if (row[c] >= 0) out << row[c];
    }
    out << '\n';
  }
}

void write_samples_csv(const std::filesystem::path& file, const Samples& samples) {
  write_file_atomically(file, [&](std::ostream& out) { write_samples_csv(out, samples); });
}

}  // namespace pgm
