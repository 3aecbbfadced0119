// PLY (ASCII, binary little and big endian): the vertex element's x, y, z and the face element's
// vertex_indices list, everything else skipped. The project reads PLY itself because assimp 5.2
// loops forever on a truncated binary PLY and reads an ASCII PLY with a missing line by shifting
// the next element's values into the vertices. Vertices and faces stay in file order.

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/mesh_readers.hpp"
#include "pgm/error.hpp"

namespace registration::detail {
namespace {

// The most instances one element may have (vertices are indexed by int).
constexpr long long kMaxElementCount = std::numeric_limits<int>::max();

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<PlyType> ply_type_from_name(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::Int8;
  if (name == "uchar" || name == "uint8") return PlyType::UInt8;
  if (name == "short" || name == "int16") return PlyType::Int16;
  if (name == "ushort" || name == "uint16") return PlyType::UInt16;
  if (name == "int" || name == "int32") return PlyType::Int32;
  if (name == "uint" || name == "uint32") return PlyType::UInt32;
  if (name == "float" || name == "float32") return PlyType::Float32;
  if (name == "double" || name == "float64") return PlyType::Float64;
  return std::nullopt;
}

std::size_t size_of(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool is_integer(PlyType t) {
  return t != PlyType::Float32 && t != PlyType::Float64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // the item type for a list
  std::optional<PlyType> list_count_type;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  // first byte after the end_header line
  std::size_t num_lines = 0;    // lines in the header
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t pos = 0;
  while (true) {
    pos = line.find_first_not_of(" \t", pos);
    if (pos == std::string_view::npos) break;
    const std::size_t end = std::min(line.find_first_of(" \t", pos), line.size());
    words.push_back(line.substr(pos, end - pos));
    pos = end;
  }
  return words;
}

PlyHeader parse_header(const std::string& bytes, const std::string& file) {
  PlyHeader header;
  std::size_t pos = 0;
  bool has_format = false;
  while (true) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos)
      throw pgm::ParseError(file, 0, "PLY header has no end_header line");
    std::string_view line = std::string_view(bytes).substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    const std::size_t line_no = ++header.num_lines;
    const auto fail = [&](const std::string& what) { throw pgm::ParseError(file, line_no, what); };
    if (line_no == 1) {
      if (line != "ply") fail("not a PLY file (the first line is not 'ply')");
      continue;
    }
    const std::vector<std::string_view> words = split_words(line);
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "end_header") break;
    if (words[0] == "format") {
      if (words.size() != 3 || words[2] != "1.0") fail("expected 'format <kind> 1.0'");
      if (words[1] == "ascii")
        header.format = PlyFormat::Ascii;
      else if (words[1] == "binary_little_endian")
        header.format = PlyFormat::BinaryLittleEndian;
      else if (words[1] == "binary_big_endian")
        header.format = PlyFormat::BinaryBigEndian;
      else
        fail("unknown PLY format '" + std::string(words[1]) + "'");
      has_format = true;
    } else if (words[0] == "element") {
      long long count = -1;
      if (words.size() == 3) {
        const char* last = words[2].data() + words[2].size();
        if (std::from_chars(words[2].data(), last, count).ptr != last) count = -1;
      }
      if (count < 0) fail("expected 'element <name> <count>' with a count of 0 or more");
      // A mesh cannot have more vertices or faces than int indexes; no element may claim more.
      if (count > kMaxElementCount)
        fail("element '" + std::string(words[1]) + "' has " + std::to_string(count) +
             " instances, more than the " + std::to_string(kMaxElementCount) +
             " this reader supports");
      header.elements.push_back({std::string(words[1]), count, {}});
    } else if (words[0] == "property") {
      if (header.elements.empty()) fail("property before any element");
      PlyProperty property;
      if (words.size() == 5 && words[1] == "list") {
        const auto count_type = ply_type_from_name(words[2]);
        const auto item_type = ply_type_from_name(words[3]);
        if (!count_type || !item_type) fail("unknown type in '" + std::string(line) + "'");
        if (!is_integer(*count_type)) fail("a list's count type must be an integer type");
        property = {std::string(words[4]), *item_type, *count_type};
      } else if (words.size() == 3) {
        const auto type = ply_type_from_name(words[1]);
        if (!type) fail("unknown type '" + std::string(words[1]) + "'");
        property = {std::string(words[2]), *type, std::nullopt};
      } else {
        fail("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      fail("unexpected header line '" + std::string(line.substr(0, 60)) + "'");
    }
  }
  if (!has_format) throw pgm::ParseError(file, 0, "PLY header has no format line");
  header.data_offset = pos;
  return header;
}

// Values of one element instance at a time, from ASCII lines: one instance per line.
class AsciiValues {
 public:
  AsciiValues(std::string_view data, std::size_t first_line, const std::string& file)
      : data_(data), line_no_(first_line), file_(file) {}

  void begin_instance(const PlyElement& element) {
    element_ = &element;
    while (true) {
      if (pos_ >= data_.size())
        throw pgm::ParseError(file_, line_no_,
                              "file ends before all " + std::to_string(element.count) + " '" +
                                  element.name + "' elements are read");
      std::size_t end = data_.find('\n', pos_);
      if (end == std::string_view::npos) end = data_.size();
      line_ = data_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_no_;
      if (line_.find_first_not_of(" \t\r") != std::string_view::npos) break;
    }
    token_pos_ = 0;
  }

  double value(PlyType type) {
    token_pos_ = line_.find_first_not_of(" \t\r", token_pos_);
    if (token_pos_ == std::string_view::npos)
      fail("too few values for a '" + element_->name + "' element");
    const std::size_t end = std::min(line_.find_first_of(" \t\r", token_pos_), line_.size());
    std::string_view token = line_.substr(token_pos_, end - token_pos_);
    token_pos_ = end;
    const std::string_view shown = token;
    if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (is_integer(type)) {
      long long v = 0;
      const auto [ptr, ec] = std::from_chars(first, last, v);
      if (ec != std::errc() || ptr != last || !fits(v, type))
        fail("'" + std::string(shown) + "' is not a valid " + type_name(type));
      return static_cast<double>(v);
    }
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last) fail("'" + std::string(shown) + "' is not a number");
    return v;
  }

  void end_instance() {
    if (line_.find_first_not_of(" \t\r", token_pos_) != std::string_view::npos)
      fail("more values than a '" + element_->name + "' element has");
  }

  void end_of_data() {
    if (data_.substr(std::min(pos_, data_.size())).find_first_not_of(" \t\r\n") !=
        std::string_view::npos)
      throw pgm::ParseError(file_, line_no_ + 1, "data after the last element of the header");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw pgm::ParseError(file_, line_no_, what);
  }

 private:
  static bool fits(long long v, PlyType t) {
    switch (t) {
      case PlyType::Int8:
        return v >= INT8_MIN && v <= INT8_MAX;
      case PlyType::UInt8:
        return v >= 0 && v <= UINT8_MAX;
      case PlyType::Int16:
        return v >= INT16_MIN && v <= INT16_MAX;
      case PlyType::UInt16:
        return v >= 0 && v <= UINT16_MAX;
      case PlyType::Int32:
        return v >= INT32_MIN && v <= INT32_MAX;
      case PlyType::UInt32:
        return v >= 0 && v <= static_cast<long long>(UINT32_MAX);
      default:
        return true;
    }
  }
  static std::string type_name(PlyType t) {
    switch (t) {
      case PlyType::Int8:
        return "int8";
      case PlyType::UInt8:
        return "uint8";
      case PlyType::Int16:
        return "int16";
      case PlyType::UInt16:
        return "uint16";
      case PlyType::Int32:
        return "int32";
      case PlyType::UInt32:
        return "uint32";
      case PlyType::Float32:
        return "float32";
      case PlyType::Float64:
        return "float64";
    }
    return "number";
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_no_;
  std::string_view line_;
  std::size_t token_pos_ = 0;
  const PlyElement* element_ = nullptr;
  const std::string& file_;
};

// Values from binary data in either byte order.
class BinaryValues {
 public:
  BinaryValues(std::string_view data, std::size_t data_offset, bool big_endian,
               const std::string& file)
      : data_(data),
        offset_(data_offset),
        swap_(big_endian != (std::endian::native == std::endian::big)),
        file_(file) {}

  void begin_instance(const PlyElement& element) { element_ = &element; }
  void end_instance() {}

  double value(PlyType type) {
    const std::size_t n = size_of(type);
    if (data_.size() - pos_ < n) fail("file ends inside a '" + element_->name + "' element");
    unsigned char raw[8];
    std::memcpy(raw, data_.data() + pos_, n);
    pos_ += n;
    if (swap_)
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    switch (type) {
      case PlyType::Int8:
        return as<std::int8_t>(raw);
      case PlyType::UInt8:
        return as<std::uint8_t>(raw);
      case PlyType::Int16:
        return as<std::int16_t>(raw);
      case PlyType::UInt16:
        return as<std::uint16_t>(raw);
      case PlyType::Int32:
        return as<std::int32_t>(raw);
      case PlyType::UInt32:
        return as<std::uint32_t>(raw);
      case PlyType::Float32:
        return as<float>(raw);
      case PlyType::Float64:
        return as<double>(raw);
    }
    return 0.0;
  }

  void end_of_data() {
    // Tolerate a trailing line end some writers add; anything else means the counts are wrong.
    if (data_.substr(pos_).find_first_not_of(" \t\r\n") != std::string_view::npos)
      throw pgm::ParseError(file_, 0,
                            std::to_string(data_.size() - pos_) +
                                " bytes after the last element of the header (at byte offset " +
                                std::to_string(offset_ + pos_) + ")");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw pgm::ParseError(file_, 0,
                          what + " (at byte offset " + std::to_string(offset_ + pos_) + ")");
  }

 private:
  template <class T>
  static double as(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return static_cast<double>(v);
  }

  std::string_view data_;
  std::size_t offset_;
  std::size_t pos_ = 0;
  bool swap_;
  const PlyElement* element_ = nullptr;
  const std::string& file_;
};

// What the data holds: vertex positions and polygons (flattened), in file order.
struct PlyContent {
  std::vector<double> xyz;
  std::vector<int> polygon_sizes;
  std::vector<long long> polygon_vertices;
};

// An instance with properties takes at least one byte (binary) or one line (ASCII): a count the
// rest of the file cannot hold is refused before anything is allocated for it. (A binary instance
// without properties takes nothing; read_data skips such elements, whose counts the header
// bounds by kMaxElementCount.)
void check_count_fits(const PlyElement& element, std::size_t bytes_left, PlyFormat format,
                      const std::string& file) {
  std::size_t min_bytes = 0;
  for (const PlyProperty& p : element.properties)
    min_bytes += p.list_count_type ? size_of(*p.list_count_type) : size_of(p.type);
  if (format == PlyFormat::Ascii && !element.properties.empty()) min_bytes = 1;
  if (min_bytes > 0 && static_cast<unsigned long long>(element.count) > bytes_left / min_bytes)
    throw pgm::ParseError(file, 0,
                          "the header promises " + std::to_string(element.count) + " '" +
                              element.name + "' elements but the file is too short for them");
}

template <class Values>
PlyContent read_data(Values& values, const PlyHeader& header, std::size_t bytes_left,
                     const std::string& file) {
  PlyContent content;
  bool seen_vertex = false, seen_face = false;
  for (const PlyElement& element : header.elements) {
    check_count_fits(element, bytes_left, header.format, file);
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    if ((is_vertex && seen_vertex) || (is_face && seen_face))
      throw pgm::ParseError(file, 0, "two '" + element.name + "' elements in the header");
    seen_vertex = seen_vertex || is_vertex;
    seen_face = seen_face || is_face;

    // Where x, y, z (vertex) and the index list (face) sit among the properties.
    int xyz_of[3] = {-1, -1, -1};
    int indices_at = -1;
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
      const PlyProperty& p = element.properties[k];
      if (is_vertex && !p.list_count_type)
        for (int axis = 0; axis < 3; ++axis)
          if (p.name == std::string(1, static_cast<char>('x' + axis)))
            xyz_of[axis] = static_cast<int>(k);
      if (is_face && p.list_count_type &&
          (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!is_integer(p.type))
          throw pgm::ParseError(file, 0,
                                "face property '" + p.name + "' must have an integer type");
        indices_at = static_cast<int>(k);
      }
    }
    if (is_vertex && (xyz_of[0] < 0 || xyz_of[1] < 0 || xyz_of[2] < 0))
      throw pgm::ParseError(file, 0, "the vertex element lacks an x, y or z property");
    if (is_face && indices_at < 0)
      throw pgm::ParseError(file, 0, "the face element has no vertex_indices list");
    // An instance takes at least 3 bytes, so this reserves no more than the file can fill.
    if (is_vertex)
      content.xyz.reserve(3 * std::min(static_cast<std::size_t>(element.count), bytes_left / 3));

    // A binary instance without properties takes no bytes and holds nothing: there is nothing
    // to read, and looping over up to 2^31 of them would only spend time.
    if (element.properties.empty() && header.format != PlyFormat::Ascii) continue;
    for (long long i = 0; i < element.count; ++i) {
      values.begin_instance(element);
      double xyz[3] = {0, 0, 0};
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        if (!p.list_count_type) {
          const double v = values.value(p.type);
          for (int axis = 0; axis < 3; ++axis)
            if (is_vertex && xyz_of[axis] == static_cast<int>(k)) {
              if (!std::isfinite(v))
                values.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
              xyz[axis] = v;
            }
          continue;
        }
        const double n = values.value(*p.list_count_type);
        if (n < 0) values.fail("negative list size in a '" + element.name + "' element");
        const bool keep = is_face && indices_at == static_cast<int>(k);
        if (keep && (n < 3 || n > std::numeric_limits<int>::max()))
          values.fail("face " + std::to_string(i) + " has " +
                      std::to_string(static_cast<long long>(n)) +
                      " vertices (a face needs 3 or more)");
        for (double j = 0; j < n; ++j) {
          const double v = values.value(p.type);
          if (keep) content.polygon_vertices.push_back(static_cast<long long>(v));
        }
        if (keep) content.polygon_sizes.push_back(static_cast<int>(n));
      }
      values.end_instance();
      if (is_vertex) content.xyz.insert(content.xyz.end(), xyz, xyz + 3);
    }
  }
  if (!seen_vertex) throw pgm::ParseError(file, 0, "no vertex element in the PLY header");
  values.end_of_data();
  return content;
}

}  // namespace

TriMesh read_ply_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = read_file_bytes(path);
  const PlyHeader header = parse_header(bytes, file);
  const std::string_view data = std::string_view(bytes).substr(header.data_offset);

  PlyContent content;
  if (header.format == PlyFormat::Ascii) {
    AsciiValues values(data, header.num_lines, file);
    content = read_data(values, header, data.size(), file);
  } else {
    BinaryValues values(data, header.data_offset, header.format == PlyFormat::BinaryBigEndian,
                        file);
    content = read_data(values, header, data.size(), file);
  }

  TriMesh mesh;
  const long long nv = static_cast<long long>(content.xyz.size() / 3);
  if (nv > std::numeric_limits<int>::max())
    throw pgm::ParseError(file, 0, std::to_string(nv) + " vertices are more than supported");
  mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      content.xyz.data(), static_cast<Eigen::Index>(nv), 3);
  long long num_triangles = 0;
  for (const int n : content.polygon_sizes) num_triangles += n - 2;
  mesh.F.resize(static_cast<Eigen::Index>(num_triangles), 3);
  std::size_t corner = 0;
  Eigen::Index row = 0;
  for (std::size_t f = 0; f < content.polygon_sizes.size(); ++f) {
    const int n = content.polygon_sizes[f];
    for (int k = 0; k < n; ++k) {
      const long long v = content.polygon_vertices[corner + static_cast<std::size_t>(k)];
      if (v < 0 || v >= nv)
        throw pgm::ParseError(file, 0,
                              "face " + std::to_string(f) + " refers to vertex " +
                                  std::to_string(v) + " but the file has " + std::to_string(nv) +
                                  " vertices");
    }
    // Fan the polygon in its own vertex order.
    const auto vertex = [&](int k) {
      return static_cast<int>(content.polygon_vertices[corner + static_cast<std::size_t>(k)]);
    };
    for (int k = 1; k + 1 < n; ++k) mesh.F.row(row++) << vertex(0), vertex(k), vertex(k + 1);
    corner += static_cast<std::size_t>(n);
  }
  return mesh;
}

}  // namespace registration::detail
