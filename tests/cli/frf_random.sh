#!/bin/sh
# fbs frf --random end to end: two shakers and three accelerometers in a
# float WAV (volts; one sensor in g, one mounted upside down); the stored
# MIMO H1 and coherence equal a scipy.signal.csd computation on the
# calibrated signals with the same segments and window.
set -eu
d="$FBS_TMP/frf_random"
rm -rf "$d"
mkdir -p "$d"
cd "$d"

"$FBS_PYTHON" - <<'EOF'
import numpy as np
from scipy import signal
from scipy.io import wavfile
rng = np.random.default_rng(11)
fs = 4096
n = 20 * fs
f1 = rng.standard_normal(n)
f2 = 0.3 * f1 + rng.standard_normal(n)
b, a = signal.butter(2, [20, 200], btype="band", fs=fs)
x = np.stack([signal.lfilter(b, a, f1) + 0.5 * signal.lfilter(b, a, f2),
              signal.lfilter([0.2], [1, -0.9], f2),
              f1 - f2]) + 0.01 * rng.standard_normal((3, n))
volts = np.stack([f1 * 1e-3, f2 * 2e-3, x[0] * 0.01, -x[1] / 9.80665 * 0.1, x[2] * 0.05], axis=1)
wavfile.write("shaker.wav", fs, volts.astype(np.float32))
with open("channels.csv", "w") as fp:
    fp.write("channel,name,role,dof,sensitivity,unit,full_scale_v\n"
             "1,shaker 1,force,a:z,1,N,\n2,shaker 2,force,b:x,2,N,\n"
             "3,acc a,response,a:z,10,m/s^2,\n4,acc b,response,b:-x,100,g,\n5,acc c,response,c:z,50,m/s^2,\n")
EOF

"$FBS" frf --channels channels.csv --random --nperseg 1024 --overlap 0.5 --window hann shaker.wav \
    -o out.h5 --name rig > summary.txt
cat summary.txt
grep -q "G_ff condition" summary.txt
grep -q "input-input coherence" summary.txt
grep -q "averages (segments) *159$" summary.txt

"$FBS_PYTHON" - <<'EOF'
import h5py
import numpy as np
from scipy import signal
from scipy.io import wavfile
fs, v = wavfile.read("shaker.wav")
v = v.astype(np.float64)
si = [v[:, 0] * 1000 / 1, v[:, 1] * 1000 / 2, v[:, 2] * 1000 / 10, -v[:, 3] * 1000 / 100 * 9.80665,
      v[:, 4] * 1000 / 50]
def G(a, b):  # fbs G_ab = E[A B*] = csd(b, a)
    return signal.csd(si[b], si[a], fs=fs, window="hann", nperseg=1024, noverlap=512, detrend=False)[1]
nl = 513
Gff = np.array([[G(a, b) for b in range(2)] for a in range(2)]).transpose(2, 0, 1)
Gxf = np.array([[G(2 + i, j) for j in range(2)] for i in range(3)]).transpose(2, 0, 1)
Gxx = np.array([G(2 + i, 2 + i).real for i in range(3)]).T
H1 = np.linalg.solve(Gff.transpose(0, 2, 1), Gxf.transpose(0, 2, 1)).transpose(0, 2, 1)
coh = np.abs(Gxf) ** 2 / (Gxx[:, :, None] * np.real(np.diagonal(Gff, axis1=1, axis2=2))[:, None, :])
with h5py.File("out.h5") as f:
    g = f["substructures/rig"]
    H = g["frf"][()]
    C = g["coherence"][()]
    freq = g["frequency"][()]
    outs = [s.decode() if isinstance(s, bytes) else s for s in g["outputs"][()]]
    assert outs == ["a:z", "b:x", "c:z"], outs
    assert "gff_condition" in g["diagnostics"] and "input_coherence" in g["diagnostics"]
    assert g["multiple_coherence"].shape == (512, 3)
assert np.allclose(freq, np.arange(1, 513) * fs / 1024)
rel = np.max(np.abs(H - H1[1:]) / np.abs(H1[1:]))
relc = np.max(np.abs(C - coh[1:]) / coh[1:])
assert rel < 1e-10 and relc < 1e-10, (rel, relc)
print("H1 and coherence equal scipy's: %.2g, %.2g" % (rel, relc))
EOF

# one, two or three threads (reading overlapped with the work): the same numbers, bit for bit
for t in 1 2 3; do
    "$FBS" frf --channels channels.csv --random --nperseg 1024 --overlap 0.5 --window hann shaker.wav \
        -o "t$t.h5" --name rig --threads "$t" > /dev/null
done
"$FBS_PYTHON" - <<'EOF'
import h5py
import numpy as np
ref = None
for t in (1, 2, 3):
    with h5py.File("t%d.h5" % t) as f:
        g = f["substructures/rig"]
        cur = [g["frf"][()], g["coherence"][()], g["multiple_coherence"][()]]
    if ref is None:
        ref = cur
    else:
        for a, b in zip(ref, cur):
            assert a.shape == b.shape and np.array_equal(a, b), t
assert np.all(np.isfinite(ref[0])) and np.max(np.abs(ref[0])) > 0
print("1, 2 and 3 threads agree bit for bit")
EOF

"$FBS" frf --channels channels.csv --random --nperseg 1024 --estimator Hv --format csv shaker.wav \
    -o out.h5 --name rig_hv | grep -q "gff_condition_max"
"$FBS" frf --channels channels.csv --random --nperseg 1024 --estimator H2 shaker.wav -o out.h5 --name x \
    2> err.txt && { echo "H2 with 2 references and 3 responses should fail"; exit 1; }
grep -q "H2 with 2 references needs as many responses" err.txt

# clipping: 16-bit PCM (full scale known) with one accelerometer driven into
# the rails; the warning names the channel and counts its clipped samples,
# with one and with two threads, and the store keeps it as provenance
"$FBS_PYTHON" - <<'EOF'
import numpy as np
from scipy.io import wavfile
rng = np.random.default_rng(3)
fs, n = 2048, 2048 * 30
f = 0.2 * rng.standard_normal(n)
a = 0.3 * rng.standard_normal(n) + f
a[n // 2:n // 2 + 4000] *= 4.0
q = np.stack([f, a], axis=1)
pcm = np.clip(np.round(q * 32767), -32768, 32767).astype(np.int16)
wavfile.write("clip.wav", fs, pcm)
hot = np.abs(pcm[:, 1].astype(float)) >= 0.99 * 32768
count, first = int(np.sum(hot)), int(np.argmax(hot))
assert count > 0 and np.sum(np.abs(pcm[:, 0].astype(float)) >= 0.99 * 32768) == 0
open("clip_expected.txt", "w").write("%d %.3f\n" % (count, first / fs))
with open("clip.csv", "w") as fp:
    fp.write("channel,name,role,dof,sensitivity,unit,full_scale_v\n1,shaker,force,a:z,10,N,5\n"
             "2,acc hot,response,b:z,100,m/s^2,5\n")
EOF
read count first < clip_expected.txt
for t in 1 2; do
    "$FBS" frf --channels clip.csv --random --nperseg 1024 clip.wav -o clip.h5 --name rig --threads "$t" \
        > /dev/null 2> clip.err
    cat clip.err
    grep -q "warning: .*clip.wav: channel 2 (acc hot) clipped: $count samples at 99 % of full scale or more, the first at t = $first s" clip.err
done
"$FBS_PYTHON" -c "
import h5py
p = h5py.File('clip.h5')['substructures/rig/provenance'].attrs['overload']
p = p.decode() if isinstance(p, bytes) else p
assert 'channel 2 (acc hot): $count samples' in p, p
"
"$FBS" frf --channels clip.csv --random --nperseg 1024 clip.wav -o clip.h5 --name rig --format json 2> /dev/null |
    "$FBS_PYTHON" -c "import json, sys; assert 'channel 2 (acc hot): $count samples' in json.load(sys.stdin)['overload']"
"$FBS" frf --channels channels.csv --random --nperseg 1024 shaker.wav -o out.h5 --name quiet 2> quiet.err > /dev/null
if grep -q clipped quiet.err; then echo "unexpected clipping warning"; cat quiet.err; exit 1; fi
echo ok
