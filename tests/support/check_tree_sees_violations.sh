#!/usr/bin/env bash
# scripts/check-tree.sh on a tree made here that breaks each of its rules once: an unformatted C++
# file, a citation of the design card and one of a tracker issue. The files are written at test time
# (their text built from pieces) so that the repository itself holds no such file.
set -euo pipefail
check=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cp "$(dirname "$check")/../.clang-format" "$dir/"
printf 'int   f( int x ){return x+1;}\n' > "$dir/unformatted.cpp"
printf '// The solver of the design card (%s %s4.4).\nint g();\n' DESIGN '§' > "$dir/cites_design.hpp"
printf 'As %s 12 said, see the physics%snotes.\n' issue - > "$dir/cites_issue.md"
if out=$(bash "$check" "$dir" 2>&1); then
  echo "check-tree passed a tree that breaks its rules:"; echo "$out"; exit 1
fi
echo "$out"
for want in "unformatted.cpp: not formatted" "cites_design.hpp:1:" "cites_issue.md:1:" "breaks its rules"; do
  grep -qF "$want" <<<"$out" || { echo "missing from the output: $want"; exit 1; }
done
