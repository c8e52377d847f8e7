#!/bin/sh
# The demo (README's first command): fbs run on datasets/demo/project.yaml.
# Checks the report's numbers against results.h5, the plain-words verdict
# against the exposure tables, and the measured-and-coupled results against
# the same couplings run on the models alone (the recordings were simulated
# from those models, so the models are the truth).
set -eu
mkdir -p "$FBS_TMP"
T="$FBS_TMP/run_demo"
rm -rf "$T"
mkdir -p "$T"
D="$FBS_SOURCE_DIR/datasets/demo"
"$FBS" run "$D/project.yaml" -o "$T/out" > "$T/summary.txt"
for c in bare rear-rmm front-fmm; do
    "$FBS" couple "$D/couplings/$c.yaml" -o "$T/models.h5" > /dev/null
done
for tr in rough smooth; do
    for c in bare rear-rmm front-fmm; do
        "$FBS" exposure --system "$T/models.h5" --name "$c" --track $tr --speeds 4,5,7,10 --format csv \
            > "$T/model_${c}_$tr.csv"
    done
done
"$FBS_PYTHON" - "$T" <<'EOPY'
import csv, html.parser, re, sys
import h5py, numpy as np
t = sys.argv[1]
bad = []
res = h5py.File(f"{t}/out/results.h5")
mod = h5py.File(f"{t}/models.h5")

def col(g, name):
    return g[name][()]

# 1. every exposure number in the report is the one in results.h5
class P(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.step, self.rows, self.row, self.verdicts, self.in_verdict = None, {}, [], [], None
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table" and a.get("class") == "exposure":
            self.step = a["data-step"]
            self.rows[self.step] = []
        elif tag == "tr":
            self.row = []
        elif tag == "td" and self.step and "data-value" in a:
            self.row.append(float(a["data-value"]))
        elif tag == "p" and a.get("class") == "verdict":
            self.in_verdict = a
            self.verdicts.append([a, ""])
    def handle_data(self, data):
        if self.in_verdict is not None:
            self.verdicts[-1][1] += data
    def handle_endtag(self, tag):
        if tag == "tr" and self.step and self.row:
            self.rows[self.step].append(self.row)
        elif tag == "table":
            self.step = None
        elif tag == "p":
            self.in_verdict = None
p = P()
p.feed(open(f"{t}/out/report.html", encoding="utf-8").read())
steps = ["bare_rough", "rear_rough", "front_rough", "bare_smooth", "rear_smooth", "front_smooth"]
aw = {}
for s in steps:
    g = res[f"tables/exposure/{s}"]
    want = np.column_stack([col(g, "speed_kmh"), col(g, "aw_rms"), col(g, "mtvv"), col(g, "vdv"), col(g, "crest"),
                            col(g, "a8")])
    got = np.array(p.rows.get(s, []))
    if got.shape != want.shape or not np.array_equal(got, want):
        bad.append(f"report table {s} differs from results.h5")
    aw[s] = col(g, "aw_rms")
    # the text shown is the number rounded
    html_text = open(f"{t}/out/report.html", encoding="utf-8").read()
    for v in col(g, "aw_rms"):
        if f">{v:.4f}<" not in html_text:
            bad.append(f"{s}: a_w {v:.4f} not shown")

# the measurement-quality table repeats each measured set's provenance
rep = open(f"{t}/out/report.html", encoding="utf-8").read()
with h5py.File(f"{t}/out/results.h5") as hq:
    for sub in ("tractor", "tractor_rmm"):
        pa = hq[f"substructures/{sub}/provenance"].attrs
        val = lambda k: pa[k].decode() if isinstance(pa[k], bytes) else str(pa[k])
        rows = val("hits").strip().split("\n")[1:]
        acc = sum(1 for r in rows if ",accepted," in r)
        want = (f"<tr><td>{sub}</td><td>impact</td><td>{val('averages')}</td><td>{acc} of {len(rows)}</td>"
                f"<td>{val('force_rolloff_hz')}</td><td>{100 * float(val('record_end_max')):.2f}</td>")
        if want not in rep:
            bad.append(f"measurement quality row of {sub} missing: {want}")

# the shipped recordings are clean: the report raises no data-quality warning
if 'id="warnings"' in open(f"{t}/out/report.html", encoding="utf-8").read():
    bad.append("the demo report lists data-quality warnings")

# 2. the verdict names the configuration with the highest mean a_w, and the
#    percentage is right
titles = {"bare": "bare tractor", "rear": "tractor + rear linkage + RMM", "front": "tractor + front linkage + FMM"}
if len(p.verdicts) != 2:
    bad.append(f"{len(p.verdicts)} verdicts, expected one per track")
for attrs, text in p.verdicts:
    track = attrs["data-track"]
    means = {s: aw[s].mean() for s in steps if s.endswith(track)}
    worst = max(means, key=means.get)
    best = min(means, key=means.get)
    if attrs["data-worst"] != worst or attrs["data-best"] != best:
        bad.append(f"{track}: verdict names {attrs['data-worst']}/{attrs['data-best']}, tables say {worst}/{best}")
    if titles[worst.split("_")[0]] not in text:
        bad.append(f"{track}: verdict text lacks '{titles[worst.split('_')[0]]}'")
    pct = 100 * (means[worst] - means[best]) / means[best]
    if f"{pct:.0f} %" not in text or f"{means[worst]:.3f}" not in text:
        bad.append(f"{track}: verdict numbers ({pct:.0f} %, {means[worst]:.3f}) not in '{text}'")

# 3. measured + coupled against the models: seat transmissibilities within
#    1 dB over 0.2-5 Hz (the band that carries a_wz), decoupled tractor too
def seat_T(g, contact):
    outs = [x.decode() for x in g["outputs"][()]]
    ins = [x.decode() for x in g["inputs"][()]]
    return g["frf"][:, outs.index("seat:z"), ins.index(contact)]
f = res["substructures/bare/frequency"][()]
band = (f >= 0.2) & (f <= 5)
for mine, truth in (("bare", "bare"), ("rear_rmm", "rear-rmm"), ("front_fmm", "front-fmm"), ("decoupled", "bare")):
    for c in ("rear_wheel:z", "front_wheel:z"):
        a = seat_T(res[f"substructures/{mine}"], c)
        b = seat_T(mod[f"substructures/{truth}"], c)
        err = np.abs(20 * np.log10(np.abs(a[band]) / np.abs(b[band]))).max()
        print(f"{mine:10s} seat:z/{c:14s} worst {err:.2f} dB over 0.2-5 Hz")
        if err > 1.0:
            bad.append(f"{mine} seat:z/{c}: {err:.2f} dB from the model")
# 4. a_w from the measured machine within 5 % of the model's
for s, m in (("bare", "bare"), ("rear", "rear-rmm"), ("front", "front-fmm")):
    for tr in ("rough", "smooth"):
        with open(f"{t}/model_{m}_{tr}.csv") as fh:
            want = np.array([float(r["aw_rms"]) for r in csv.DictReader(fh)])
        rel = np.abs(aw[f"{s}_{tr}"] / want - 1).max()
        print(f"{s}_{tr}: a_w within {100 * rel:.2f} % of the models'")
        if rel > 0.05:
            bad.append(f"{s}_{tr}: a_w {100 * rel:.1f} % from the models'")
# 5. screening: the planted double hit and overload were rejected
log = open(f"{t}/out/steps/tractor.log").read()
if not re.search(r"P2:x .*double hit", log) or not re.search(r"A1:z .*overload", log):
    bad.append("planted bad hits not rejected in the tractor test")
if bad:
    print("FAIL:\n  " + "\n  ".join(bad))
    sys.exit(1)
EOPY
grep -q "worst configuration for the operator" "$T/summary.txt" || { echo "FAIL: summary lacks the verdict"; exit 1; }
