#!/bin/sh
# fbs frf --impact end to end: a roving-hammer test simulated in Python
# (scipy.signal.lfilter of a known 2-DoF discrete system, so freqz gives the
# exact FRF), one double hit and one clipped hit; the stored FRFs match the
# truth, the rejected hits carry the right reasons in the summary and the
# store, and JSON output parses.
set -eu
d="$FBS_TMP/frf_impact"
rm -rf "$d"
mkdir -p "$d"
cd "$d"

"$FBS_PYTHON" - <<'EOF'
import numpy as np
from scipy import signal
from scipy.io import wavfile

fs = 2048
# two modes (30 Hz, 3 %; 80 Hz, 2 %) as second-order sections, x = sum phi_i phi_j g y
modes = [(30.0, 0.03, 1e-3, (1.0, 0.8)), (80.0, 0.02, 0.7e-3, (0.6, -1.0))]
def respond(f, i, j):
    x = np.zeros_like(f)
    for fn, z, g, phi in modes:
        w = 2 * np.pi * fn
        p = np.exp((-z * w + 1j * w * np.sqrt(1 - z * z)) / fs)
        x += phi[i] * phi[j] * signal.lfilter([0, g], [1, -2 * p.real, abs(p) ** 2], f)
    return x
def truth(i, j, f):
    h = np.zeros(len(f), complex)
    for fn, z, g, phi in modes:
        w = 2 * np.pi * fn
        p = np.exp((-z * w + 1j * w * np.sqrt(1 - z * z)) / fs)
        _, hh = signal.freqz([0, g], [1, -2 * p.real, abs(p) ** 2], worN=f, fs=fs)
        h += phi[i] * phi[j] * hh
    return h
np.save("truth_freq.npy", np.arange(1, 801) * fs / (3 * fs))
f_axis = np.arange(1, 801) / 3.0
np.save("truth.npy", np.array([[truth(i, j, f_axis) for j in range(2)] for i in range(2)]))

def pulses(n, hits):
    f = np.zeros(n)
    t = np.arange(n) / fs
    for t0, a in hits:
        u = (t - t0) / 0.002
        f += np.where((u >= 0) & (u <= 1), a * np.sin(np.pi * u), 0.0)
    return f
n = 17 * fs
for j, hits in enumerate([[(0.5, 200), (4.5, 150), (8.5, 180), (8.525, 90), (12.5, 210)],
                          [(0.5, 170), (4.5, 2000), (8.5, 190), (12.5, 220)]]):
    f = pulses(n, hits)
    x = [respond(f, i, j) for i in range(2)]
    # volts: 2.25 mV/N hammer, 10 mV/(m/s^2) accelerometers; full scale 4 V on the
    # 24-bit converter (the 2000 N hit overloads the hammer channel)
    v = np.stack([f * 2.25e-3, x[0] * 10e-3, x[1] * 10e-3], axis=1) / 4.0
    q = np.clip(np.round(v * 2 ** 31), -2 ** 31, 2 ** 31 - 1).astype(np.int32)
    wavfile.write("hits_%s.wav" % "ab"[j], fs, q)
with open("channels.csv", "w") as fp:
    fp.write("channel,name,role,dof,sensitivity,unit,full_scale_v\n"
             "1,hammer,force,p1:z,2.25,N,4\n"
             "2,acc p1,response,p1:z,10,m/s^2,4\n"
             "3,acc p2,response,p2:z,10,m/s^2,4\n")
EOF

"$FBS" frf --channels channels.csv --impact --record-length 3 --trigger-level 0.01 --hysteresis 0.005 \
    --fmax 266.7 hits_a.wav hits_b.wav@p2:z -o out.h5 --name beam > summary.txt
cat summary.txt
grep -q "double hit" summary.txt
grep -q "overload on channel 1 (hammer)" summary.txt
grep -q "8 hits: 6 accepted, 1 double hit, 1 overload" summary.txt
grep -q "p1:z=3;p2:z=3" summary.txt
grep -q "coherence at resonances" summary.txt
# a hit left out by hand: one average less, listed as excluded; bad specs refused
"$FBS" frf --channels channels.csv --impact --record-length 3 --trigger-level 0.01 --hysteresis 0.005 \
    --fmax 266.7 --exclude-hit hits_a.wav:1 hits_a.wav hits_b.wav@p2:z -o out.h5 --name beam_ex > excluded.txt
grep -q "8 hits: 5 accepted, 1 double hit, 1 overload, 1 excluded" excluded.txt
grep -q "p1:z=2;p2:z=3" excluded.txt
if "$FBS" frf --channels channels.csv --impact --exclude-hit hits_a.wav:9 hits_a.wav -o out.h5 --name x \
    > /dev/null 2> ex.err; then echo "a missing hit must fail"; exit 1; fi
grep -q "exclude hit hits_a.wav:9: hits_a.wav has hits 1 .. 4" ex.err
if "$FBS" frf --channels channels.csv --impact --exclude-hit hits_a.wav hits_a.wav -o out.h5 --name x \
    > /dev/null 2> ex.err; then echo "a spec without a number must fail"; exit 1; fi
grep -q "exclude-hit needs FILE:N" ex.err
# the 3 s records decay: no leakage warning; 0.3 s records do not
"$FBS" frf --channels channels.csv --impact --record-length 3 --trigger-level 0.01 --hysteresis 0.005 \
    hits_a.wav -o leak.h5 --name beam > /dev/null 2> decayed.err
if grep -q "leak" decayed.err; then echo "unexpected leakage warning:"; cat decayed.err; exit 1; fi
"$FBS" frf --channels channels.csv --impact --record-length 0.3 --trigger-level 0.01 --hysteresis 0.005 \
    hits_a.wav -o leak.h5 --name beam > /dev/null 2> short.err
cat short.err
grep -q "warning: .* accepted hits keep more than 1 % of a response.s peak .* the FRFs leak" short.err

"$FBS_PYTHON" - <<'EOF'
import h5py
import numpy as np
truth = np.load("truth.npy")
with h5py.File("out.h5") as f:
    g = f["substructures/beam"]
    H = g["frf"][()]
    freq = g["frequency"][()]
    assert [s.decode() if isinstance(s, bytes) else s for s in g["inputs"][()]] == ["p1:z", "p2:z"]
    assert g.attrs["quantity"] == "accelerance"
    prov = g["provenance"].attrs
    hits = prov["hits"]
    hits = hits.decode() if isinstance(hits, bytes) else hits
    assert "double hit" in hits and "overload" in hits, hits
    assert g["coherence"].shape == H.shape
assert np.allclose(freq, np.arange(1, 801) / 3.0), freq[:3]
for i in range(2):
    for j in range(2):
        t = truth[i, j]
        err = np.max(np.abs(H[:, i, j] - t)) / np.max(np.abs(t))
        # 32-bit PCM and the e^-17 truncation of the record
        assert err < 1e-5, (i, j, err)
print("impact FRFs match the exact FRF")
EOF

"$FBS" frf --channels channels.csv --impact --record-length 3 --trigger-level 0.01 --hysteresis 0.005 \
    --format json hits_a.wav hits_b.wav@p2:z -o out.h5 --name beam2 > summary.json
"$FBS_PYTHON" -c "
import json
s = json.load(open('summary.json'))
st = [h['status'] for h in s['hits']]
assert st.count('accepted') == 6 and st.count('double hit') == 1 and st.count('overload') == 1, st
assert s['test'] == 'impact'
"
"$FBS" info out.h5 | grep -q "substructure beam2"
echo ok
