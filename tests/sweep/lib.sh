# Shared by the sweep tests (tests/sweep/*.sh): SRC, BUILD, a scratch folder, the checks.
set -euo pipefail
SRC=$(cd "${1:?source dir}" && pwd)
BUILD=$(cd "${2:?build dir}" && pwd)
HERE=$SRC/tests/sweep
PY=/usr/bin/python3
export HFDEM_BIN=$BUILD/bin
export USER=${USER:-$(id -un)}

say() { echo "== $*"; }
die() { echo "FAIL $*"; exit 1; }

# mtimes of every row's outputs, to tell a rerun that recomputed nothing
stamps() { (cd "$1" && find rows -name model.h5 -o -name results.h5 -o -name row.json | sort | xargs stat -c '%n %Y.%y') ; }

# a table of the six rows plus one that fails in hfdem-mesh (a negative permeability)
with_failing_row() {
  cp "$HERE/params.csv" "$1"
  echo "-1e-12,1e-4" >> "$1"
}

# the bad-table errors, before any run: exit 2 and a line naming the file and line
check_bad_tables() {
  local t=$1/bad.csv msg
  printf 'rock.permeability,fracture[0].aperture\n1e-13,1e-4\n1e-12\n' > "$t"
  if msg=$($PY "$SRC/studies/sweep.py" prepare --params "$t" --scene "$HERE/scene.toml" --out "$1/bad" 2>&1); then
    die "a row with a missing field was accepted"
  fi
  [[ $msg == *"bad.csv:3: 1 fields, the header (line 1) has 2"* ]] || die "bad row message: $msg"
  printf 'id,rock.permeability\na,1e-13\na,1e-12\n' > "$t"
  msg=$($PY "$SRC/studies/sweep.py" prepare --params "$t" --scene "$HERE/scene.toml" --out "$1/bad" 2>&1) && die "a duplicate id was accepted"
  [[ $msg == *"bad.csv:3: id 'a' already used on line 2"* ]] || die "duplicate id message: $msg"
  echo "PASS bad tables: $msg"
}
