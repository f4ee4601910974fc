# beamride.run, .validate and .Results: the study runner and the read-only queries of the commands,
# with Ctrl-C mapped to the runner's stop request (docs/python.md).
import _thread
import contextlib
import json
import os
import sqlite3
import subprocess
import sys
import threading
import time

import pandas
import pytest

import beamride
from conftest import BINARY, SOURCE_DIR, TINY_PULSE

QUICKSTART = SOURCE_DIR / "studies" / "examples" / "quickstart.json"


def test_validate_counts_runs_and_names_the_bad_field():
    assert beamride.validate(str(QUICKSTART)) == {"name": "quickstart", "kind": "scaling_theory", "runs": 3}
    study = json.loads(QUICKSTART.read_text())
    with pytest.raises(beamride.InputError) as e:
        beamride.validate({**study, "matrix": {"mass_kg": [1.0, -2.0]}})
    assert e.value.path.startswith("/matrix/mass_kg"), e.value.issues
    with pytest.raises(beamride.InputError) as e:
        beamride.validate({**study, "kind": "no_such_kind"})
    assert e.value.path == "/kind"


def test_run_records_what_the_command_records_and_skips_complete_runs(tmp_path):
    db = tmp_path / "py.db"
    s = beamride.run(str(QUICKSTART), db=db, jobs=1)
    assert (s.total, s.complete, s.skipped, s.failed, s.interrupted) == (3, 3, 0, 0, 0)
    again = beamride.run(str(QUICKSTART), db=db, jobs=1)
    assert (again.complete, again.skipped) == (0, 3)  # resumed: nothing computed

    cli_db = tmp_path / "cli.db"
    subprocess.run([BINARY, "run", QUICKSTART, "--db", cli_db, "--jobs", "1", "--progress", "none"], check=True)
    res = beamride.Results(db)
    mine = res.metrics("quickstart").drop(columns=["run_id"])
    theirs = beamride.Results(cli_db).metrics("quickstart").drop(columns=["run_id"])
    pandas.testing.assert_frame_equal(mine, theirs)
    assert list(mine["mass_kg"]) == [0.0325, 1.0, 10.0]
    studies = res.studies()
    assert list(studies["name"]) == ["quickstart"] and studies["complete"][0] == 3
    runs = res.runs("quickstart")
    assert list(runs["status"]) == ["complete"] * 3
    assert set(res.metrics("quickstart", summary=True).columns) >= {"variant", "metric", "n", "mean"}


def test_a_study_as_a_dict_runs_like_its_file(tmp_path):
    study = json.loads(QUICKSTART.read_text())
    s = beamride.run(study, db=tmp_path / "d.db", jobs=1)
    assert s.complete == 3
    assert beamride.Results(tmp_path / "d.db").metrics("quickstart")["status"].tolist() == ["complete"] * 3


def test_results_are_read_only(tmp_path):
    db = tmp_path / "r.db"
    beamride.run(str(QUICKSTART), db=db, jobs=1)
    res = beamride.Results(db)
    with pytest.raises(beamride.QueryRefused):
        res.query("DELETE FROM runs")
    assert len(res.query("SELECT * FROM runs WHERE status = ?1", ["complete"])) == 3
    with pytest.raises(beamride.InputError) as e:
        beamride.Results(tmp_path / "missing.db")
    assert e.value.path == "db"
    assert not (tmp_path / "missing.db").exists()  # nothing written
    with pytest.raises(beamride.InputError) as e:
        res.series(12345)
    assert e.value.path == "run_id"
    with pytest.raises(ValueError, match="quickstart"):  # names the studies it has
        res.runs("no-such-study")


def test_a_bad_study_writes_nothing(tmp_path):
    study = json.loads(QUICKSTART.read_text())
    with pytest.raises(beamride.InputError):
        beamride.run({**study, "vehicle": "no-such-vehicle"}, db=tmp_path / "x.db")
    assert not (tmp_path / "x.db").exists()


def pulse_study(name):
    # a pulse that takes seconds (16 cells per radius to 400 t*), so Ctrl-C finds it running
    return {"name": name, "kind": "single_pulse", **{k: v for k, v in TINY_PULSE.items() if k != "threads"},
            "resolution": 16, "max_tstar": 400, "end_quiet_tstar": 300, "seeds": [1]}


@contextlib.contextmanager
def interrupt_after(seconds):
    t = threading.Timer(seconds, _thread.interrupt_main)  # as Ctrl-C: SIGINT's handler on the main thread
    t.start()
    try:
        yield
    finally:
        t.cancel()


def test_ctrl_c_stops_the_run_records_it_interrupted_and_the_next_run_resumes_it(tmp_path):
    db = tmp_path / "i.db"
    study = pulse_study("interrupted-pulse")
    start = time.monotonic()
    with interrupt_after(0.5), pytest.raises(KeyboardInterrupt):
        beamride.run(study, db=db, jobs=1, cores=1)
    assert time.monotonic() - start < 20
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT status, attempts FROM runs").fetchall() == [("interrupted", 1)]
    # the next run takes it up again (not skipped): its second attempt
    with interrupt_after(0.5), pytest.raises(KeyboardInterrupt):
        beamride.run(study, db=db, jobs=1, cores=1)
    with sqlite3.connect(db) as c:
        assert c.execute("SELECT status, attempts FROM runs").fetchall() == [("interrupted", 2)]


def test_ctrl_c_stops_a_pulse(tiny_pulse):
    case = {**tiny_pulse, "resolution": 16, "max_tstar": 400, "end_quiet_tstar": 300}
    start = time.monotonic()
    with interrupt_after(0.5), pytest.raises(KeyboardInterrupt):
        beamride.pulse(case)
    assert time.monotonic() - start < 20


def test_evaluations_series_and_trajectory_of_a_run(tmp_path):
    db = tmp_path / "e.db"
    design = {"name": "tiny-design", "kind": "pulse_design", "pulse": {**TINY_PULSE, "threads": 1},
              "design": [{"name": "shroud_length_m", "lower": 0.012, "upper": 0.040}],
              "objective": {"quantity": "dU_x_mps", "goal": "maximize"}, "history_samples": 5,
              "optimizer": {"kind": "nlopt", "algorithm": "LN_BOBYQA", "max_evals": 2}, "seeds": [1]}
    flight = {"name": "tiny-flight", "kind": "flight", "vehicle": "type200",
              "map": "studies/vehicles/type200-ray.map.json", "initial_offset_m": [0.0, 0.03, 0.0],
              "stop": {"duration_s": 0.5}, "controller": {"kind": "fixed"}, "seeds": [1]}
    assert beamride.run(design, db=db, jobs=1).complete == 1
    assert beamride.run(flight, db=db, jobs=1).complete == 1
    res = beamride.Results(db)
    with sqlite3.connect(db) as c:
        design_run = c.execute("SELECT r.id FROM runs r JOIN studies s ON s.id = r.study_id "
                               "WHERE s.name = 'tiny-design'").fetchone()[0]
        flight_run = c.execute("SELECT r.id FROM runs r JOIN studies s ON s.id = r.study_id "
                               "WHERE s.name = 'tiny-flight'").fetchone()[0]
        evaluations = c.execute("SELECT seq, f FROM evaluations WHERE run_id = ? ORDER BY seq",
                                (design_run,)).fetchall()
        x = c.execute("SELECT value FROM evaluation_x WHERE run_id = ? ORDER BY seq", (design_run,)).fetchall()
        pulses = c.execute("SELECT count(*) FROM trajectory WHERE run_id = ?", (flight_run,)).fetchone()[0]
    e = res.evaluations(design_run)
    assert list(e["seq"]) == [s for s, _ in evaluations] and len(e) >= 2
    assert list(e["f"]) == [f for _, f in evaluations]
    assert list(e["x_0"]) == [v for (v,) in x]  # one design variable: one x column
    assert "cache_hit" in e.columns and set(e["cache_hit"]) <= {0.0, 1.0}
    series = res.series(design_run)
    assert any(name.startswith("reference.") for name in series)
    assert all(len(frame) == 5 for frame in series.values())  # history_samples
    t = res.trajectory(flight_run)
    assert len(t) == pulses > 0 and {"pulse", "t_s", "x_m", "vx_mps"} <= set(t.columns)
    assert list(t["pulse"]) == sorted(t["pulse"])


RUN_QUICKSTART = ("import beamride, sys; beamride.run(sys.argv[1], db=sys.argv[2], jobs=1)")


def test_run_shows_the_command_progress_bar_on_a_terminal_and_nothing_on_a_pipe(tmp_path):
    primary, secondary = os.openpty()
    try:
        subprocess.run([sys.executable, "-c", RUN_QUICKSTART, QUICKSTART, tmp_path / "tty.db"], check=True,
                       stderr=secondary, env=os.environ)
        os.close(secondary)
        secondary = None
        shown = b""
        while True:
            try:
                chunk = os.read(primary, 4096)
            except OSError:  # the terminal's other end is closed: all read
                break
            if not chunk:
                break
            shown += chunk
    finally:
        if secondary is not None:
            os.close(secondary)
        os.close(primary)
    assert b"\x1b[K[" in shown and b"3/3" in shown  # the bar, redrawn in place, ending at 3 of 3
    piped = subprocess.run([sys.executable, "-c", RUN_QUICKSTART, QUICKSTART, tmp_path / "pipe.db"], check=True,
                           capture_output=True, env=os.environ)
    assert piped.stderr == b""


def test_another_definition_under_a_recorded_name_is_refused_unless_fresh(tmp_path):
    db = tmp_path / "c.db"
    study = json.loads(QUICKSTART.read_text())
    beamride.run(study, db=db, jobs=1)
    changed = {**study, "matrix": {"mass_kg": [2.0]}}
    with pytest.raises(beamride.InputError) as e:
        beamride.run(changed, db=db, jobs=1)
    assert e.value.path == "/name"
    assert len(beamride.Results(db).runs("quickstart")) == 3  # nothing written
    s = beamride.run(changed, db=db, jobs=1, fresh=True)
    assert (s.total, s.complete) == (1, 1)
    assert list(beamride.Results(db).metrics("quickstart")["mass_kg"]) == [2.0]
