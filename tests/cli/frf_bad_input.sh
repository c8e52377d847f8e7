#!/bin/sh
# fbs frf on bad input: each case exits with 2, names the file and the
# problem, and leaves no output file (an existing store stays untouched).
set -u
d="$FBS_TMP/frf_bad_input"
rm -rf "$d"
mkdir -p "$d"
cd "$d" || exit 1

"$FBS_PYTHON" - <<'EOF'
import numpy as np
from scipy.io import wavfile
fs = 1024
n = 6 * fs
t = np.arange(n) / fs
f = np.where((t >= 0.5) & (t < 0.503), 100 * np.sin(np.pi * (t - 0.5) / 0.003), 0.0)
x = np.convolve(f, np.exp(-5 * t[:2048]) * np.sin(2 * np.pi * 30 * t[:2048]))[:n] * 1e-3
v = np.stack([f * 2.25e-3, x * 1e-2], axis=1).astype(np.float32)
wavfile.write("good.wav", fs, v)
wavfile.write("rate2.wav", 2 * fs, v)
nan = v.copy(); nan[3000, 1] = np.nan
wavfile.write("nan.wav", fs, nan)
wavfile.write("three.wav", fs, np.concatenate([v, v[:, :1]], axis=1))
wavfile.write("quiet.wav", fs, (v * 1e-3).astype(np.float32))
wavfile.write("empty.wav", fs, v[:0])
wavfile.write("reversed.wav", fs, (v * np.array([-1.0, 1.0])).astype(np.float32))
raw = open("good.wav", "rb").read()
open("truncated.wav", "wb").write(raw[: len(raw) - 5000])
open("notaudio.wav", "w").write("hello\n")
hdr = "channel,name,role,dof,sensitivity,unit,full_scale_v\n"
open("ok.csv", "w").write(hdr + "1,hammer,force,p:z,2.25,N,\n2,acc,response,p:z,10,m/s^2,\n")
open("fs.csv", "w").write(hdr + "1,hammer,force,p:z,2.25,N,1\n2,acc,response,p:z,10,m/s^2,1\n")
open("unit.csv", "w").write(hdr + "1,hammer,force,p:z,2.25,N,\n2,acc,response,p:z,10,furlong,\n")
open("zero.csv", "w").write(hdr + "1,hammer,force,p:z,0,N,\n2,acc,response,p:z,10,m/s^2,\n")
EOF

fail=0
expect() { # expect NAME WANT_TEXT ARGS...
    name=$1; want=$2; shift 2
    rm -f out.h5
    "$FBS" frf "$@" -o out.h5 --name s > out.txt 2> err.txt
    rc=$?
    if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, expected 2"; cat err.txt; fail=1; return; fi
    if ! grep -q -- "$want" err.txt; then echo "FAIL $name: message lacks '$want':"; cat err.txt; fail=1; fi
    if [ -e out.h5 ]; then echo "FAIL $name: out.h5 was written"; fail=1; fi
    if ls out.h5.* >/dev/null 2>&1; then echo "FAIL $name: temporary file left"; fail=1; fi
    echo "ok   $name: $(head -n 1 err.txt)"
}
I="--impact --record-length 2"
expect unreadable "notaudio.wav: not a readable recording" --channels ok.csv $I notaudio.wav
expect truncated "truncated.wav: truncated" --channels ok.csv $I truncated.wav
expect missing "nosuch.wav: No such file" --channels ok.csv $I nosuch.wav
expect channel_count "three.wav has 3 channels but the channel table ok.csv describes 2" --channels ok.csv $I three.wav
expect unknown_unit "unit.csv:3: column 6 (unit): unknown unit 'furlong'" --channels unit.csv $I good.wav
expect zero_sensitivity "zero.csv:2: column 5 (sensitivity)" --channels zero.csv $I good.wav
expect never_triggers "quiet.wav: the force channel 1 (hammer, p:z) never triggers" --channels fs.csv $I quiet.wav
expect nan_sample "nan.wav: sample 3000 .* is NaN" --channels ok.csv $I nan.wav
expect nan_sample_random "nan.wav: sample 3000" --channels ok.csv --random --nperseg 512 nan.wav
expect rate_differs "rate2.wav: sample rate 2048 Hz differs from 1024 Hz" --channels ok.csv $I good.wav rate2.wav
expect rate_differs_random "sample rate 2048 Hz differs" --channels ok.csv --random --nperseg 512 good.wav rate2.wav
expect no_mode "give --impact or --random" --channels ok.csv good.wav
expect bad_window "unknown window 'hamming'" --channels ok.csv --random --window hamming good.wav
expect bad_estimator "unknown estimator 'H3'" --channels ok.csv $I --estimator H3 good.wav
expect too_short "too short" --channels ok.csv --random --nperseg 100000 good.wav
expect no_line "no frequency line in 1e+308" --channels ok.csv --random --nperseg 512 --fmin 1e308 good.wav
expect threads "--threads must be a whole number 1 .. 256, not '100000'" --channels ok.csv --random --threads 100000 good.wav
expect empty_recording "empty.wav: the recording holds no samples" --channels ok.csv $I empty.wav
expect reversed_hammer "the pulses go the other way (down to -.*use --slope falling or sign its DoF in the channel table (p:-z)" --channels ok.csv $I reversed.wav

# an existing store is left as it was when a run fails
"$FBS" frf --channels ok.csv $I good.wav -o keep.h5 --name first > /dev/null || { echo "FAIL: good run"; fail=1; }
before=$(cksum < keep.h5)
"$FBS" frf --channels ok.csv $I nan.wav -o keep.h5 --name second > /dev/null 2>&1
[ $? -eq 2 ] || { echo "FAIL: nan run into existing store did not exit 2"; fail=1; }
[ "$(cksum < keep.h5)" = "$before" ] || { echo "FAIL: existing store changed"; fail=1; }
exit $fail
