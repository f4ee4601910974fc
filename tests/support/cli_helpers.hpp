// Helpers for tests that drive the beamride executable.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace beamride::testing {

struct CommandResult {
  int status = -1;  // exit status, or 128 + signal
  std::string out, err;
};

// Runs build/beamride with the arguments in dir; the arguments are shell-quoted.
CommandResult run_beamride(const std::vector<std::string>& args, const std::filesystem::path& dir);
// The same as a user who cannot write what root made read-only: as root (CI), as nobody through
// setpriv; otherwise as this user, whose chmod'ed directories refuse it already.
CommandResult run_beamride_unprivileged(const std::vector<std::string>& args,
                                        const std::filesystem::path& dir);

struct TempDir {
  TempDir();
  ~TempDir();
  std::filesystem::path path;
};

void write_file(const std::filesystem::path& p, const std::string& text);
std::string read_file(const std::filesystem::path& p);
// One integer from a SQL query on a database file (opened read-only).
long long sql_int(const std::filesystem::path& db, const std::string& sql);
// Every row of a query, each as its columns' text joined by '|', in the query's order.
std::vector<std::string> sql_rows(const std::filesystem::path& db, const std::string& sql);
// The first column of the first row as text ("" when there is no row or it is NULL).
std::string sql_text(const std::filesystem::path& db, const std::string& sql);

// Starts build/beamride in dir without waiting; its stdout and stderr go to dir/<log>.out, .err.
pid_t spawn_beamride(const std::vector<std::string>& args, const std::filesystem::path& dir,
                     const std::string& log = ".bg");
// Waits until at least n runs of the database are complete; fails the test if the process ends
// first or it takes over 30 s.
void wait_for_complete_runs(const std::filesystem::path& db, long long n, pid_t pid);
// The exit status of a spawned process (128 + signal when killed).
int wait_for_exit(pid_t pid);

// A scaling_theory study of n runs (one mass each).
std::string many_masses_study(int n, const std::string& name = "many");
// A flight study named "flights" of `seeds` GA flights (seeds 1..seeds) of a few hundred
// milliseconds each on the linear map: long enough to kill a process in the middle of one.
std::string ga_flights_study(int seeds);
// A results database at `db` holding one single_pulse study named "sweep" written through db::Writer:
// two pulses of the 32.5-g vehicle at E = 100 and 200 J, coarse, untilted, on the beam axis
// (offset_y_m = 0, dU_y = dOmega_z = 0) or, with off_axis, 5 mm off it (dU_y and dOmega_z a
// hundredth of dU_x). Impulse k_b E with k_b = 1.0e-4 N s/J exactly and Dt_b = 1 ms (420 J / E)^(1/2)
// (Eq. 31 with Dt_b0 = 1 ms, r/r0 = 1); the histories F_x = F0 exp(-t / 50 us) at 60 samples
// logarithmically spaced from 1 us, dU_x its running integral over the mass.
// mass_kg replaces the vehicle's mass (nothing else changes with it).
void write_pulse_sweep(const std::filesystem::path& db, bool off_axis = false, double mass_kg = 0.0325);

// A results database at `db` for the reports' grid uncertainty, written through db::Writer
// (docs/convergence.md#grid-uncertainty-in-the-reports):
// - "conv", a complete convergence study of the type 200's on-axis pulse at its file's 420 J
//   (base case {"vehicle": "type200", "mode": "axisymmetric", "threads": 1}), at 24, 32, 48 and 64
//   cells per radius (h = 0.05 m / cells), one lattice position each, judging kb_NsJ and dU_x_mps:
//   kb_NsJ = kUncertaintyKb0 + kUncertaintyKbC h^2 exactly (monotone, p = 2), dU_x_mps alternating
//   around 1 m/s (+-0.01, +-0.02: oscillatory);
// - "sweep", single_pulse at 48 cells ({"vehicle": "type200", "resolution": 48}, matrix energy_J
//   100 and 420 J): k_b and dU_x of the 420-J run are those of "conv" at 48 cells, the impulse k_b E;
// - "sweep40", the same two pulses at 40 cells (a grid "conv" does not have);
// - "partial", a convergence study with one of its two runs complete; "other", a convergence study
//   of another energy (energy_J 300 in its case).
inline constexpr double kUncertaintyKb0 = 9.0e-5, kUncertaintyKbC = 0.4;  // N s/J, N s/(J m^2)
void write_uncertainty_fixture(const std::filesystem::path& db);

// No duplicate run keys, no orphan rows, integrity and foreign keys intact.
void expect_consistent(const std::filesystem::path& db);

}  // namespace beamride::testing
