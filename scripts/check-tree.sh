#!/usr/bin/env bash
# The tree's own rules, checked in seconds before anything is built (the first stage of scripts/test.sh):
#  1. every C++ source is formatted as .clang-format says (clang-format --dry-run --Werror);
#  2. no file cites anything outside the repository but the paper and published references: no design
#     card or the physics notes, no paths into the shared folder, no tracker issue numbers (docs/architecture.md,
#     "What the repository cites").
# Usage: scripts/check-tree.sh [TREE]   (default: this repository; a TREE that is not a git checkout is
# searched with find). Prints every problem and exits 1 when there is one.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
root=$(cd "${1:-$here}" && pwd)
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel)" = "$(pwd -P)" ]; then
  mapfile -t files < <(git ls-files)
else
  mapfile -t files < <(find . -type f -not -path './node_modules/*' -not -path './build*' | sed 's|^\./||')
fi
problems=0

cxx=()
for f in "${files[@]}"; do
  case "$f" in *.cpp | *.hpp | *.h | *.cc) [ -f "$f" ] && cxx+=("$f") ;; esac
done
if [ ${#cxx[@]} -gt 0 ]; then
  if ! out=$(clang-format --dry-run --Werror "${cxx[@]}" 2>&1); then
    printf '%s\n' "$out" | grep -E '(warning|error):' | cut -d: -f1 | sort -u | sed 's/$/: not formatted (clang-format -i)/'
    problems=1
  fi
fi

# The patterns are built from pieces so that this file does not match itself.
design="DESIGN"'[ .]*(§|md|\\u00a7)'
notes="physics""-notes"
shared="(\\.\\./)?shared""/(DESIGN|STYLE|reference)"
issue="[Ii]ssue""s? #?[0-9]+"
text=()
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  text+=("$f")
done
if [ ${#text[@]} -gt 0 ]; then
  if hits=$(grep -nIE "$design|$notes|$shared|$issue" "${text[@]}" 2>/dev/null); then
    printf '%s\n' "$hits" | cut -c1-160 | sed 's/$/  <- cites outside the repository/'
    problems=1
  fi
fi
if [ $problems -ne 0 ]; then
  echo "check-tree: the tree breaks its rules (above)"
  exit 1
fi
echo "check-tree: ${#cxx[@]} C++ files formatted, ${#text[@]} files cite only the repository and published references"
