// The batch manifest (manifest.hpp).

#include "registration/manifest.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "pgm/error.hpp"

namespace registration {
namespace {

namespace fs = std::filesystem;

// The fields of one CSV line: commas, double quotes around a field, "" for a quote inside one.
std::vector<std::string> csv_fields(const std::string& line, const fs::path& file, std::size_t n) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        out.back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  if (quoted) throw pgm::ParseError(file.string(), n, "a quoted field is not closed");
  return out;
}

}  // namespace

std::vector<ManifestRow> read_manifest(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw pgm::ParseError(path.string(), 0, "cannot open the manifest");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto blank = [](const std::string& l) {
    return l.find_first_not_of(" \t\r") == std::string::npos;
  };
  std::size_t h = 0;
  while (h < lines.size() && blank(lines[h])) ++h;
  if (h == lines.size()) throw pgm::ParseError(path.string(), 0, "the manifest has no header");
  std::map<std::string, std::size_t> column;
  const auto header = csv_fields(lines[h], path, h + 1);
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const char* required : {"trial", "mesh", "priors"})
    if (!column.count(required))
      throw pgm::ParseError(path.string(), h + 1,
                            std::string("the header needs a \"") + required +
                                "\" column (trial,mesh,priors[,frames,mesh_group,mesh_units])");
  for (const auto& [name, k] : column)
    if (name != "trial" && name != "mesh" && name != "priors" && name != "frames" &&
        name != "mesh_group" && name != "mesh_units")
      throw pgm::ParseError(path.string(), h + 1, "unknown column \"" + name + "\"");
  const fs::path base = path.parent_path();
  const auto resolve = [&](const std::string& p) {
    return p.empty() || fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
  };
  std::vector<ManifestRow> rows;
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = h + 1; i < lines.size(); ++i) {
    if (blank(lines[i])) continue;
    const std::size_t n = i + 1;
    const auto fields = csv_fields(lines[i], path, n);
    if (fields.size() != header.size())
      throw pgm::ParseError(path.string(), n,
                            std::to_string(fields.size()) + " fields where the header has " +
                                std::to_string(header.size()));
    const auto get = [&](const char* name) {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : fields[it->second];
    };
    if (get("trial").empty() || get("mesh").empty())
      throw pgm::ParseError(path.string(), n, "a row needs a trial and a mesh");
    ManifestRow r;
    r.line = n;
    r.trial = resolve(get("trial"));
    r.mesh = resolve(get("mesh"));
    r.priors = resolve(get("priors"));
    r.frames = get("frames");
    r.mesh_units = get("mesh_units");
    std::stringstream groups(get("mesh_group"));
    for (std::string g; groups >> g;) r.mesh_groups.push_back(g);  // several: space-separated
    std::string name = fs::path(get("trial")).lexically_normal().replace_extension().string();
    std::replace(name.begin(), name.end(), '/', '_');
    std::replace(name.begin(), name.end(), '\\', '_');
    r.result_name = name + ".json";
    if (const auto [it, fresh] = seen.emplace(r.result_name, n); !fresh)
      throw pgm::ParseError(path.string(), n,
                            "trial " + get("trial") + " is already on line " +
                                std::to_string(it->second) + " (one result per trial)");
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace registration
