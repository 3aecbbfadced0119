#include "batch_command.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "progress_line.hpp"
#include "registration/job.hpp"
#include "registration/manifest.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

using namespace registration;
namespace fs = std::filesystem;

namespace {

// One manifest row and where its result goes.
struct Row : ManifestRow {
  fs::path result;
};

std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      std::size_t a = 0, b = 0;
      const unsigned long i = std::stoul(text.substr(0, slash), &a);
      const unsigned long k = std::stoul(text.substr(slash + 1), &b);
      if (a == slash && b == text.size() - slash - 1 && k > 0 && i < k) return {i, k};
    }
  } catch (const std::exception&) {
  }
  throw pgm::Error("--shard must be I/N with 0 <= I < N, not \"" + text + "\"");
}

// Whether `result` is there and newer than every input it was made from.
bool up_to_date(const Row& r) {
  std::error_code ec;
  const auto made = fs::last_write_time(r.result, ec);
  if (ec) return false;
  for (const std::string& input : {r.trial, r.mesh, r.priors})
    if (!input.empty()) {
      const auto t = fs::last_write_time(input, ec);
      if (ec || t > made) return false;
    }
  return true;
}

struct Outcome {
  std::string status = "failed", error;  // done, skipped or failed
  std::size_t placed = 0, untrusted = 0, missing = 0;
  double spread_mm = -1.0, seconds = 0.0;
};

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

int run_batch(const BatchArgs& a) {
  validate(a.request.options);
  const auto [shard, shards] = parse_shard(a.shard);
  if (a.jobs < 1) throw pgm::Error("--jobs must be at least 1");
  const fs::path outdir = a.output;
  fs::create_directories(outdir);
  std::vector<Row> rows;
  {
    const std::vector<ManifestRow> all = read_manifest(a.manifest);
    for (std::size_t k = shard; k < all.size(); k += shards)
      rows.push_back({all[k], outdir / all[k].result_name});
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::mutex lock;  // the log, and the meshes shared by rows
  // Mesh, units, groups -> the mesh read (and proposed from) once for every row on it, and
  // whether its proposed priors are in OUTDIR yet.
  std::map<std::string, std::shared_ptr<const PreparedMesh>> meshes;
  std::set<std::string> written;
  ProgressLine progress("mocapreg batch: ");
  std::size_t finished = 0;
  // A row's end: its line (an error stays on the screen), rows left and the time they need.
  const auto said = [&](const Row& r, const Outcome& out) {
    std::lock_guard<std::mutex> hold(lock);
    ++finished;
    if (out.status == "failed") {
      progress.print(a.manifest + ":" + std::to_string(r.line) + ": " + out.error);
      return;
    }
    if (a.quiet) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string line = "row " + std::to_string(finished) + " of " + std::to_string(rows.size()) +
                       ", " + r.trial + ": " + out.status;
    if (out.status == "done") line += " (" + std::to_string(out.placed) + " markers)";
    if (finished < rows.size())
      line += ", about " +
              std::to_string(int(elapsed / double(finished) * double(rows.size() - finished))) +
              " s left";
    progress.update(line);
  };
  // A row's mesh, read and proposed from once for every row on it; for a row without priors the
  // proposed priors are kept in OUTDIR.
  const auto mesh_for = [&](const Row& r, const RegistrationRequest& q) {
    std::string key = r.mesh + "|" + r.mesh_units;
    for (const auto& g : r.mesh_groups) key += "|" + g;
    std::lock_guard<std::mutex> hold(lock);
    auto& m = meshes[key];
    // Prepared again only where a row without priors needs the proposal that an earlier row's
    // options did not ask for.
    if (!m || (q.priors.empty() && !m->proposal && m->no_proposal.empty()))
      m = std::make_shared<const PreparedMesh>(prepare_mesh(q));
    if (q.priors.empty() && m->proposal && !written.count(key)) {
      write_priors(outdir / ("proposed_priors_" + std::to_string(written.size()) + "_" +
                             fs::path(r.mesh).stem().string() + ".json"),
                   step_priors(*m->proposal));
      written.insert(key);
    }
    return m;
  };

  std::vector<Outcome> outcomes(rows.size());
  std::atomic<std::size_t> next{0};
  const int threads_each = std::max(1, omp_get_max_threads() / a.jobs);
  const auto work = [&] {
    omp_set_num_threads(threads_each);
    for (std::size_t k; (k = next++) < rows.size();) {
      const Row& r = rows[k];
      Outcome& out = outcomes[k];
      const auto started = std::chrono::steady_clock::now();
      if (up_to_date(r)) {
        out.status = "skipped";
        said(r, out);
        continue;
      }
      try {
        RegistrationRequest q = a.request;
        q.options.progress = {};
        q.markers = r.trial;
        q.mesh = r.mesh;
        q.mesh_groups = r.mesh_groups;
        if (!r.mesh_units.empty()) q.mesh_units = length_unit_from_string(r.mesh_units);
        if (!r.frames.empty()) q.frames = r.frames;
        q.priors = r.priors;
        const TrialRegistration t = register_trial(q, *mesh_for(r, q));
        write_result(r.result, t.result, t.info, t.frames);
        out.status = "done";
        out.placed = t.result.markers.size();
        out.missing = t.result.missing.size();
        std::vector<double> spreads;
        for (const PlacedMarker& m : t.result.markers) {
          out.untrusted += m.confidence >= 0.0 && m.confidence < kTrustedConfidence;
          if (m.spread >= 0.0) spreads.push_back(1000.0 * m.spread);
        }
        if (!spreads.empty()) {
          std::nth_element(spreads.begin(), spreads.begin() + spreads.size() / 2, spreads.end());
          out.spread_mm = spreads[spreads.size() / 2];
        }
      } catch (const std::exception& e) {
        out.error = e.what();
      }
      out.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      said(r, out);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::min<int>(a.jobs, int(rows.size())); ++j) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  // The shard's figures, one row per trial (a shard of its own file, so shards never collide).
  const fs::path table =
      outdir / ("batch_" + std::to_string(shard) + "_of_" + std::to_string(shards) + ".csv");
  std::size_t done = 0, skipped = 0, failed = 0;
  pgm::write_file_atomically(table, [&](std::ostream& csv) {
    csv << "trial,result,status,markers,untrusted,missing,median_spread_mm,seconds,error\n";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Outcome& o = outcomes[k];
      done += o.status == "done", skipped += o.status == "skipped", failed += o.status == "failed";
      csv << csv_quoted(rows[k].trial) << "," << csv_quoted(rows[k].result.string()) << ","
          << o.status << ",";
      if (o.status == "done")
        csv << o.placed << "," << o.untrusted << "," << o.missing << ","
            << (o.spread_mm >= 0.0 ? std::to_string(o.spread_mm) : "") << ",";
      else
        csv << ",,,,";
      csv << o.seconds << "," << csv_quoted(o.error) << "\n";
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream summary;
  summary << "shard " << shard << "/" << shards << ": " << rows.size() << " rows, " << done
          << " done, " << skipped << " skipped (up to date), " << failed << " failed, " << seconds
          << " s; " << table.string();
  progress.print(summary.str());
  return failed ? 1 : 0;
}

}  // namespace mocapreg
