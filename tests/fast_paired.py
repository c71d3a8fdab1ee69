#!/usr/bin/env python3
"""fast_paired: the event-driven stepping against the fine-stepped reference (sim.fine_always)
on a paired campaign of the tumble scenario (15 m and 10 m, +-3 deg, 25 deg/s body rates,
device off and on): retention and tip-over judged per device group against a floor measured
the same way. A tip-over is decided after the impact, while the vehicle bounces and rocks on one
leg or arm, so a small difference in the flight tips a balanced vehicle one way or the other. How
many trials may flip is measured, not assumed: a second reference with 12 instead of 10
sub-steps (a change that should not matter) is compared with the reference in the same way, and
per device group the fast path's flips F and the floor's flips R are two binomial counts over the
same n trials; under "the fast path flips no more often than the floor" F given F + R is
Binomial(F + R, 1/2), and the test fails when P(X >= F) < 0.01 (exact, one-sided). Device off the
flights agree at impact (fast vs reference within 0.1 deg; median 0.01) and every flip is the
landing's; device on the flights already differ at impact (median 0.4 deg, the floor's 0.15: the
controller rounds its command to microsteps, docs/physics.md section 11), so that group's flips
are the controller's sensitivity and are judged against the floor of the same group (printed:
how many flipped trials landed alike). Retention device off must not change at all. Measured
(tip-over flips fast / floor): 50 draws, off 2 / 1 (P = 0.5), on 10 / 4 (P = 0.09); 200 draws
(DR_FAST_PAIRED_DRAWS=200), off 12 / 10 (P = 0.42), on 39 / 26 (P = 0.07): device on the fast
path flips half as many again as the floor, not resolved at either size."""
import math, os, subprocess, sys, tempfile

import h5py
import numpy as np

exe = os.environ["DROPRIG_BIN"]
src = os.environ["DROPRIG_SOURCE_DIR"]
# 100 trials in ctest: ~38 s of CPU for both runs (the reference 85 % of it), ~20 s on 2 free cores;
# the 200-draw size: DR_FAST_PAIRED_DRAWS=200 (about 4x as long)
DRAWS = int(os.environ.get("DR_FAST_PAIRED_DRAWS", "50"))
fails = 0


def binom_tail(f, m):
    """P(X >= f) for X ~ Binomial(m, 1/2)"""
    return sum(math.comb(m, k) for k in range(f, m + 1)) / 2.0 ** m


def judged(what, fast, floor, n):
    """fast path's flips against the floor's over the same n trials (exact conditional test)"""
    p = binom_tail(fast, fast + floor)
    check(p >= 0.01, "%s: fast path flips %d of %d, floor %d of %d (P(X >= %d | Binomial(%d, 1/2)) = %.3g >= 0.01)" %
          (what, fast, n, floor, n, fast, fast + floor, p))


def check(cond, what):
    global fails
    print(("ok:   " if cond else "FAIL: ") + what)
    fails += 0 if cond else 1


with tempfile.TemporaryDirectory() as d:
    runs = {}
    for name, extra in (("fast", ""), ("ref", "sim.fine_always: true\n"),
                        ("ref12", "sim.fine_always: true\nsim.contact_substeps: 12\n")):
        cfg = os.path.join(d, name + ".yaml")
        with open(cfg, "w") as f:
            f.write("include: %s/config/tumble.yaml\n%scampaign:\n  trials: %d\n  store_timeseries: 0\n"
                    "dispersions:\n  release.height: choice([10, 15])\n" % (src, extra, DRAWS))
        out = os.path.join(d, name + ".h5")
        r = subprocess.run([exe, "campaign", "-c", cfg, "-o", out, "--quiet", "--threads", "2"], capture_output=True, text=True)
        check(r.returncode == 0, "%s campaign runs (%s)" % (name, r.stderr.strip()[-200:]))
        runs[name] = h5py.File(out, "r")["trials"][:]
    a, b = runs["fast"], runs["ref"]
    n = len(a)
    check(n == 2 * DRAWS and len(b) == n and all(a["index"] == b["index"]), "%d paired trials in both" % n)
    print("physics steps: %.0f per trial (%.0f fine) against %.0f in the reference" %
          (a["steps"].mean(), a["fine_steps"].mean(), b["steps"].mean()))
    c = runs["ref12"]
    land_alike = np.abs(a["tilt_at_impact"] - b["tilt_at_impact"]) < 0.05
    for i in np.nonzero(a["tipped_over"] != b["tipped_over"])[0]:
        print("  tip-over differs: trial %d (draw %d, device %d): tilt at impact %.2f vs %.2f deg, final tilt %.1f vs %.1f deg,"
              " gear impulse %.3f vs %.3f N s" % (a["index"][i], a["draw"][i], a["device"][i], a["tilt_at_impact"][i],
                                                 b["tilt_at_impact"][i], a["final_tilt_end"][i], b["final_tilt_end"][i],
                                                 a["loads_gear_impulse"][i], b["loads_gear_impulse"][i]))
    for dev in (0, 1):
        g = a["device"] == dev
        ng = int(g.sum())
        dti = np.abs(a["tilt_at_impact"] - b["tilt_at_impact"])[g]
        dti12 = np.abs(c["tilt_at_impact"] - b["tilt_at_impact"])[g]
        flips = (a["tipped_over"] != b["tipped_over"])[g]
        floor = (c["tipped_over"] != b["tipped_over"])[g]
        print("device %s: tilt at impact against the reference, median / largest: fast %.2g / %.2g deg, floor %.2g / %.2g deg;"
              " tip-over flips %d (%d of them landed within 0.05 deg), floor %d" %
              ("on" if dev else "off", np.median(dti), dti.max(), np.median(dti12), dti12.max(), flips.sum(),
               (flips & land_alike[g]).sum(), floor.sum()))
        ret = int((a["retained"] != b["retained"])[g].sum())
        ret12 = int((c["retained"] != b["retained"])[g].sum())
        if dev == 0:
            # device off the flights agree at impact: retention must not change at all
            check(dti.max() < 0.1, "device off: the flights agree at impact within 0.1 deg (largest %.3f deg)" % dti.max())
            check(ret == 0, "device off: retention identical trial by trial (%d differ; floor %d)" % (ret, ret12))
        else:
            judged("device on: retention", ret, ret12, ng)
        judged("device %s: tip-over" % ("on" if dev else "off"), int(flips.sum()), int(floor.sum()), ng)
    check(abs(int(a["tipped_over"].sum()) - int(b["tipped_over"].sum())) <= 0.05 * n,
          "tip-over count %d vs %d in the reference" % (a["tipped_over"].sum(), b["tipped_over"].sum()))
    # the loads of trials that land alike (tilt at impact within 0.05 deg) agree within 2 %
    same = np.abs(a["tilt_at_impact"] - b["tilt_at_impact"]) < 0.05
    rel = np.abs(a["loads_gear_impulse"][same] / b["loads_gear_impulse"][same] - 1)
    print("%d trials land within 0.05 deg of the reference; gear impulse differs by at most %.2f %%" %
          (same.sum(), 100 * rel.max() if len(rel) else 0))
    check(same.sum() > 0 and rel.max() < 0.02, "their gear impulse within 2 %")

print("fast_paired: %d failures" % fails)
sys.exit(1 if fails else 0)
