#!/usr/bin/env python3
"""golden_campaign: a small campaign against its committed golden table (issue 28). The first 8
draws of config/paper-table3.yaml (16 trials, device off and on, dispersed release height,
attitude and the rest) run through `droprig campaign` on 2 threads and `droprig export`; every
numeric column of every trial must match tests/golden/paper_table3_8.csv as test_golden's
table does: |value - golden| <= 1e-6 max(|value|, |golden|) + 1e-9 (six significant digits;
NaN only against NaN), code columns exactly. A change of the physics, of how Bullet is driven or
of the campaign's sampling fails here; the table is then regenerated on purpose, with the reason
in the commit:
    DROPRIG_GOLDEN_WRITE=1 DROPRIG_BIN=build/src/cli/droprig DROPRIG_SOURCE_DIR=. python3 tests/golden_campaign.py"""
import csv, math, os, subprocess, sys, tempfile

exe = os.environ["DROPRIG_BIN"]
src = os.environ["DROPRIG_SOURCE_DIR"]
golden = os.path.join(src, "tests", "golden", "paper_table3_8.csv")
RTOL, ATOL = 1e-6, 1e-9


def number(s):
    try:
        return float(s)
    except ValueError:
        return None


def same(a, b):
    x, y = number(a), number(b)
    if x is None or y is None:
        return a == b
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return abs(x - y) <= RTOL * max(abs(x), abs(y)) + ATOL


assert same("1", "1.0000005") and not same("1", "1.00001") and not same("0", "1e-6") and same("nan", "nan")

with tempfile.TemporaryDirectory() as d:
    h5, out = os.path.join(d, "g.h5"), os.path.join(d, "g.csv")
    subprocess.run([exe, "campaign", "-c", os.path.join(src, "config", "paper-table3.yaml"), "--trials", "8",
                    "--threads", "2", "-o", h5, "--quiet"], check=True)
    subprocess.run([exe, "export", h5, "-o", out], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if os.environ.get("DROPRIG_GOLDEN_WRITE"):
        with open(out) as f, open(golden, "w") as g:
            g.write(f.read())
        print("wrote", golden)
        sys.exit(0)
    with open(out) as f:
        now = list(csv.reader(f))
with open(golden) as f:
    gold = list(csv.reader(f))

fails = 0
cols = {name: i for i, name in enumerate(gold[0])}
missing = [c for c in now[0] if c not in cols]
if missing:
    print("FAIL: columns not in the golden table (regenerate it):", ", ".join(missing))
    fails += 1
if len(now) != len(gold):
    print("FAIL: %d rows, golden %d" % (len(now) - 2, len(gold) - 2))
    fails += 1
compared = bad = 0
for r in range(2, min(len(now), len(gold))):
    for c, name in enumerate(now[0]):
        if name not in cols:
            continue
        compared += 1
        if not same(now[r][c], gold[r][cols[name]]):
            if bad < 12:
                print("   trial %s: %s = %s, golden %s" % (now[r][0], name, now[r][c], gold[r][cols[name]]))
            bad += 1
print("%d trials, %d values compared, %d outside the golden tolerance" % (len(now) - 2, compared, bad))
if bad or compared < 16 * 80:
    fails += 1
sys.exit(1 if fails else 0)
