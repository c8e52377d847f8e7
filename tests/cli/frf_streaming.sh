#!/bin/sh
# fbs frf streams recordings block by block: a 315 MB float WAV (2 shakers,
# 14 accelerometers, 20 minutes at 4,096 Hz), written in blocks so the test
# itself never holds it, is estimated with a peak resident set far below the
# file's size, and the MIMO H1 equals the known mixing coefficients of the
# responses (r_i = a_i f1 + b_i f2 + noise) at every line.
set -eu
d="$FBS_TMP/frf_streaming"
rm -rf "$d"
mkdir -p "$d"
cd "$d"

"$FBS_PYTHON" - <<'PY'
import struct
import numpy as np
fs, nch, n = 4096, 16, 1200 * 4096
rng = np.random.default_rng(5)
a = np.linspace(0.5, 2.0, nch - 2)
b = np.linspace(-1.0, 0.7, nch - 2)
data_bytes = n * nch * 4
with open("long.wav", "wb") as f:
    f.write(b"RIFF" + struct.pack("<I", 36 + data_bytes) + b"WAVE")
    f.write(b"fmt " + struct.pack("<IHHIIHH", 16, 3, nch, fs, fs * nch * 4, nch * 4, 32))  # IEEE float
    f.write(b"data" + struct.pack("<I", data_bytes))
    block = 60 * fs
    for s in range(0, n, block):
        m = min(block, n - s)
        f1 = rng.standard_normal(m)
        f2 = 0.4 * f1 + rng.standard_normal(m)
        x = np.empty((m, nch), dtype=np.float32)
        x[:, 0], x[:, 1] = f1, f2
        x[:, 2:] = np.outer(f1, a) + np.outer(f2, b) + 1e-3 * rng.standard_normal((m, nch - 2))
        f.write(x.tobytes())
with open("channels.csv", "w") as f:
    f.write("channel,name,role,dof,sensitivity,unit,full_scale_v\n")
    f.write("1,shaker 1,force,s1:z,1000,N,\n2,shaker 2,force,s2:z,1000,N,\n")
    for i in range(nch - 2):
        f.write(f"{i + 3},acc {i},response,r{i}:z,1000,m/s^2,\n")
PY

"$FBS_PYTHON" - "$FBS" <<'PY'
import os, resource, subprocess, sys
import h5py, numpy as np
fbs = sys.argv[1]
size = os.path.getsize("long.wav")
subprocess.run([fbs, "frf", "--channels", "channels.csv", "--random", "--nperseg", "4096", "long.wav",
                "-o", "out.h5", "--name", "rig"], check=True, stdout=subprocess.DEVNULL)
peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
print(f"recording {size / 2**20:.0f} MB, fbs peak resident set {peak / 2**20:.1f} MB")
# sanitizer builds carry shadow memory; either way far below the file
assert peak < 0.4 * size, f"peak resident set {peak} B is not far below the recording's {size} B"
g = h5py.File("out.h5", "r")["substructures/rig"]
H = g["frf"][()]
a = np.linspace(0.5, 2.0, 14)
b = np.linspace(-1.0, 0.7, 14)
assert H.shape == (2048, 14, 2), H.shape
err = max(np.abs(H[:, :, 0] - a).max(), np.abs(H[:, :, 1] - b).max())
print(f"H1 against the mixing coefficients: max error {err:.2e}")
assert err < 5e-4, err
assert g["provenance"].attrs["averages"] == "2399", g["provenance"].attrs["averages"]
PY
rm -f long.wav
