#!/usr/bin/python3
"""Optuna on beamride's coupled pulse: the shroud design of studies/examples/shroud-design.json searched by
Optuna's TPE sampler, every trial's pulse computed once through beamride's evaluation cache
(docs/python.md#optuna-and-the-evaluation-cache), and the result beside the shroud-design study's
optimizers in one table.

Each trial is a one-point pulse_design study run by beamride.run into the results database: its reference
design (the `pulse`) is the trial's shroud, and a one-evaluation optimizer that starts there, so the
trial's one pulse is computed once and recorded in the evaluation cache. A trial's study is named after
its point, and the sampler is seeded: a rerun proposes the same points, finds their runs complete and
computes nothing.

    PYTHONPATH=build/python python3 studies/examples/python/optuna_shroud.py --trials 12
    PYTHONPATH=build/python python3 studies/examples/python/optuna_shroud.py --trials 3 --resolution 4 \\
        --db tiny.db --compare tiny-shroud.json
"""

import argparse
import hashlib
import json
import pathlib
import sys

import optuna
import pandas

import beamride

HERE = pathlib.Path(__file__).resolve().parent
SHROUD_DESIGN = HERE.parent / "shroud-design.json"


def load_compare(path, resolution):
    """The compared study: its design space, objective and reference pulse; renamed when the resolution is
    changed (a changed definition under the recorded name would be refused)."""
    study = json.loads(pathlib.Path(path).read_text())
    if resolution is not None:
        study["pulse"] = {**study["pulse"], "resolution": resolution}
        study["name"] = f"{study['name']}-r{resolution}"
    return study


def trial_study(compare, point):
    """The pulse_design study of one trial: the reference pulse at the trial's shroud, one evaluation."""
    length, centre = point["shroud_length_m"], point["shroud_centre_station_m"]
    pulse = dict(compare["pulse"])
    # the stations as pulse_design's design space writes them (docs/pulse_design.md#the-problem)
    pulse["geometry"] = {**pulse.get("geometry", {}), "shroud_aft_station_m": centre - 0.5 * length,
                         "shroud_fore_station_m": centre + 0.5 * length}
    key = hashlib.sha256(json.dumps([compare["name"], pulse], sort_keys=True).encode()).hexdigest()[:12]
    return {
        "name": f"optuna-{compare['name']}-{key}",
        "kind": "pulse_design",
        "description": f"one Optuna trial of {compare['name']}: shroud length {length} m, centre {centre} m",
        "pulse": pulse,
        "design": compare["design"],
        "objective": compare["objective"],
        "start": "reference",
        "optimizer": {"kind": "nlopt", "algorithm": "LN_BOBYQA", "max_evals": 1},
        "seeds": [1],
    }


def computed_pulses(db):
    """Pulses computed into the database so far (each cache entry's computations; 1 each when none is
    computed twice)."""
    if not pathlib.Path(db).exists():
        return 0
    n = beamride.Results(db).query("SELECT coalesce(sum(computations), 0) AS n FROM evaluation_cache")
    return int(n["n"][0])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trials", type=int, default=12, help="Optuna trials (default 12, the budget of the study's optimizers)")
    p.add_argument("--resolution", type=int, help="cells per radius of every pulse (default: the compared study's)")
    p.add_argument("--db", default="results.db", help="results database (default results.db)")
    p.add_argument("--compare", default=str(SHROUD_DESIGN), help="the pulse_design study to search and compare with")
    p.add_argument("--no-compare-run", action="store_true", help="do not run the compared study (show it if recorded)")
    p.add_argument("--seed", type=int, default=1, help="the TPE sampler's seed")
    p.add_argument("--jobs", type=int, default=1, help="runs at once of the compared study")
    a = p.parse_args(argv)

    compare = load_compare(a.compare, a.resolution)
    beamride.validate(compare)  # a bad file is refused before anything runs
    before = computed_pulses(a.db)
    if not a.no_compare_run:
        beamride.run(compare, db=a.db, jobs=a.jobs)
    goal = compare["objective"]["goal"]
    quantity = compare["objective"]["quantity"]
    bounds = {d["name"]: (d["lower"], d["upper"]) for d in compare["design"]}

    def objective(trial):
        point = {n: trial.suggest_float(n, lo, hi) for n, (lo, hi) in bounds.items()}
        study = trial_study(compare, point)
        beamride.run(study, db=a.db, jobs=1)
        m = beamride.Results(a.db).metrics(study["name"])
        trial_computed.append(int(m["computed_evaluations"][0]))
        if m["status"][0] != "complete" or m["failed_evaluations"][0] > 0:
            raise optuna.TrialPruned(f"the pulse of {point} failed")
        return float(m[f"reference.{quantity}"][0])

    trial_computed = []  # pulses each trial's run computed (0 when its run was complete already)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize" if goal == "maximize" else "minimize",
                                sampler=optuna.samplers.TPESampler(seed=a.seed))
    study.optimize(objective, n_trials=a.trials)
    computed = computed_pulses(a.db) - before

    # one row per optimizer: the compared study's variants, then Optuna's
    rows = []
    res = beamride.Results(a.db)
    names = set(res.studies()["name"])
    if compare["name"] in names:
        for _, r in res.metrics(compare["name"]).iterrows():
            rows.append({"optimizer": r["variant"], f"best {quantity}": r.get(f"best.{quantity}"),
                         **{n: r.get(f"best.{n}") for n in bounds},
                         "evaluations": r.get("evaluations"), "computed": r.get("computed_evaluations")})
    completed = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    rows.append({"optimizer": "optuna-tpe", f"best {quantity}": study.best_value if completed else None,
                 **{n: study.best_params.get(n) if completed else None for n in bounds},
                 "evaluations": len(study.trials), "computed": sum(trial_computed)})
    table = pandas.DataFrame(rows)
    print(table.to_string(index=False))
    print(f"pulses computed by this invocation: {computed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
