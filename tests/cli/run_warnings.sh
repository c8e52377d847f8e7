#!/bin/sh
# fbs run surfaces data-quality warnings of its steps: records too short for
# the tractor's decay leak, and the report lists that under "Data quality
# warnings" (and the terminal summary repeats it); records long enough give
# no such section.
set -eu
T="$FBS_TMP/run_warnings"
rm -rf "$T"
mkdir -p "$T"
R="$FBS_SOURCE_DIR/datasets/demo/recordings/tractor"
for len in 2 10; do
    cat > "$T/p$len.yaml" <<EOP
project: Record length $len s
frequency: {fmin: 0.2, fmax: 20, df: 0.5}
substructures:
  tractor:
    measured:
      test: impact
      channels: [$R/hits_rear_wheel_z.csv, $R/hits_front_wheel_z.csv]
      recordings: [$R/hits_rear_wheel_z.wav, $R/hits_front_wheel_z.wav]
      options: {record-length: $len, pretrigger: 0.1, force-window: 0.2}
EOP
    "$FBS" run "$T/p$len.yaml" -o "$T/out$len" > "$T/run$len.txt"
done
cat "$T/run2.txt"
grep -q "warning (tractor): .* accepted hits keep more than 1 % .* the FRFs leak" "$T/run2.txt"
grep -q '<h2 id="warnings">Data quality warnings</h2>' "$T/out2/report.html"
grep -q "<li><b>tractor</b>: .* the FRFs leak" "$T/out2/report.html"
if grep -q "warning (" "$T/run10.txt" || grep -q 'id="warnings"' "$T/out10/report.html"; then
    echo "FAIL: 10 s records should give no warning"; cat "$T/run10.txt"; exit 1
fi
echo ok
