// Studies, holders and run claims: what lets several processes share one study on one database.
//
// A holder is one writer (one process): a row of `holders` with its host, pid and a heartbeat the
// writer thread renews every heartbeat_s. Another process treats the holder as dead when the
// heartbeat is older than its lease, or at once when the holder runs on the same host and its
// process is gone (kill(pid, 0)) — so a run left 'running' by a killed process is taken over by
// the next `beamride run` on that machine without waiting for the lease.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <mutex>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "db/bulk_insert.hpp"
#include "db/database.hpp"
#include "db/provenance.hpp"
#include "db/writer.hpp"
#include "db/writer_inserts.hpp"

namespace beamride::db {

double unix_time_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

namespace {

bool process_alive(std::int64_t pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// Two study definitions define the same runs when they differ at most in their prose: the study's
// and its variants' `description` (texts no run reads), so editing one resumes the recorded runs.
// Text that is not JSON (a definition written by hand) compares as text.
bool same_definition(const std::string& a, const std::string& b) {
  if (a == b) return true;
  const auto prose_free = [](const std::string& text) {
    nlohmann::json d = nlohmann::json::parse(text, nullptr, false);
    if (!d.is_object()) return d;
    d.erase("description");
    if (auto v = d.find("variants"); v != d.end() && v->is_array())
      for (nlohmann::json& variant : *v)
        if (variant.is_object()) variant.erase("description");
    return d;
  };
  const nlohmann::json x = prose_free(a), y = prose_free(b);
  return !x.is_discarded() && !y.is_discarded() && x == y;
}

// The holders of this process's open writers, by database file (device, inode): a holder with this
// process's pid is live only if it is one of them (else it is a dead process whose pid was reused).
using HolderKey = std::tuple<std::uint64_t, std::uint64_t, std::int64_t>;
std::mutex g_registry_mutex;
std::set<HolderKey> g_registry;

std::pair<std::uint64_t, std::uint64_t> file_id(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {0, 0};
  return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

}  // namespace

std::map<std::int64_t, Writer::Holder> Writer::holders(Connection& c) {
  std::map<std::int64_t, Holder> out;
  Statement& s = c.prepare("SELECT id, host, pid, heartbeat_at, lease_s FROM holders");
  while (s.step())
    out[s.column_int(0)] = {s.column_text(1), s.column_int(2), s.column_double(3), s.column_double(4)};
  s.reset();
  return out;
}

bool Writer::live(const std::map<std::int64_t, Holder>& hs, std::int64_t holder) const {
  if (holder == holder_) return true;
  auto it = hs.find(holder);
  if (it == hs.end()) return false;  // unregistered: its process ended (or a run of an older beamride)
  const Holder& h = it->second;
  if (h.host == host_) {
    if (h.pid == static_cast<std::int64_t>(::getpid())) {
      std::lock_guard lock(g_registry_mutex);
      return g_registry.count({file_.first, file_.second, holder}) > 0;
    }
    if (!process_alive(h.pid)) return false;
  }
  return unix_time_s() - h.heartbeat_at <= h.lease_s;
}

void Writer::register_holder(Connection& c) {
  file_ = file_id(path_);
  c.exec("BEGIN IMMEDIATE");
  try {
    const auto hs = holders(c);
    Statement& del = c.prepare("DELETE FROM holders WHERE id = ?1");
    for (const auto& [id, h] : hs)
      if (!live(hs, id)) del.bind(1, id).run();
    c.prepare(
         "INSERT INTO holders (host, pid, started_at, heartbeat_at, lease_s) VALUES (?1, ?2, ?3, ?4, ?5)")
        .bind(1, host_)
        .bind(2, static_cast<std::int64_t>(::getpid()))
        .bind(3, utc_now())
        .bind(4, unix_time_s())
        .bind(5, options_.lease_s)
        .run();
    holder_ = c.last_insert_id();
    c.exec("COMMIT");
    std::lock_guard lock(g_registry_mutex);
    g_registry.insert({file_.first, file_.second, holder_});
  } catch (...) {
    c.rollback();
    throw;
  }
}

void Writer::unregister_holder(Connection& c) {
  {
    std::lock_guard lock(g_registry_mutex);
    g_registry.erase({file_.first, file_.second, holder_});
  }
  c.prepare("DELETE FROM holders WHERE id = ?1").bind(1, holder_).run();
}

void Writer::heartbeat(Connection& c) {
  c.prepare("UPDATE holders SET heartbeat_at = ?2 WHERE id = ?1")
      .bind(1, holder_)
      .bind(2, unix_time_s())
      .run();
  if (c.changes() > 0) return;
  // Another process found this one stalled past its lease and removed it; register again under
  // the same id (runs it still holds stay its own; runs taken over are counted lost when they end).
  c.prepare(
       "INSERT INTO holders (id, host, pid, started_at, heartbeat_at, lease_s) VALUES (?1, ?2, ?3, ?4, ?5, "
       "?6)")
      .bind(1, holder_)
      .bind(2, host_)
      .bind(3, static_cast<std::int64_t>(::getpid()))
      .bind(4, utc_now())
      .bind(5, unix_time_s())
      .bind(6, options_.lease_s)
      .run();
}

std::int64_t Writer::open_study(const StudyRecord& s, bool fresh, const std::set<std::string>* fresh_keys) {
  return call<std::int64_t>([&](Connection& c) {
    // Runs inside the writer's BEGIN IMMEDIATE: the check below and the upsert are one transaction,
    // so of two processes registering different definitions at once the second sees the first's.
    bool replaced = false;
    Statement& old = c.prepare("SELECT definition, file_sha256, file_path FROM studies WHERE name = ?1");
    old.bind(1, s.name);
    if (old.step() && !same_definition(old.column_text(0), s.definition)) {
      const std::string hash = old.column_text(1), path = old.column_text(2);
      old.reset();
      if (!fresh)
        throw StudyConflict("study '" + s.name + "' is recorded in " + path_ + " with another definition (" +
                            (path.empty() ? "" : "'" + path + "', ") + "study-file hash " +
                            hash.substr(0, 12) + "…) than '" + s.file_path + "' (study-file hash " +
                            s.file_sha256.substr(0, 12) +
                            "…): a study name holds one definition; --fresh replaces the old "
                            "definition and deletes its runs, or give this study another name");
      replaced = true;
    }
    old.reset();
    // One statement for a new study and a study run again (resume, or a definition replaced by
    // --fresh): the provenance describes the latest run, created_at the first.
    Statement& up = c.prepare(
        "INSERT INTO studies (name, kind, description, file_path, file_sha256, definition, tool_version, "
        "git_commit, "
        "host, created_at, started_at, status, runs_expected) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
        "?10, ?10, "
        "'running', ?11) ON CONFLICT (name) DO UPDATE SET kind = excluded.kind, description = "
        "excluded.description, "
        "file_path = excluded.file_path, file_sha256 = excluded.file_sha256, definition = "
        "excluded.definition, "
        "tool_version = excluded.tool_version, git_commit = excluded.git_commit, host = excluded.host, "
        "started_at = "
        "excluded.started_at, finished_at = NULL, status = 'running', error = NULL, runs_expected = "
        "excluded.runs_expected RETURNING id");
    up.bind(1, s.name).bind(2, s.kind).bind(3, s.description).bind(4, s.file_path).bind(5, s.file_sha256);
    up.bind(6, s.definition).bind(7, tool_version()).bind(8, git_commit()).bind(9, host_).bind(10, utc_now());
    if (s.runs_expected > 0)
      up.bind(11, s.runs_expected);
    else
      up.bind(11, nullptr);
    up.step();
    const std::int64_t id = up.column_int(0);
    up.reset();
    if (fresh) {
      // The runs to delete: all of them, or (same definition, one shard) those of fresh_keys.
      const bool some = fresh_keys && !replaced;
      std::vector<std::int64_t> doomed;
      const auto hs = holders(c);
      Statement& q = c.prepare("SELECT id, run_key, status, holder FROM runs WHERE study_id = ?1");
      q.bind(1, id);
      while (q.step()) {
        if (some && !fresh_keys->count(q.column_text(1))) continue;
        doomed.push_back(q.column_int(0));
        if (q.column_text(2) != "running" || q.column_null(3)) continue;
        const std::int64_t h = q.column_int(3);
        if (h == holder_ || !live(hs, h)) continue;
        const Holder& other = hs.at(h);
        q.reset();
        throw RequestRefused("study '" + s.name + "' is being run by another process (" + other.host +
                             ", pid " + std::to_string(other.pid) + "): --fresh would delete its runs");
      }
      q.reset();
      if (!some) {
        delete_runs(c, "study_id = ?1", id);
        c.prepare("DELETE FROM metric_stats WHERE study_id = ?1").bind(1, id).run();
      } else if (!doomed.empty()) {
        for (const std::int64_t run : doomed) delete_runs(c, "id = ?1", run);
        // The statistics of the runs that stay (min and max cannot be taken out of them).
        c.prepare("DELETE FROM metric_stats WHERE study_id = ?1").bind(1, id).run();
        c.prepare(
             "INSERT INTO metric_stats (study_id, variant, name, n, sum, sum_sq, min, max, seq) SELECT "
             "r.study_id, r.variant, m.name, count(*), total(m.value), total(m.value * m.value), "
             "min(m.value), max(m.value), min(m.seq) FROM runs r JOIN metrics m ON m.run_id = r.id WHERE "
             "r.study_id = ?1 AND r.status = 'complete' AND m.value IS NOT NULL GROUP BY r.variant, m.name")
            .bind(1, id)
            .run();
      }
    }
    pending_.emplace_back(Change::study_opened, id);
    return id;
  });
}

std::map<std::string, RunState> Writer::run_states(std::int64_t study_id) {
  return call<std::map<std::string, RunState>>([study_id](Connection& c) {
    std::map<std::string, RunState> out;
    Statement& s = c.prepare("SELECT run_key, id, status, attempts FROM runs WHERE study_id = ?1");
    s.bind(1, study_id);
    while (s.step()) out[s.column_text(0)] = {s.column_int(1), s.column_text(2), s.column_int(3)};
    s.reset();
    return out;
  });
}

std::map<std::string, std::string> Writer::run_statuses(std::int64_t study_id) {
  std::map<std::string, std::string> out;
  for (auto& [key, state] : run_states(study_id)) out[key] = state.status;
  return out;
}

std::vector<Claim> Writer::claim(Connection& c, std::int64_t study_id, const std::vector<RunRecord>& runs,
                                 const std::vector<RunState>* seen) {
  const auto hs = holders(c);
  std::vector<Claim> out(runs.size());
  std::vector<std::pair<std::size_t, std::int64_t>> inserts;  // (run, attempts)
  Statement& find =
      c.prepare("SELECT id, status, holder, attempts FROM runs WHERE study_id = ?1 AND run_key = ?2");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    find.bind(1, study_id).bind(2, runs[i].run_key);
    if (!find.step()) {
      find.reset();
      inserts.emplace_back(i, 1);
      continue;
    }
    const std::int64_t id = find.column_int(0), attempts = find.column_int(3);
    const std::string status = find.column_text(1);
    const std::int64_t holder = find.column_null(2) ? 0 : find.column_int(2);
    find.reset();
    bool take = false;
    if (status == "complete")
      out[i].outcome = ClaimOutcome::complete;
    else if (status == "running")
      take = holder != holder_ && !live(hs, holder);
    else if (status == "interrupted")
      take = true;
    else
      take = !seen || ((*seen)[i].id == id && (*seen)[i].attempts == attempts);  // failed: once per session
    if (!take) {
      if (status == "failed")
        out[i].outcome = ClaimOutcome::done;
      else if (status == "running")
        out[i].outcome = ClaimOutcome::held;
      continue;
    }
    delete_runs(c, "id = ?1", id);  // the previous attempt and every row it left
    inserts.emplace_back(i, attempts + 1);
  }
  if (inserts.empty()) return out;
  Statement& top = c.prepare("SELECT coalesce(max(id), 0) FROM runs");
  top.step();
  std::int64_t next = top.column_int(0) + 1;
  top.reset();
  const std::string now = utc_now();
  BulkInsert& r = inserts_->runs;
  for (const auto& [i, attempts] : inserts) {
    const RunRecord& run = runs[i];
    out[i] = {ClaimOutcome::claimed, next++};
    claimed_[out[i].run_id] = {study_id, run.variant};
    r.add(out[i].run_id).add(study_id).add(std::string_view(run.run_key)).add(run.index);
    r.add(std::string_view(run.variant))
        .add(static_cast<std::int64_t>(run.seed))
        .add(std::string_view(run.params));
    r.add(std::string_view("running"))
        .add(std::string_view(tool_version()))
        .add(std::string_view(git_commit()));
    r.add(std::string_view(run.study_sha256)).add(std::string_view(host_)).add(std::string_view(run.worker));
    r.add(std::string_view(now)).add(attempts).add(holder_);
    r.end_row();
  }
  r.flush();
  BulkInsert& p = inserts_->params;
  for (const auto& [i, attempts] : inserts)
    for (const auto& row : runs[i].param_rows) {
      p.add(out[i].run_id)
          .add(std::string_view(row.name))
          .add(static_cast<std::int64_t>(row.in_matrix ? 1 : 0));
      p.add(row.value).add(row.text).end_row();
    }
  p.flush();
  return out;
}

std::vector<Claim> Writer::claim_runs(std::int64_t study_id, const std::vector<RunRecord>& runs,
                                      const std::vector<RunState>& seen) {
  if (seen.size() != runs.size()) throw std::logic_error("claim_runs: one seen state per run");
  return call<std::vector<Claim>>([&](Connection& c) { return claim(c, study_id, runs, &seen); });
}

std::int64_t Writer::begin_run(std::int64_t study_id, const RunRecord& run) {
  return call<std::int64_t>([&](Connection& c) {
    const Claim got = claim(c, study_id, {run}, nullptr).at(0);
    if (got.outcome == ClaimOutcome::complete) throw DbError("run " + run.run_key + " is already complete");
    if (got.outcome != ClaimOutcome::claimed)
      throw DbError("run " + run.run_key + " is running in another process");
    return got.run_id;
  });
}

void Writer::finish_study(std::int64_t study_id, const std::string& status, const std::string& error,
                          double wall_s) {
  enqueue({[=, this](Connection& c) {
             pending_.emplace_back(Change::study_finished, study_id);
             const auto hs = holders(c);
             Statement& q = c.prepare(
                 "SELECT DISTINCT holder FROM runs WHERE study_id = ?1 AND status = 'running' AND holder IS "
                 "NOT NULL");
             q.bind(1, study_id);
             bool others = false;
             while (!others && q.step()) others = q.column_int(0) != holder_ && live(hs, q.column_int(0));
             q.reset();
             std::string final_status = status, final_error = error;
             if (final_status == "complete") {
               Statement& f =
                   c.prepare("SELECT count(*) FROM runs WHERE study_id = ?1 AND status = 'failed'");
               f.bind(1, study_id).step();
               const std::int64_t failed = f.column_int(0);
               f.reset();
               if (failed > 0) {
                 final_status = "failed";
                 final_error = std::to_string(failed) + " runs failed";
               }
             }
             if (final_status == "complete") {
               // Complete only when every run of the study file is (a shard holds a slice of them).
               Statement& n = c.prepare(
                   "SELECT runs_expected, (SELECT count(*) FROM runs WHERE study_id = ?1 AND status = "
                   "'complete') FROM studies WHERE id = ?1");
               n.bind(1, study_id).step();
               const bool known = !n.column_null(0);
               const std::int64_t expected = known ? n.column_int(0) : 0, complete = n.column_int(1);
               n.reset();
               if (known && complete < expected) {
                 final_status = "interrupted";
                 final_error = std::to_string(expected - complete) + " of " + std::to_string(expected) +
                               " runs not complete";
               }
             }
             Statement& u = c.prepare(
                 "UPDATE studies SET status = ?2, error = ?3, wall_s = ?4, finished_at = ?5 WHERE id = ?1");
             u.bind(1, study_id).bind(2, others ? std::string("running") : final_status).bind(4, wall_s);
             if (others)
               u.bind(5, nullptr);
             else
               u.bind(5, utc_now());
             if (others || final_error.empty())
               u.bind(3, nullptr);
             else
               u.bind(3, final_error);
             u.run();
             if (metric_names_changed_) refresh_metrics_view(c);
             metric_names_changed_ = false;
           },
           nullptr});
}

}  // namespace beamride::db
