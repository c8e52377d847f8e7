#!/usr/bin/python3
"""Benchmark of MIMO H1 + coherence from a long shaker recording.

2 references x 16 responses, 8,192 Hz, 600 s, float WAV (generated in a
temporary folder); 8,192-sample segments, 50 % overlap, Hann window.
Compared in one run, each in its own process (time and peak memory):
  fbs     fbs frf --random (streams the file block by block), with 1 and
          2 threads, --reps runs each: the first run is shown on its own,
          the median of the others is used
  scipy   scipy.signal.csd for every needed pair, then numpy.linalg.solve
  numpy   one FFT pass per channel (strided segments), einsum for the spectra
The peers are timed inside their process after imports and a warm-up on
the first 20 s; fbs is timed as a whole process (start-up, reading, FFTW
planning, estimation, HDF5 output). The three H1 results are checked
against each other. The load average is printed before and after.

usage: tools/bench/bench_frf.py [--fbs build/bin/fbs] [--seconds 600] [--reps 7] [--keep]
Targets: fbs >= 15x the scipy pipeline, >= 4x the numpy pass, peak < 200 MB.
CPU times mean more than wall times on a loaded machine.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

FS = 8192
NIN, NOUT = 2, 16
NPERSEG, NOVERLAP = 8192, 4096


def generate_wav(path, seconds):
    """Writes a float32 WAV (RIFF, WAVE_FORMAT_IEEE_FLOAT) block by block."""
    import struct
    import numpy as np
    from scipy import signal
    rng = np.random.default_rng(1)
    n = int(seconds * FS)
    nch = NIN + NOUT
    data_bytes = n * nch * 4
    with open(path, "wb") as fp:
        fp.write(b"RIFF" + struct.pack("<I", 4 + 26 + 12 + 8 + data_bytes) + b"WAVE")
        fp.write(b"fmt " + struct.pack("<IHHIIHHH", 18, 3, nch, FS, FS * nch * 4, nch * 4, 32, 0))
        fp.write(b"fact" + struct.pack("<II", 4, n))
        fp.write(b"data" + struct.pack("<I", data_bytes))
        sos = []
        for i in range(NOUT):
            fn = 50 + 180 * i
            sos.append(signal.butter(2, [fn, fn * 1.3], btype="band", fs=FS, output="sos"))
        zi = [[signal.sosfilt_zi(s) * 0 for _ in range(NIN)] for s in sos]
        mix = rng.standard_normal((NOUT, NIN))
        block = 1 << 18
        for t0 in range(0, n, block):
            m = min(block, n - t0)
            f = rng.standard_normal((NIN, m))
            f[1] += 0.3 * f[0]
            out = np.empty((m, nch), np.float32)
            out[:, :NIN] = f.T
            for i in range(NOUT):
                acc = np.zeros(m)
                for j in range(NIN):
                    y, zi[i][j] = signal.sosfilt(sos[i], f[j], zi=zi[i][j])
                    acc += mix[i, j] * y
                out[:, NIN + i] = acc + 0.01 * rng.standard_normal(m)
            fp.write(out.tobytes())
    with open(os.path.join(os.path.dirname(path), "channels.csv"), "w") as fp:
        fp.write("channel,name,role,dof,sensitivity,unit,full_scale_v\n")
        for j in range(NIN):
            fp.write("%d,shaker %d,force,ref%d:z,1000,N,\n" % (j + 1, j + 1, j + 1))
        for i in range(NOUT):
            fp.write("%d,acc %d,response,p%d:z,1000,m/s^2,\n" % (NIN + i + 1, i + 1, i + 1))


def load(path):
    from scipy.io import wavfile
    fs, x = wavfile.read(path, mmap=True)
    return fs, x


def h1_and_coherence(Gff, Gxf, Gxx):
    """H1 = G_xf G_ff^-1 per line (DC dropped) and ordinary coherence."""
    import numpy as np
    H = np.linalg.solve(Gff[1:].transpose(0, 2, 1), Gxf[1:].transpose(0, 2, 1)).transpose(0, 2, 1)
    coh = np.abs(Gxf[1:]) ** 2 / (Gxx[1:, :, None] * np.real(np.diagonal(Gff[1:], axis1=1, axis2=2))[:, None, :])
    return H, coh


def peer_scipy(x, fs):
    """scipy.signal.csd for every needed pair (G_ff by Hermitian symmetry:
    the three distinct entries), then a batched solve."""
    import numpy as np
    from scipy import signal
    kw = dict(fs=fs, window="hann", nperseg=NPERSEG, noverlap=NOVERLAP, detrend=False)
    ch = [np.asarray(x[:, c], dtype=np.float64) for c in range(NIN + NOUT)]
    nl = NPERSEG // 2 + 1
    Gff = np.zeros((nl, NIN, NIN), complex)
    Gxf = np.zeros((nl, NOUT, NIN), complex)
    Gxx = np.zeros((nl, NOUT))
    for a in range(NIN):
        for b in range(a, NIN):
            Gff[:, a, b] = signal.csd(ch[b], ch[a], **kw)[1]
            if b != a:
                Gff[:, b, a] = np.conj(Gff[:, a, b])
    for i in range(NOUT):
        Gxx[:, i] = signal.csd(ch[NIN + i], ch[NIN + i], **kw)[1].real
        for j in range(NIN):
            Gxf[:, i, j] = signal.csd(ch[j], ch[NIN + i], **kw)[1]
    return h1_and_coherence(Gff, Gxf, Gxx)


def peer_numpy(x, fs):
    """One rfft pass per channel over strided segments, einsum for the spectra."""
    import numpy as np
    n = x.shape[0]
    step = NPERSEG - NOVERLAP
    nseg = (n - NOVERLAP) // step
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(NPERSEG) / NPERSEG)
    nl = NPERSEG // 2 + 1
    Z = np.empty((NIN + NOUT, nseg, nl), np.complex128)
    for c in range(NIN + NOUT):
        col = np.asarray(x[:, c], dtype=np.float64)
        segs = np.lib.stride_tricks.sliding_window_view(col, NPERSEG)[::step][:nseg]
        Z[c] = np.fft.rfft(segs * w, axis=1)
    F, X = Z[:NIN], Z[NIN:]
    Gff = np.einsum("isk,jsk->kij", F, F.conj())
    Gxf = np.einsum("isk,jsk->kij", X, F.conj())
    Gxx = np.einsum("isk,isk->ki", X, X.conj()).real
    return h1_and_coherence(Gff, Gxf, Gxx)


def peer_main(kind, path, out):
    """Runs one peer: imports and a warm-up on the first 20 s (FFT caches,
    code paths) are not timed; the timed part reads the whole recording
    and computes H1 and coherence. Prints its times as JSON."""
    import numpy as np
    fn = peer_scipy if kind == "scipy" else peer_numpy
    fs, x = load(path)
    fn(x[: 20 * FS], fs)
    t0, c0 = time.perf_counter(), time.process_time()
    H, coh = fn(x, fs)
    t1, c1 = time.perf_counter(), time.process_time()
    np.save(out, H)
    print(json.dumps({"wall": t1 - t0, "cpu": c1 - c0}))


def run(cmd, env=None, capture=False):
    """Runs cmd; returns (wall s, CPU s of the process and its threads, peak RSS MB, stdout)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE if capture else subprocess.DEVNULL)
    out = p.stdout.read().decode() if capture else ""
    _, status, ru = os.wait4(p.pid, 0)
    dt = time.perf_counter() - t0
    if status != 0:
        sys.exit("benchmark step failed: %s" % " ".join(cmd))
    return dt, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fbs", default=os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin", "fbs"))
    ap.add_argument("--seconds", type=float, default=600)
    ap.add_argument("--reps", type=int, default=7, help="fbs runs per thread count (default 7)")
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--wav", help="reuse a WAV (and channels.csv beside it) from an earlier --keep run")
    ap.add_argument("--peer", choices=["scipy", "numpy", "generate"])
    ap.add_argument("args", nargs="*")
    a = ap.parse_args()
    if a.peer == "generate":
        generate_wav(a.args[0], float(a.args[1]))
        return
    if a.peer:
        peer_main(a.peer, a.args[0], a.args[1])
        return
    tmp = os.path.dirname(os.path.abspath(a.wav)) if a.wav else tempfile.mkdtemp(prefix="fbs_bench_frf_")
    try:
        wav = a.wav or os.path.join(tmp, "shaker.wav")
        if not a.wav:
            print("generating %g s x %d channels at %d Hz in %s ..." % (a.seconds, NIN + NOUT, FS, tmp), flush=True)
            run([sys.executable, __file__, "--peer", "generate", wav, str(a.seconds)])
        print("file: %.0f MB float32 WAV, %d x %d channels" % (os.path.getsize(wav) / 1e6, NIN, NOUT))
        with open(wav, "rb") as fp:  # warm the page cache for everyone
            while fp.read(1 << 24):
                pass
        out = os.path.join(tmp, "out.h5")
        load0 = os.getloadavg()
        fbs_cmd = [a.fbs, "frf", "--channels", os.path.join(tmp, "channels.csv"), "--random", "--nperseg",
                   str(NPERSEG), "--overlap", "0.5", "--window", "hann", wav, "-o", out, "--name", "bench"]
        # passive: idle OpenMP threads sleep instead of spinning between blocks (a shared machine)
        env_p = dict(os.environ, OMP_WAIT_POLICY="passive")
        fbs_runs = {}
        for nt in (1, 2):
            fbs_runs[nt] = [run(fbs_cmd + ["--threads", str(nt)], env_p) for _ in range(max(a.reps, 2))]
        env = dict(os.environ)
        env.pop("OPENBLAS_CORETYPE", None)  # both together: a current numpy is slowed by them
        env.pop("OPENBLAS_L2_SIZE", None)
        peers = {}
        for kind in ("numpy", "scipy"):
            dt, cpu, mem, txt = run([sys.executable, __file__, "--peer", kind, wav, os.path.join(tmp, kind + ".npy")],
                                    env, capture=True)
            peers[kind] = (json.loads(txt.strip().splitlines()[-1]), dt, cpu, mem)
        load1 = os.getloadavg()
        import h5py
        import numpy as np
        with h5py.File(out) as f:
            H = f["substructures/bench/frf"][()]
        agree = {k: np.max(np.abs(H - np.load(os.path.join(tmp, k + ".npy"))) /
                           np.abs(np.load(os.path.join(tmp, k + ".npy")))) for k in peers}

        def med(v):
            return statistics.median(v)

        print("load average (1, 5, 15 min) before: %.2f %.2f %.2f   after: %.2f %.2f %.2f   (%d cores)"
              % (load0 + load1 + (os.cpu_count(),)))
        print("%-22s %9s %9s %10s" % ("", "wall [s]", "CPU [s]", "peak [MB]"))
        best = {}
        for nt, rs in fbs_runs.items():
            first, rest = rs[0], rs[1:]
            w, c = med([r[0] for r in rest]), med([r[1] for r in rest])
            best[nt] = (w, c)
            print("%-22s %9.3f %9.3f %10.1f" % ("fbs -j%d first run" % nt, first[0], first[1], first[2]))
            print("%-22s %9.3f %9.3f %10.1f   (CPU %.3f .. %.3f)"
                  % ("fbs -j%d median of %d" % (nt, len(rest)), w, c, max(r[2] for r in rs),
                     min(r[1] for r in rest), max(r[1] for r in rest)))
        w_fbs = min(b[0] for b in best.values())
        c_fbs = min(b[1] for b in best.values())
        m_fbs = max(r[2] for rs in fbs_runs.values() for r in rs)
        for kind, target in (("numpy", 4), ("scipy", 15)):
            t, dt, cpu, mem = peers[kind]
            print("%-22s %9.3f %9.3f %10.1f   (whole process incl. imports, warm-up: %.2f s wall, %.2f s CPU)"
                  % (kind + " (timed part)", t["wall"], t["cpu"], mem, dt, cpu))
        print("ratios (peer timed part / fbs median; fbs whole process incl. start-up and HDF5 output):")
        for kind, target in (("numpy", 4), ("scipy", 15)):
            t = peers[kind][0]
            print("  %-6s wall %5.1fx (vs best fbs wall)   CPU %5.1fx (vs lower fbs CPU)   target >= %dx"
                  % (kind, t["wall"] / w_fbs, t["cpu"] / c_fbs, target))
        print("fbs peak memory %.1f MB (target < 200 MB)" % m_fbs)
        print("H1 agreement: max relative difference %.2g vs numpy, %.2g vs scipy" % (agree["numpy"], agree["scipy"]))
    finally:
        if a.keep or a.wav:
            print("kept", tmp)
        else:
            shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
