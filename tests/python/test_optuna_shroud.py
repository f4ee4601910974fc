# studies/examples/python/optuna_shroud.py: Optuna's trials are coupled pulses computed once through the
# evaluation cache; a rerun computes nothing, and the table puts Optuna beside the compared study.
import json
import os
import re
import sqlite3
import subprocess
import sys

from conftest import SOURCE_DIR

SCRIPT = SOURCE_DIR / "studies" / "examples" / "python" / "optuna_shroud.py"


def run_script(tmp_path, compare):
    out = subprocess.run([sys.executable, SCRIPT, "--trials", "3", "--resolution", "4", "--db", tmp_path / "o.db",
                          "--compare", compare], check=True, capture_output=True, text=True, env=os.environ).stdout
    return out, int(re.search(r"pulses computed by this invocation: (\d+)", out).group(1))


def test_optuna_trials_go_through_the_cache_and_a_rerun_computes_nothing(tmp_path):
    # shroud-design.json's design space and objective, one optimizer of 3 evaluations, the tiniest pulse
    study = json.loads((SOURCE_DIR / "studies" / "examples" / "shroud-design.json").read_text())
    study["name"] = "tiny-shroud"
    study["pulse"] = {**study["pulse"], "max_tstar": 5, "end_quiet_tstar": 1}
    study["variants"] = [{"name": "bobyqa", "optimizer": {"kind": "nlopt", "algorithm": "LN_BOBYQA", "max_evals": 3}}]
    compare = tmp_path / "tiny-shroud.json"
    compare.write_text(json.dumps(study))

    out, computed = run_script(tmp_path, compare)
    with sqlite3.connect(tmp_path / "o.db") as c:
        entries = c.execute("SELECT count(*), max(computations) FROM evaluation_cache").fetchone()
        trials = c.execute("SELECT count(*) FROM studies WHERE name LIKE 'optuna-tiny-shroud-r4-%'").fetchone()[0]
        bobyqa = c.execute("SELECT m.value FROM metrics m JOIN runs r ON r.id = m.run_id JOIN studies s ON "
                           "s.id = r.study_id WHERE s.name = 'tiny-shroud-r4' AND m.name = 'computed_evaluations'"
                           ).fetchone()[0]
    assert trials == 3  # one pulse_design study per trial (their points differ)
    # every pulse computed once: the compared study's and one per trial
    assert entries == (computed, 1)
    assert computed == bobyqa + 3
    lines = out.splitlines()
    assert lines[0].split()[0] == "optimizer"
    assert [line.split()[0] for line in lines[1:3]] == ["bobyqa", "optuna-tpe"]

    again, computed_again = run_script(tmp_path, compare)
    assert computed_again == 0
    assert again.splitlines()[:3] == lines[:3]  # the same trials, read back
    with sqlite3.connect(tmp_path / "o.db") as c:
        assert c.execute("SELECT count(*), max(computations) FROM evaluation_cache").fetchone() == entries
