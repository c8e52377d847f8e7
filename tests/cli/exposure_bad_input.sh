#!/bin/sh
# fbs exposure: bad input gives a clear message and exit code 2.
set -eu
T="$FBS_TMP/exposure_bad_input"
rm -rf "$T"
mkdir -p "$T"
expect2() { # expect2 PATTERN ARGS...
    pat="$1"; shift
    set +e
    "$FBS" exposure "$@" > "$T/out" 2> "$T/err"
    rc=$?
    set -e
    if [ "$rc" -ne 2 ]; then echo "expected exit 2, got $rc: $*"; cat "$T/err"; exit 1; fi
    if ! grep -q -- "$pat" "$T/err"; then echo "expected '$pat' in:"; cat "$T/err"; exit 1; fi
    if [ -s "$T/out" ]; then echo "unexpected output on failure:"; cat "$T/out"; exit 1; fi
}
"$FBS_PYTHON" "$FBS_SOURCE_DIR/tests/cli/exposure_reference.py" write "$T"
"$FBS_PYTHON" - "$T" <<'PY'
import sys, h5py, numpy as np
T = sys.argv[1]
# the same machine with force columns only, and one with an extra contact lacking metadata
for name, kinds, inputs in (("forces", ["force", "force"], ["rear_wheel:z", "front_wheel:z"]),
                            ("implement", ["displacement", "displacement"], ["rear_wheel:z", "implement:z"])):
    with h5py.File(f"{T}/store.h5", "r") as src, h5py.File(f"{T}/{name}.h5", "w") as h:
        for k, v in src.attrs.items():
            h.attrs[k] = v
        src.copy("substructures", h)
        g = h["substructures/machine"]
        del g["input_kinds"], g["inputs"]
        g.create_dataset("input_kinds", data=kinds, dtype=h5py.string_dtype())
        g.create_dataset("inputs", data=inputs, dtype=h5py.string_dtype())
open(f"{T}/short.csv", "w").write("distance,left,right\n0,0,0\n1,0.01,0\n2,0,0\n")
open(f"{T}/back.csv", "w").write("distance,left,right\n0,0,0\n1,0.01,0\n0.5,0,0\n9,0,0\n")
open(f"{T}/nan.csv", "w").write("distance,left,right\n0,0,0\n1,NaN,0\n9,0,0\n")
PY
S="$T/store.h5"
expect2 "span" --system "$S" --track "$T/short.csv" --speeds 5
expect2 "line 4, column 1" --system "$S" --track "$T/back.csv" --speeds 5
expect2 "line 3, column 2" --system "$S" --track "$T/nan.csv" --speeds 5
expect2 "speed > 0" --system "$S" --track rough --speeds 5,0
expect2 "less than the 1 s running r.m.s. window" --system "$S" --track rough --speeds 5,1000000
# bytes of a Latin-1 file quoted in the message are escaped, valid UTF-8 kept
printf 'distance,elevation\n0,0\n1,\303\251t\351\n9,0\n' > "$T/latin1.csv"
expect2 "t\\\\xE9' is not a finite number" --system "$S" --track "$T/latin1.csv" --speeds 5
grep -q "$(printf '\303\251t')" "$T/err" || { echo "valid UTF-8 lost from the message:"; cat "$T/err"; exit 1; }
if LC_ALL=C grep -q "$(printf '\351')" "$T/err"; then echo "raw non-UTF-8 byte in the message:"; cat "$T/err"; exit 1; fi
expect2 "speed > 0" --system "$S" --track rough --speeds -4
expect2 "ground-contact" --system "$T/forces.h5" --track rough --speeds 5
expect2 "ground.implement:z.x" --system "$T/implement.h5" --track rough --speeds 5
expect2 "no output cabin:z" --system "$S" --track rough --speeds 5 --output cabin:z
expect2 "cannot open track" --system "$S" --track bumpy --speeds 5
expect2 "required" --system "$S" --speeds 5
expect2 "1 <= I <= N" --system "$S" --track rough --speeds 5 --job 3/2
expect2 "not an HDF5\|No such file\|cannot" --system "$T/none.h5" --track rough --speeds 5
