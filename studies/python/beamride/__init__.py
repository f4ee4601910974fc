"""beamride from Python (docs/python.md): the functions of the command line, returning values.

    import beamride
    r = beamride.pulse({"vehicle": "type200", "resolution": 4, "mode": "axisymmetric"})
    r.summary["dU_mps"], r.history["Fx_N"]          # a dict, numpy arrays
    s = beamride.run("studies/examples/quickstart.json", db="results.db", jobs=2)
    beamride.Results("results.db").metrics("quickstart")   # a pandas DataFrame

Every function calls what the matching command calls (studies/cli/cmd_*.cpp); bad input raises
InputError (its .path is the JSON path, its .issues every problem); long calls release the GIL and
stop on Ctrl-C with KeyboardInterrupt.
"""

from dataclasses import dataclass

from . import _beamride
from ._beamride import InputError, QueryRefused, RunSummary, validate

__all__ = ["pulse", "aero", "optics", "scaling", "run", "validate", "Results", "PulseResult",
           "AeroResult", "RunSummary", "InputError", "QueryRefused"]


@dataclass(frozen=True)
class PulseResult:
    """One coupled pulse: summary.json's dict, history.csv's columns as numpy arrays and, for a case with
    wall_bins, wall_impulse.csv's columns as lists (None without; docs/coupling.md)."""
    summary: dict
    history: dict
    wall_impulse: dict = None

    def history_frame(self):
        import pandas
        return pandas.DataFrame(self.history)


@dataclass(frozen=True)
class AeroResult:
    """An aero case (docs/aero.md): each point's summary, each point's march (numpy arrays), the flight's tables."""
    points: list
    histories: list
    tables: dict


def pulse(case):
    """One coupled pulse of a single_pulse case (a dict or a case file), as `beamride pulse CASE.json`."""
    r = _beamride.pulse(case)
    return PulseResult(r["summary"], r["history"], r.get("wall_impulse"))


def aero(case):
    """The coefficients at every (mach, alpha_deg) point of an aero case, as `beamride aero CASE.json`."""
    r = _beamride.aero(case)
    return AeroResult(r["points"], r["histories"], r["tables"])


def optics(case):
    """One beam placement traced through the optics, as `beamride optics CASE.json --format json`."""
    return _beamride.optics(case)


def scaling(masses, vehicle="type200", length_exponent=None, area_exponent=None, inertia_exponent=None,
            energy_exponent=None, from_study=None, db="results.db", altitude_m=0.0, ambient_density=None):
    """The scaled vehicle at each mass (kg), as `beamride scaling --mass ...`: a DataFrame, one row per mass.

    The air of t* and u_lim is the US Standard Atmosphere 1976 at altitude_m (m, as --altitude-m), or
    ambient_density (kg/m^3, as --ambient-density; the paper's Eq. 34 takes 1.0).
    """
    import pandas
    if isinstance(masses, (int, float)):
        masses = [masses]
    return pandas.DataFrame(_beamride.scaling([float(m) for m in masses], vehicle, length_exponent,
                                              area_exponent, inertia_exponent, energy_exponent, from_study, db,
                                              float(altitude_m), ambient_density))


def run(study, db="results.db", jobs=None, fresh=False, cores=None, progress=None, max_runs=100_000):
    """Run a study (a dict or a study file) into db, as `beamride run`; returns a RunSummary.

    Complete runs are skipped; fresh=True deletes the study's previous runs first. progress: None (a bar
    where stderr is a terminal, nothing otherwise), or "auto", "bar", "plain", "none" as --progress.
    Ctrl-C stops the runs in progress, records them interrupted (the next run resumes them) and raises
    KeyboardInterrupt.
    """
    return _beamride.run(study, str(db), jobs, fresh, cores, progress, max_runs)


class Results:
    """A results database, read-only (the connection of `beamride query`): tables as pandas DataFrames."""

    def __init__(self, db="results.db"):
        self._db = _beamride._Results(str(db))

    @property
    def path(self):
        return self._db.path

    def studies(self):
        """One row per study, as `beamride studies`."""
        return self._db.studies()

    def runs(self, study):
        """One row per run of the study, as `beamride runs --study`."""
        return self._db.runs(study)

    def metrics(self, study, summary=False):
        """One row per run (variant, matrix values, seed, status, one column per metric), as `beamride
        metrics`; summary=True: n, mean, min, max per variant and metric, as `metrics --summary`."""
        return self._db.metrics(study, summary)

    def series(self, run_id):
        """The run's series: {name: DataFrame(i, t, value)}."""
        return self._db.series(int(run_id))

    def trajectory(self, run_id):
        """The run's trajectory, one row per pulse (the table's columns)."""
        return self._db.trajectory(int(run_id))

    def evaluations(self, run_id):
        """The run's evaluations, one row per evaluation: seq, pulse, f, status, message, wall_s, then
        x_0, x_1, ... and one column per extra (cache_hit, ...)."""
        rows, x, extras = self._db.evaluations(int(run_id))
        rows = rows.set_index("seq")
        if len(x):
            wide = x.pivot(index="seq", columns="i", values="value")
            wide.columns = [f"x_{i}" for i in wide.columns]
            rows = rows.join(wide)
        if len(extras):
            rows = rows.join(extras.pivot(index="seq", columns="name", values="value"))
        return rows.reset_index()

    def query(self, sql, params=()):
        """One read-only SQL statement (?1, ?2, ... bound to params), as `beamride query`; a statement that
        would write raises QueryRefused."""
        return self._db.query(sql, list(params))
