// describe_file: what `mocapreg info` prints. Everything is read through the project's readers,
// so the summary shows exactly what the registration would see.

#include "registration/file_info.hpp"
#include "io/path_util.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "io/acclaim_text.hpp"
#include "pgm/error.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/skeleton.hpp"
#include "registration/synth.hpp"
#include "skeleton/skeleton_checks.hpp"

namespace registration {

namespace {

std::string upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return text;
}

// Labels and names come from the file: unprintable bytes would garble a terminal.
std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return out;
}

// Six significant digits: enough to recognise a value, short enough to read.
std::string number(double value) {
  std::ostringstream out;
  out << std::setprecision(6) << value;
  return out.str();
}

std::string fixed(double value, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

std::string dof_list(const std::vector<Dof>& dofs) {
  if (dofs.empty()) return "-";
  std::string out;
  for (Dof dof : dofs) {
    if (!out.empty()) out += ' ';
    out += acclaim::dof_token(dof);
  }
  return out;
}

std::string describe_markers(const std::filesystem::path& path) {
  const MarkerTrial trial = read_markers(path);
  const std::size_t frames = trial.num_frames();
  std::ostringstream out;
  out << path.string() << ": " << upper(detail::lower_extension(path).substr(1))
      << " marker trajectories\n";
  out << "  frames:   " << frames;
  if (frames > 0)
    out << " (numbered " << trial.first_frame << " to "
        << static_cast<long long>(trial.first_frame) + static_cast<long long>(frames) - 1 << ")";
  out << "\n  rate:     ";
  if (trial.frame_rate > 0) {
    out << number(trial.frame_rate) << " Hz";
    if (frames > 0) out << ", " << fixed(static_cast<double>(frames) / trial.frame_rate, 3) << " s";
  } else {
    out << "not given";
  }
  out << "\n  units:    " << (trial.source_units.empty() ? "?" : printable(trial.source_units))
      << " (converted to metres)\n";
  out << "  markers:  " << trial.num_markers() << '\n';

  // The registration matches markers by name, so name the CMU markers it will not find.
  std::vector<std::string> absent;
  for (const std::string& name : synth::cmu41_marker_names())
    if (trial.find(name) < 0) absent.push_back(name);
  const std::size_t cmu = synth::cmu41_marker_names().size();
  out << "  CMU " << cmu << "-marker set: ";
  if (absent.empty()) {
    out << "all present\n";
  } else {
    out << cmu - absent.size() << " of " << cmu << " present; absent:";
    for (const std::string& name : absent) out << ' ' << name;
    out << '\n';
  }

  std::size_t width = 5;  // "label"
  for (const std::string& label : trial.labels) width = std::max(width, label.size());
  width = std::min<std::size_t>(width, 40);
  out << "  " << std::setw(5) << "#"
      << "  " << std::left << std::setw(static_cast<int>(width)) << "label" << std::right
      << "  missing samples (of " << frames << ")\n";
  for (std::size_t m = 0; m < trial.num_markers(); ++m) {
    std::size_t missing = 0;
    for (std::size_t f = 0; f < frames; ++f)
      missing += m >= trial.valid[f].size() || trial.valid[f][m] == 0;
    const std::string label = m < trial.labels.size() ? trial.labels[m] : trial.names[m];
    out << "  " << std::setw(5) << m << "  " << std::left << std::setw(static_cast<int>(width))
        << printable(label) << std::right << "  " << missing;
    if (missing > 0 && frames > 0)
      out << " (" << fixed(100.0 * static_cast<double>(missing) / static_cast<double>(frames), 1)
          << "%)";
    out << '\n';
  }
  return out.str();
}

std::string describe_skeleton(const std::filesystem::path& path) {
  const Skeleton skeleton = read_asf(path);
  std::size_t dofs = 0;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) dofs += bone_dofs(skeleton, b).size();
  std::ostringstream out;
  out << path.string() << ": ASF skeleton";
  if (!skeleton.name.empty()) out << " '" << printable(skeleton.name) << "'";
  out << "\n  bones:      " << skeleton.bones.size() << " (root included), " << dofs
      << " dofs in all\n";
  // read_asf keeps metres per unit; the file's `length` value is 1 inch / that.
  out << "  units:      " << number(skeleton.metres_per_unit) << " m per file unit (ASF length "
      << number(0.0254 / skeleton.metres_per_unit) << ")\n";
  out << "  root order: " << dof_list(skeleton.root_order) << '\n';

  std::size_t width = 4;  // "bone"
  for (const Bone& bone : skeleton.bones) width = std::max(width, bone.name.size());
  width = std::min<std::size_t>(width, 32);
  const auto column = [&](const std::string& text) {
    out << std::left << std::setw(static_cast<int>(width)) << printable(text) << std::right << "  ";
  };
  out << "  ";
  column("bone");
  column("parent");
  out << "length (m)  dofs\n";
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    const Bone& bone = skeleton.bones[b];
    out << "  ";
    column(bone.name);
    column(bone.parent < 0 ? "-" : skeleton.bones[static_cast<std::size_t>(bone.parent)].name);
    out << std::setw(10) << fixed(bone.length, 4) << "  " << dof_list(bone_dofs(skeleton, b))
        << '\n';
  }
  return out.str();
}

std::string describe_motion(const std::filesystem::path& path, const std::filesystem::path& asf) {
  std::ostringstream out;
  if (asf.empty()) {
    // Without a skeleton the values of a line cannot be told apart: say what is needed, after
    // making sure the file is there at all.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec) || !std::ifstream(path, std::ios::binary))
      throw pgm::ParseError(path.string(), 0, "cannot open for reading (no such file?)");
    out << path.string() << ": AMC motion\n"
        << "  reading an AMC file needs its skeleton: give the ASF file as well\n";
    return out.str();
  }
  const Skeleton skeleton = read_asf(asf);
  const Motion motion = read_amc(path, skeleton);
  std::size_t with_dofs = 0, values = 0, moving = 0;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    const std::size_t n = bone_dofs(skeleton, b).size();
    with_dofs += n > 0;
    values += n;
    // A bone that the file never moves is all zero: read_amc gives absent bones zeros.
    const bool moves =
        std::any_of(motion.frames.begin(), motion.frames.end(), [&](const MotionFrame& frame) {
          return std::any_of(frame[b].begin(), frame[b].end(), [](double v) { return v != 0.0; });
        });
    moving += moves;
  }
  out << path.string() << ": AMC motion (skeleton " << asf.string() << ")\n";
  out << "  frames: " << motion.frames.size() << " (AMC files give no rate; CMU's is 120 Hz)\n";
  out << "  bones:  " << skeleton.bones.size() << " in the skeleton, " << with_dofs
      << " with dofs (" << values << " values per frame), " << moving << " moved by this file\n";
  return out.str();
}

std::string describe_mesh(const std::filesystem::path& path) {
  // Read in the file's own units, then make the choice read_mesh's Auto would: a mesh that is
  // no body (no unit makes it 1.0-2.5 m tall) is still worth describing.
  const TriMesh mesh = read_mesh(path, MeshReadOptions{LengthUnit::Metre});
  const double raw_height = mesh_height(mesh);
  LengthUnit unit = LengthUnit::Auto;
  try {
    unit = guess_length_unit(raw_height);
  } catch (const pgm::Error&) {
    // Leaves Auto: reported below, lengths stay in file units.
  }
  const bool known = unit != LengthUnit::Auto;
  const double scale = known ? metres_per_unit(unit) : 1.0;
  const std::string length_unit = known ? "m" : "file units";

  std::ostringstream out;
  const std::string ext = detail::lower_extension(path);
  out << path.string() << ": mesh" << (ext.size() > 1 ? " (" + upper(ext.substr(1)) + ")" : "")
      << '\n';
  out << "  vertices:  " << mesh.num_vertices() << '\n';
  out << "  faces:     " << mesh.num_faces() << " triangles (polygons fanned)\n";
  out << "  file unit: ";
  if (known) {
    out << to_string(unit) << " (chosen from the height; --mesh-units overrides)\n";
  } else {
    out << "unknown: no unit makes the height of " << number(raw_height)
        << " 1.0-2.5 m, give --mesh-units\n";
  }
  out << "  height:    " << number(raw_height * scale) << ' ' << length_unit
      << " (longest side of the bounding box)\n";
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff() * scale;
  const Eigen::RowVector3d hi = mesh.V.colwise().maxCoeff() * scale;
  out << "  bounding box (" << length_unit << "):";
  for (int k = 0; k < 3; ++k)
    out << (k ? ", " : " ") << "xyz"[k] << ' ' << number(lo[k]) << " to " << number(hi[k]);
  out << '\n';

  if (mesh.group_names.empty()) {
    out << "  groups:    none\n";
    return out.str();
  }
  std::vector<long long> faces(mesh.group_names.size(), 0);
  for (int g : mesh.group_of_face) ++faces[static_cast<std::size_t>(g)];
  std::size_t width = 0;
  for (const std::string& name : mesh.group_names) width = std::max(width, name.size());
  width = std::min<std::size_t>(width, 40);
  out << "  groups:    " << mesh.group_names.size() << " (faces per group)\n";
  for (std::size_t g = 0; g < mesh.group_names.size(); ++g)
    out << "    " << std::left << std::setw(static_cast<int>(width))
        << printable(mesh.group_names[g]) << std::right << "  " << faces[g] << '\n';
  return out.str();
}

}  // namespace

std::string describe_file(const std::filesystem::path& path,
                          const std::filesystem::path& asf_path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".amc") return describe_motion(path, asf_path);
  if (!asf_path.empty())
    throw pgm::Error(path.string() + ": a skeleton (" + asf_path.string() +
                     ") only goes with an AMC motion file");
  if (ext == ".c3d" || ext == ".trc" || ext == ".csv") return describe_markers(path);
  if (ext == ".asf") return describe_skeleton(path);
  return describe_mesh(path);
}

}  // namespace registration
