#!/usr/bin/env bash
# Mutation testing: apply each mutation of tests/mutations/mutations.txt to a scratch copy of
# the sources, rebuild, run the CTest tests it names, and expect a failure ("killed").
# A mutation the tests survive is a gap in the tests: the script exits 1 and names it.
#   tests/mutations/run.sh [LIST]     (default tests/mutations/mutations.txt)
# Each mutation builds in its own copy (build-mutants/, Release, the tests only), so the
# work tree is never changed. About a minute per mutation on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
list="${1:-$root/tests/mutations/mutations.txt}"
scratch="$root/build-mutants"
mkdir -p "$scratch"
rm -rf "$scratch/src" && mkdir -p "$scratch/src"
(cd "$root" && git ls-files -z | xargs -0 tar cf -) | tar xf - -C "$scratch/src"  # the tracked files only
launcher=()  # ccache, when present, makes the first build of the copy mostly hits
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$scratch/src" -B "$scratch/build" -DCMAKE_BUILD_TYPE=Release -DVTOLVERIFY_TESTS=ON -DVTOLVERIFY_BENCH=OFF \
  "${launcher[@]}" >/dev/null
cmake --build "$scratch/build" -j "$(nproc)" >/dev/null
trim() { local v="$1"; v="${v#"${v%%[![:space:]]*}"}"; printf '%s' "${v%"${v##*[![:space:]]}"}"; }
killed=0 survived=()
while IFS= read -r line; do
  [[ -z "$line" || "$line" == \#* ]] && continue
  rest="$line"
  file="${rest%% @@ *}"; rest="${rest#* @@ }"
  text="${rest%% @@ *}"; rest="${rest#* @@ }"
  repl="${rest%% @@ *}"; rest="${rest#* @@ }"
  tests="${rest%% @@ *}"; why="${rest#* @@ }"
  file="$(trim "$file")"; tests="$(trim "$tests")"; why="$(trim "$why")"
  # Apply: TEXT must occur exactly once (\n in TEXT and REPLACEMENT is a newline).
  if ! python3 - "$scratch/src/$file" "$text" "$repl" <<'PY'
import sys
path, text, repl = sys.argv[1], sys.argv[2].replace("\\n", "\n"), sys.argv[3].replace("\\n", "\n")
s = open(path).read()
if s.count(text) != 1:
    sys.exit(f"{path}: the text occurs {s.count(text)} times: {text!r}")
open(path, "w").write(s.replace(text, repl))
PY
  then echo "BAD LIST ENTRY: $file: $why"; exit 2; fi
  if ! cmake --build "$scratch/build" -j "$(nproc)" >/dev/null 2>&1; then
    echo "killed (does not compile): $file: $why"; killed=$((killed + 1))
  elif ctest --test-dir "$scratch/build" -R "$tests" -j "$(nproc)" >/dev/null 2>&1; then
    echo "SURVIVED: $file: $why (tests $tests)"; survived+=("$file: $why")
  else
    echo "killed: $file: $why (tests $tests)"; killed=$((killed + 1))
  fi
  cp "$root/$file" "$scratch/src/$file"  # restore
done <"$list"
cmake --build "$scratch/build" -j "$(nproc)" >/dev/null
echo "mutations: $killed killed, ${#survived[@]} survived"
[ ${#survived[@]} -eq 0 ]
