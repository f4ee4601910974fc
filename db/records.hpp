// The rows the results database stores for a run (docs/database.md). Plain values: study kinds fill
// them, the single writer inserts them.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace beamride::db {

// One objective evaluation: a row of `evaluations` (x0..x3 the first components of x, the others
// in `evaluation_x_rest`; the view `evaluation_x` lists them all), extras in `evaluation_extras`.
struct EvaluationRow {
  std::int64_t seq = 0;     // order of evaluation within the run (0-based, strictly increasing)
  std::int64_t pulse = -1;  // for per-pulse optimisations (flight), else -1
  double f = 0.0;
  std::string status = "ok";  // ok | failed
  std::string message;
  double wall_s = 0.0;
  std::vector<double> x;
  std::map<std::string, double> extras;
};

// A run's evaluations in columns, as the recorder buffers them and the writer inserts them: no
// allocation per evaluation (x, statuses, messages and extras are flattened), so that recording
// every evaluation of a flight costs little beside the flight itself.
struct EvaluationBatch {
  struct Text {
    std::uint32_t row;  // index of the evaluation in the batch
    std::string value;
  };
  struct Extra {
    std::uint32_t row;
    std::string name;
    double value;
  };
  std::vector<std::int64_t> seq, pulse;
  std::vector<double> f, wall_s;
  std::vector<std::uint16_t> status;  // index into status_names ("ok", "failed", …)
  std::vector<std::string> status_names;
  std::vector<Text> messages;             // the non-empty messages, in row order
  std::vector<std::uint32_t> x_begin{0};  // evaluation k has x[x_begin[k] .. x_begin[k + 1])
  std::vector<double> x;
  std::vector<Extra> extras;  // in row order

  std::size_t size() const { return seq.size(); }
  bool empty() const { return seq.empty(); }
  void add(const EvaluationRow& row) {
    const auto k = static_cast<std::uint32_t>(seq.size());
    seq.push_back(row.seq);
    pulse.push_back(row.pulse);
    f.push_back(row.f);
    wall_s.push_back(row.wall_s);
    std::size_t s = 0;
    while (s < status_names.size() && status_names[s] != row.status) ++s;
    if (s == status_names.size()) status_names.push_back(row.status);
    status.push_back(static_cast<std::uint16_t>(s));
    if (!row.message.empty()) messages.push_back({k, row.message});
    x.insert(x.end(), row.x.begin(), row.x.end());
    x_begin.push_back(static_cast<std::uint32_t>(x.size()));
    for (const auto& [name, value] : row.extras) extras.push_back({k, name, value});
  }
  void reserve(std::size_t n, std::size_t dimension) {
    seq.reserve(n);
    pulse.reserve(n);
    f.reserve(n);
    wall_s.reserve(n);
    status.reserve(n);
    x_begin.reserve(n + 1);
    x.reserve(n * dimension);
  }
};

// One row per pulse of a flight, with fixed columns.
struct TrajectoryRow {
  std::int64_t pulse = 0;
  double t_s = 0;
  double x_m = 0, y_m = 0, z_m = 0;              // x is altitude
  double vx_mps = 0, vy_mps = 0, vz_mps = 0;     // reference frame
  double p_radps = 0, q_radps = 0, r_radps = 0;  // body rates
  double qw = 1, qx = 0, qy = 0, qz = 0;         // attitude quaternion body -> reference
  double lateral_offset_m = 0;                   // vehicle distance from the launch axis
  double angular_offset_rad = 0;                 // angle between body axis and the beam
  double beam_y_m = 0, beam_z_m = 0;             // laser aim point chosen for this pulse
  double objective = 0;
  std::int64_t evaluations = 0;
  double decay_factor = 1;  // Eqs. 10-11 factor applied at this pulse
};

// One result of an expensive evaluation kept for reuse (table evaluation_cache, schema v3): any
// run of any study in the database whose evaluation has the same key reads it instead of
// computing it again. The key covers the inputs and the code version, so a changed model misses.
struct CachedEvaluation {
  std::int64_t id = 0;                   // row id, once stored
  std::string key;                       // SHA-256 hex of the canonical JSON {kind, inputs, code_version}
  std::string kind;                      // what was computed (e.g. "coupled_pulse")
  std::string inputs;                    // canonical JSON of everything the result depends on
  std::string code_version;              // tool version and git commit of the binary that computed it
  std::string status = "ok";             // ok | failed
  std::string message;                   // the reason of a failure
  double wall_s = 0.0;                   // what computing it took
  std::string study, run_key;            // who computed it (the run may since have been deleted)
  std::map<std::string, double> values;  // the results by name (evaluation_cache_values)
  struct Sample {
    std::string name;
    std::int64_t i = 0;
    double t = 0, value = 0;
  };
  std::vector<Sample> series;  // histories (evaluation_cache_series), when kept
};
// The trajectory's real-valued columns, in one place for the writer and the MPI messages.
struct TrajectoryColumn {
  const char* name;
  double TrajectoryRow::*value;
};
inline constexpr TrajectoryColumn kTrajectoryColumns[] = {
    {"t_s", &TrajectoryRow::t_s},
    {"x_m", &TrajectoryRow::x_m},
    {"y_m", &TrajectoryRow::y_m},
    {"z_m", &TrajectoryRow::z_m},
    {"vx_mps", &TrajectoryRow::vx_mps},
    {"vy_mps", &TrajectoryRow::vy_mps},
    {"vz_mps", &TrajectoryRow::vz_mps},
    {"p_radps", &TrajectoryRow::p_radps},
    {"q_radps", &TrajectoryRow::q_radps},
    {"r_radps", &TrajectoryRow::r_radps},
    {"qw", &TrajectoryRow::qw},
    {"qx", &TrajectoryRow::qx},
    {"qy", &TrajectoryRow::qy},
    {"qz", &TrajectoryRow::qz},
    {"lateral_offset_m", &TrajectoryRow::lateral_offset_m},
    {"angular_offset_rad", &TrajectoryRow::angular_offset_rad},
    {"beam_y_m", &TrajectoryRow::beam_y_m},
    {"beam_z_m", &TrajectoryRow::beam_z_m},
    {"objective", &TrajectoryRow::objective},
    {"decay_factor", &TrajectoryRow::decay_factor}};

struct ArtifactRow {
  std::string name;
  std::string kind;  // datamap | vtk | csv | json …
  std::string path;  // file written by the run
  std::string description;
};

}  // namespace beamride::db
