# `cmake --install build --component python --prefix VENV` puts the package into a virtual environment,
# which imports it without PYTHONPATH (docs/python.md#installing).
import os
import subprocess
import sys

from conftest import BUILD_DIR, SOURCE_DIR


def test_the_install_rule_puts_the_package_into_a_venv(tmp_path):
    venv = tmp_path / "venv"
    # numpy and pandas come from the system's site-packages; nothing is downloaded
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages", venv], check=True)
    cmake = os.environ.get("CMAKE_COMMAND", "cmake")
    subprocess.run([cmake, "--install", BUILD_DIR, "--component", "python", "--prefix", venv], check=True,
                   capture_output=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run(
        [venv / "bin" / "python", "-c",
         "import beamride, sys; print(beamride.__file__); print(beamride.validate(sys.argv[1])['runs'])",
         SOURCE_DIR / "studies" / "examples" / "quickstart.json"],
        check=True, capture_output=True, text=True, env=env, cwd=tmp_path).stdout.split()
    assert out[0].startswith(str(venv)), out[0]
    assert out[1] == "3"
