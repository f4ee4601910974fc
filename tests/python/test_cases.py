# beamride.pulse, .optics, .scaling return what the matching commands write, computed by the same
# functions; bad input raises InputError naming the JSON path, as the command's exit status 2.
import csv
import json
import math
import subprocess
import threading
import time

import numpy
import pytest

import beamride
from conftest import BINARY, TINY_PULSE


def test_pulse_returns_the_summary_and_history_the_command_writes(tmp_path, tiny_pulse):
    case = tmp_path / "case.json"
    case.write_text(json.dumps(tiny_pulse))
    subprocess.run([BINARY, "pulse", case, "--out", tmp_path / "out"], check=True, capture_output=True)
    written = json.loads((tmp_path / "out" / "summary.json").read_text())
    r = beamride.pulse(tiny_pulse)
    # the flow solver gives the same result for any run (one thread): every number is the command's,
    # except the wall-clock ones
    clock = {"wall_s", "flow_wall_s", "setup_wall_s", "source_wall_s", "cell_updates_per_s", "steady_wall_s"}
    assert set(r.summary) == set(written)
    for k, v in written.items():
        if k not in clock:
            assert r.summary[k] == v, k
    with open(tmp_path / "out" / "history.csv") as f:
        rows = list(csv.DictReader(f))
    assert set(r.history) == set(rows[0])
    assert all(isinstance(a, numpy.ndarray) and len(a) == len(rows) for a in r.history.values())
    for name in ("t_s", "Fx_N", "Ux_mps", "Jx_mirror_Ns"):
        numpy.testing.assert_allclose(r.history[name], [float(row[name]) for row in rows], rtol=1e-8, atol=0)
    # a case file gives the same pulse as its dict
    assert beamride.pulse(str(case)).summary["dU_mps"] == r.summary["dU_mps"]
    assert r.wall_impulse is None


def test_pulse_returns_the_impulse_along_the_wall_the_command_writes(tmp_path, tiny_pulse):
    binned = {**tiny_pulse, "wall_bins": 3}
    case = tmp_path / "case.json"
    case.write_text(json.dumps(binned))
    subprocess.run([BINARY, "pulse", case, "--out", tmp_path / "out"], check=True, capture_output=True)
    with open(tmp_path / "out" / "wall_impulse.csv") as f:
        rows = list(csv.DictReader(f))
    w = beamride.pulse(binned).wall_impulse
    assert set(w) == set(rows[0])
    assert w["part"] == [row["part"] for row in rows]
    numpy.testing.assert_allclose(w["impulse_x_Ns"], [float(row["impulse_x_Ns"]) for row in rows], rtol=1e-8)
    # each part's bins sum to its impulse
    parts = beamride.pulse(binned).summary["impulse_by_part"]
    for name, j in parts.items():
        total = sum(x for p, x in zip(w["part"], w["impulse_x_Ns"]) if p == name)
        assert total == pytest.approx(j[0], rel=1e-9, abs=1e-15), name


@pytest.mark.parametrize("change, path", [
    ({"resolution": "fine-ish"}, "/resolution"),
    ({"mode": "2d"}, "/mode"),
    ({"max_tstar": float("nan")}, "/max_tstar"),
    ({"speling": 1}, "/speling"),
])
def test_bad_pulse_case_names_the_field(tiny_pulse, change, path):
    with pytest.raises(beamride.InputError) as e:
        beamride.pulse({**tiny_pulse, **change})
    assert e.value.path == path, e.value.issues
    assert path in str(e.value)
    assert isinstance(e.value, ValueError)


def test_a_case_that_is_neither_dict_nor_path_is_refused():
    with pytest.raises(beamride.InputError, match="a dict or the path of a case file"):
        beamride.pulse(42)


def test_pulse_releases_the_gil(tiny_pulse):
    # a Python thread keeps running while the pulse computes (about a second): holding the GIL, the
    # pulse would leave it no tick between its start and its end
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    try:
        beamride.pulse({**tiny_pulse, "resolution": 12, "max_tstar": 60, "end_quiet_tstar": 50})
    finally:
        end = time.monotonic()
        done.set()
        t.join()
    during = [start] + [x for x in ticks if start < x < end] + [end]
    longest_gap = max(b - a for a, b in zip(during, during[1:]))
    assert end - start > 0.3  # long enough to tell
    assert longest_gap < 0.5 * (end - start), f"{len(during) - 2} ticks in {end - start:.2f} s"


def test_optics_is_the_command_json(tmp_path):
    case = {"vehicle": "type200", "offset_y_m": 0.03, "tilt_deg": 2}
    path = tmp_path / "optics.json"
    path.write_text(json.dumps(case))
    out = subprocess.run([BINARY, "optics", path, "--format", "json"], check=True, capture_output=True,
                         text=True).stdout
    written = json.loads(out)
    got = beamride.optics(case)
    written.pop("trace_wall_s")
    got.pop("trace_wall_s")
    assert got == written
    assert 0 < got["captured_fraction"] <= 1


def test_scaling_is_the_command_table(tmp_path):
    out = subprocess.run([BINARY, "scaling", "--mass", "0.0325", "--mass", "10", "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    written = json.loads(out)
    df = beamride.scaling([0.0325, 10])
    assert set(df.columns) == set(written[0])
    for i, row in enumerate(written):
        for k, v in row.items():
            assert math.isclose(df[k][i], v, rel_tol=1e-12), k
    assert df["mass_ratio"][0] == pytest.approx(1.0)  # 32.5 g is the reference vehicle
    with pytest.raises(beamride.InputError) as e:
        beamride.scaling([-1])
    assert e.value.path == "masses"


def test_aero_returns_the_points_tables_and_histories_the_command_writes(tmp_path):
    # two points at 4 cells per radius, a short time-accurate run each
    case = {"vehicle": "type200", "mach": 0.3, "alpha_deg": [0, 6], "resolution": 4,
            "domain": {"lateral": 2, "upstream": 2, "downstream": 4}, "duration_lengths": 3,
            "average_lengths": 1, "threads": 1}
    path = tmp_path / "aero.json"
    path.write_text(json.dumps(case))
    subprocess.run([BINARY, "aero", path, "--out", tmp_path / "out"], check=True, capture_output=True)
    points = json.loads((tmp_path / "out" / "points.json").read_text())
    tables = json.loads((tmp_path / "out" / "tables.json").read_text())
    r = beamride.aero(case)
    clock = {"wall_s", "cell_updates_per_s"}
    assert len(r.points) == len(points) == 2
    for mine, theirs in zip(r.points, points):
        assert {k: v for k, v in mine.items() if k not in clock} == {k: v for k, v in theirs.items() if k not in clock}
    assert r.tables["drag_coefficient"] == tables["drag_coefficient"]
    assert r.tables["aerodynamics"] == tables["aerodynamics"]
    for n, h in enumerate(r.histories):
        with open(tmp_path / "out" / f"history-{n}.csv") as f:
            rows = list(csv.DictReader(f))
        assert len(h["CD"]) == len(rows) > 0
        numpy.testing.assert_allclose(h["CD"], [float(x["CD"]) for x in rows], rtol=1e-5)


def test_scaling_takes_the_commands_air(tmp_path):
    # the same air as `beamride scaling --altitude-m` / `--ambient-density`: t* = r^(5/2) (rho/E)^(1/2)
    # (Eq. 25) and u_lim ~ rho^(-1/2) at fixed E and S (Eq. 34), so the columns follow the density
    for flags, kwargs in [(["--altitude-m", "2000"], {"altitude_m": 2000}),
                          (["--ambient-density", "1.0"], {"ambient_density": 1.0})]:
        out = subprocess.run([BINARY, "scaling", "--mass", "0.0325", "--mass", "1", "--format", "json"] + flags,
                             check=True, capture_output=True, text=True).stdout
        written = json.loads(out)
        df = beamride.scaling([0.0325, 1], **kwargs)
        for i, row in enumerate(written):
            for k, v in row.items():
                assert math.isclose(df[k][i], v, rel_tol=1e-12), (flags, k)
    sea, high = beamride.scaling([0.0325]), beamride.scaling([0.0325], altitude_m=2000)
    # USSA-76 density ratio at 2 km: 1.0066 / 1.2250 kg/m^3
    ratio = 1.00649 / 1.22500
    assert high["tstar_s"][0] / sea["tstar_s"][0] == pytest.approx(ratio ** 0.5, rel=1e-4)
    assert high["limit_velocity_mps"][0] / sea["limit_velocity_mps"][0] == pytest.approx(ratio ** -0.5, rel=1e-4)


@pytest.mark.parametrize("kwargs, path", [
    ({"masses": [1.0], "altitude_m": 90000}, "altitude_m"),
    ({"masses": [1.0], "ambient_density": float("nan")}, "ambient_density"),
    ({"masses": [1.0], "ambient_density": -1.0}, "ambient_density"),
    ({"masses": [1.0], "energy_exponent": float("nan")}, "energy_exponent"),
    ({"masses": [1e300], "length_exponent": 5}, "masses"),  # the scaled radius overflows a double
    ({"masses": [1.0], "vehicle": "no-such-vehicle"}, "vehicle"),
])
def test_bad_scaling_input_names_the_argument(kwargs, path):
    with pytest.raises(beamride.InputError) as e:
        beamride.scaling(**kwargs)
    assert e.value.path == path, e.value.issues
