// An optimizer's evaluation as the row the recorder takes (db/records.hpp): the kinds that run an
// optimizer record each evaluation through this one conversion, then add what is theirs (extras, pulse).
#pragma once

#include "db/records.hpp"
#include "optimizers/optimizer.hpp"

namespace beamride::studies {

inline db::EvaluationRow evaluation_row(const opt::EvaluationRecord& r) {
  db::EvaluationRow row;
  row.seq = static_cast<std::int64_t>(r.seq);
  row.f = r.eval.f;
  row.status = r.eval.status == opt::EvalStatus::ok ? "ok" : "failed";
  row.message = r.eval.message;
  row.wall_s = r.wall_s;
  row.x = r.x;
  return row;
}

}  // namespace beamride::studies
