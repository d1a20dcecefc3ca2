#!/usr/bin/env bash
# clang-tidy with the project's checks (.clang-tidy) over the given C++ files, or over every
# source file of the project; needs the build's compile_commands.json (scripts/build.sh makes
# it). Exits 1 when clang-tidy reports anything. A whole run takes a long while on two cores
# (PCL's and CGAL's headers are parsed for each file): give the files a change touched.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -f build/compile_commands.json ]] || { echo "tidy: build/compile_commands.json is missing (run scripts/build.sh)" >&2; exit 2; }
if (($#)); then files=("$@"); else mapfile -t files < <(git ls-files '*.cpp'); fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
printf '%s\n' "${files[@]}" | xargs -P "${JOBS:-2}" -n 1 clang-tidy -p build --quiet --extra-arg=-Wno-unknown-warning-option --extra-arg=-Wno-error >"$out" 2>/dev/null || true
if grep -q "warning:\|error:" "$out"; then
  grep -A3 "warning:\|error:" "$out"
  echo "tidy: $(grep -c 'warning:\|error:' "$out") reports" >&2
  exit 1
fi
echo "tidy: ${#files[@]} files clean"
