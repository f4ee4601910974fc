#!/usr/bin/env bash
# Installs what beamride needs on Debian 12: the system packages (apt-get, only those missing)
# and the report's JavaScript (npm ci from package-lock.json). Idempotent; quiet when all is present.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev nlohmann-json3-dev libsqlite3-dev sqlite3 libnlopt-dev libnlopt-cxx-dev coinor-libipopt-dev libdlib-dev
  libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev libssl-dev
  libopenmpi-dev openmpi-bin libp4est-dev
  clang libclang-rt-dev clang-format
  libexpat1-dev
  pybind11-dev python3-dev python3-numpy python3-pandas python3-pytest python3-optuna
  nodejs npm chromium librsvg2-bin
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# nodejs/npm may come from elsewhere than Debian (e.g. NodeSource): a working npm is enough.
if command -v node >/dev/null && command -v npm >/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do [[ "$p" == nodejs || "$p" == npm ]] || filtered+=("$p"); done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The report's JavaScript, reinstalled only when the lock file changed.
stamp=node_modules/.beamride-lock.sha256
want=$(sha256sum package-lock.json | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: npm ci"
  npm ci --no-audit --no-fund --loglevel=error >/dev/null
  echo "$want" > "$stamp"
fi
