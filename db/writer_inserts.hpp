// The writer's prepared multi-row inserts (private to db/writer*.cpp): one per table, created once
// per writer, each statement prepared on first use.
#pragma once

#include <string>

#include "db/bulk_insert.hpp"
#include "db/records.hpp"
#include "db/writer.hpp"

namespace beamride::db {

inline std::string trajectory_insert_head() {
  std::string head = "INSERT INTO trajectory (run_id, pulse, evaluations";
  for (const auto& col : kTrajectoryColumns) head += std::string(", ") + col.name;
  return head + ")";
}

struct Writer::Inserts {
  explicit Inserts(Connection& c)
      : evaluation_rows(
            c, "INSERT INTO evaluations (run_id, seq, pulse, f, status, message, wall_s, nx, x0, x1, x2, x3)",
            12, 64),
        x_rest(c, "INSERT INTO evaluation_x_rest (run_id, seq, i, value)", 4, 128),
        extras(c, "INSERT INTO evaluation_extras (run_id, seq, name, value)", 4, 128),
        trajectory(c, trajectory_insert_head(), 3 + static_cast<int>(std::size(kTrajectoryColumns)), 32),
        series(c, "INSERT INTO series (run_id, name, i, t, value)", 5, 128),
        metrics(c, "INSERT INTO metrics (run_id, name, value, text, seq)", 5, 64),
        runs(c,
             "INSERT INTO runs (id, study_id, run_key, run_index, variant, seed, params, status, "
             "tool_version, "
             "git_commit, study_sha256, host, worker, started_at, attempts, holder)",
             16, 32),
        params(c, "INSERT INTO run_params (run_id, name, in_matrix, value, text)", 5, 128) {}

  // x0..x3 in the row, components from 4 on in evaluation_x_rest.
  void evaluations(std::int64_t run_id, const EvaluationBatch& b) {
    std::size_t message = 0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      BulkInsert& e = evaluation_rows;
      e.add(run_id).add(b.seq[k]);
      if (b.pulse[k] >= 0)
        e.add(b.pulse[k]);
      else
        e.add(nullptr);
      e.add(b.f[k]).add(std::string_view(b.status_names.at(b.status[k])));
      if (message < b.messages.size() && b.messages[message].row == k)
        e.add(std::string_view(b.messages[message++].value));
      else
        e.add(nullptr);
      e.add(b.wall_s[k]);
      const std::uint32_t begin = b.x_begin[k], n = b.x_begin[k + 1] - begin;
      e.add(static_cast<std::int64_t>(n));
      for (std::uint32_t i = 0; i < 4; ++i)
        if (i < n)
          e.add(b.x[begin + i]);
        else
          e.add(nullptr);
      e.end_row();
      for (std::uint32_t i = 4; i < n; ++i) {
        x_rest.add(run_id).add(b.seq[k]).add(static_cast<std::int64_t>(i)).add(b.x[begin + i]);
        x_rest.end_row();
      }
    }
    for (const auto& x : b.extras) {
      extras.add(run_id).add(b.seq[x.row]).add(std::string_view(x.name)).add(x.value);
      extras.end_row();
    }
    evaluation_rows.flush();
    x_rest.flush();
    extras.flush();
  }

  BulkInsert evaluation_rows, x_rest, extras, trajectory, series, metrics, runs, params;
};

}  // namespace beamride::db
