#pragma once
// Labelled marker trajectories from motion capture (C3D, TRC, CSV).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace registration {

// One frame: a position per marker and whether it was seen.
struct MarkerFrame {
  std::vector<std::string> names;   // marker names (the part of the label after the last ':')
  Eigen::Matrix3Xd positions;       // metres, one column per marker (NaN where missing, as read)
  std::vector<std::uint8_t> valid;  // 0: missing in this frame (occluded, residual < 0, all zero)
  int find(const std::string& name) const;  // column of `name`, or -1
};

struct MarkerTrial {
  std::vector<std::string> labels;  // as stored in the file, e.g. "Subject:LFHD"
  std::vector<std::string> names;   // after the last ':' of each label
  double frame_rate = 0.0;          // Hz (0 when a CSV file gives none)
  int first_frame = 1;              // the file's number of its first frame
  std::string source_units;         // POINT:UNITS or the TRC/CSV unit, before conversion to metres
  std::vector<Eigen::Matrix3Xd> frames;          // metres; the readers put NaN in missing samples
  std::vector<std::vector<std::uint8_t>> valid;  // [frame][marker]

  std::size_t num_frames() const { return frames.size(); }
  std::size_t num_markers() const { return names.size(); }
  int find(const std::string& name) const;     // marker index by name, or -1
  MarkerFrame frame(std::size_t index) const;  // throws pgm::Error when out of range
};

// The part of a label after its last ':' ("Subject:LFHD" -> "LFHD"), trimmed of spaces.
std::string marker_name(const std::string& label);

// C3D as CMU publishes it: Intel, DEC and MIPS processors, integer and float storage, labels
// continued in LABELS2..., POINT:UNITS (mm, cm, dm, m; mm when absent), invalid samples (residual
// < 0, or x = y = z = 0) as missing; analog data is skipped. The frame count (POINT:FRAMES, and
// POINT:LONG_FRAMES or the TRIAL fields past 65535) must agree with the header's first..last and
// be present in full. Throws pgm::ParseError naming the file and the byte offset or parameter on
// anything malformed: truncation, bad pointers or record offsets, fewer labels than POINT:USED, a
// non-positive rate, a non-finite or absurd (beyond 100 km) coordinate in a valid sample.
MarkerTrial read_c3d(const std::filesystem::path& path);

enum class C3DStorage { Float, Integer };
enum class C3DProcessor { Intel, DEC, MIPS };
struct C3DWriteOptions {
  C3DStorage storage = C3DStorage::Float;
  C3DProcessor processor = C3DProcessor::Intel;
  std::string units = "mm";  // lengths are written in these units
};
// Writes a C3D file that read_c3d reads back (to a temporary file, then renamed): POINT:USED,
// SCALE, RATE, DATA_START, FRAMES, UNITS, LABELS (LABELS2... beyond 255), ANALOG:USED = 0, and
// residual -1 for missing samples. POINT:SCALE's magnitude is max |coordinate| / 32000, so
// integers lose at most half of that; floats keep float precision. A valid sample at exactly
// (0, 0, 0), which C3D reads as missing, is written one step (or the smallest float) off. Labels
// default to the names when `trial.labels` is empty. Throws pgm::Error on an inconsistent trial
// (sizes, a non-finite valid sample, a non-positive rate, unknown units) and
// pgm::UnsupportedError beyond the format's limits (frames past 65534, 32767 markers).
void write_c3d(const std::filesystem::path& path, const MarkerTrial& trial,
               const C3DWriteOptions& options = {});

// Plain-text exports, lengths converted to metres (mm, cm, dm, m). In both, a marker is missing in
// a frame when its three cells are empty or NaN (or all 0); frame numbers must be consecutive; a
// bad cell is a pgm::ParseError naming the line.
//
// TRC (Motion Analysis), tab-separated: line 1 "PathFileType ...", line 2 setting names and line 3
// their values (DataRate or CameraRate, NumMarkers required; Units, default mm; NumFrames checked
// when given), line 4 "Frame#, Time" and the marker labels over three columns each, line 5
// "X1 Y1 Z1 ...", then one row per frame: frame number, time, x y z per marker (a row may stop
// early: the rest is missing).
MarkerTrial read_trc(const std::filesystem::path& path);
// CSV, comma-separated:
//   # units: mm          optional leading comment lines; "key: value" or "key = value" set
//   # rate: 120          units (default mm) and rate (Hz; default 0, unknown)
//   frame,time,LFHD_x,LFHD_y,LFHD_z,RFHD_x,...   header: "frame", optional "time", then per
//   1,0.0,101.5,20.1,1600.2,...                  marker NAME_x,NAME_y,NAME_z (or NAME.x ...),
// or a name spanning its three columns ("LFHD,," or "LFHD,LFHD,LFHD"), optionally followed by a
// row of x,y,z letters whose first cell is empty.
MarkerTrial read_marker_csv(const std::filesystem::path& path);
// By extension (any case): .c3d, .trc, .csv; another extension is a pgm::ParseError.
MarkerTrial read_markers(const std::filesystem::path& path);

}  // namespace registration
