#!/usr/bin/env python3
"""campaign_floor: `droprig campaign --floor` (issue 27) reruns a campaign's trials at sim.dt / 2
and stores per outcome and device how many flip (/summary/floor); the report prints the floor
beside every paired effect.
1. A paired tumble campaign (20 draws) with --floor: /summary/floor has the 3 x 2 rows, its counts
   equal those of a second campaign run at sim.dt / 2 compared trial by trial here, the
   attributes name both time steps, no temporary is left, and the report's section 2.2 shows
   the floor table with a verdict per outcome.
2. A trial sensitive by construction: an inverted-side 3 m drop whose largest arm-root moment
   differs between dt and dt / 2 (measured here with `droprig trial`), with
   loads.allowable_arm_moment put half-way between the two: its arms-over-allowable outcome must
   flip (1 of 1), and a campaign whose allowable is far above both must not flip (0 of 1)."""
import glob, json, os, tempfile

import h5py
import numpy as np

import drtest
from drtest import BIN as exe, SRC as src, check, finish

drtest.SAY_OK = True  # the measured numbers are in the checks' texts


def run(*args):
    r = drtest.run(*args)
    return r.returncode, r.stdout, r.stderr


def floor_rows(path):
    with h5py.File(path, "r") as f:
        t = f["summary/floor"]
        return {(int(r["outcome"]), int(r["device"])): (int(r["n"]), int(r["flips"])) for r in t[:]}, dict(t.attrs)


with tempfile.TemporaryDirectory() as d:
    # ---- 1. a paired campaign
    cfg = os.path.join(d, "c.yaml")
    with open(cfg, "w") as f:
        f.write("include: %s/config/tumble.yaml\ncampaign:\n  trials: 20\n  store_timeseries: 0\n"
                % src)
    out = os.path.join(d, "c.h5")
    rc, _, err = run("campaign", "-c", cfg, "-o", out, "--floor", "--threads", "2")
    check(rc == 0, "campaign --floor runs (%s)" % err.strip()[-300:])
    check("floor (dt 0.001 vs 0.0005 s): tipped_over, device on, flips in" in err, "the floor is said on stderr")
    left = [p for p in glob.glob(os.path.join(d, "c.h5*")) if p != out]
    check(not left, "no temporary left beside the output (%s)" % left)
    rows, attrs = floor_rows(out)
    check(sorted(rows) == [(k, dv) for k in range(3) for dv in range(2)], "/summary/floor: outcome x device rows %s" % sorted(rows))
    check(attrs.get("dt") == 0.001 and attrs.get("dt_floor") == 0.0005 and int(attrs.get("contact_substeps", 0)) == 10,
          "attributes dt %s, dt_floor %s, contact_substeps %s" % (attrs.get("dt"), attrs.get("dt_floor"),
                                                                  attrs.get("contact_substeps")))
    # the same counts from a campaign run at dt / 2 and compared here
    half = os.path.join(d, "half.h5")
    rc, _, err = run("campaign", "-c", cfg, "-o", half, "--set", "sim.dt=0.0005", "--quiet", "--threads", "2")
    check(rc == 0, "the campaign at sim.dt = 0.0005 runs (%s)" % err.strip()[-200:])
    a, b = h5py.File(out, "r")["trials"][:], h5py.File(half, "r")["trials"][:]
    check(len(a) == 40 and all(a["index"] == b["index"]), "40 trials in both")
    check(np.all(b["steps"] > 1.5 * a["steps"]), "the rerun takes about twice the steps (%.0f vs %.0f per trial)" %
          (b["steps"].mean(), a["steps"].mean()))
    ok = (a["status"] == 0) & (b["status"] == 0)
    want = {}
    for dv in (0, 1):
        g = ok & (a["device"] == dv)
        want[(0, dv)] = (int(g.sum()), int(((a["retained"] > 0) != (b["retained"] > 0))[g].sum()))
        gt = g & (a["tipped_over"] >= 0) & (b["tipped_over"] >= 0)
        want[(1, dv)] = (int(gt.sum()), int(((a["tipped_over"] > 0) != (b["tipped_over"] > 0))[gt].sum()))
        want[(2, dv)] = (int(g.sum()), int(((a["loads_arms_damaged"] > 0) != (b["loads_arms_damaged"] > 0))[g].sum()))
    check(sum(v[1] for v in want.values()) > 0, "some outcome flips between dt and dt / 2 (%d)" % sum(v[1] for v in want.values()))
    check(rows == want, "the floor's counts %s equal the trial-by-trial comparison %s" % (rows, want))
    rep = os.path.join(d, "rep")
    rc, _, err = run("report", out, "-o", rep, "--format", "md", "--no-render", "--quiet")
    check(rc == 0, "report runs (%s)" % err.strip()[-200:])
    md = open(os.path.join(rep, "report.md")).read() if rc == 0 else ""
    sec = md[md.find("2.2 Paired effect"):]
    check("Numerical floor (`/summary/floor`)" in sec and "sim.dt = 0.0005 s instead of 0.001 s" in sec,
          "section 2.2 prints the floor")
    n_t, f_t = rows[(1, 1)]
    check("| tipped over |" in sec and ("%d of %d" % (f_t, n_t)) in sec, "the tip-over row shows the device-on floor %d of %d" % (f_t, n_t))
    verdict = [l for l in sec.splitlines() if l.startswith(("| retained |", "| tipped over |", "| arms over allowable |"))
               and ("| no: " in l or "| yes: " in l)]
    check(len(verdict) == 3, "a verdict for each of the three outcomes (%d)" % len(verdict))
    # a file without the floor says so
    rc, _, _ = run("report", half, "-o", rep + "2", "--format", "md", "--no-render", "--quiet")
    md2 = open(os.path.join(rep + "2", "report.md")).read() if rc == 0 else ""
    check("Numerical floor: not measured for this file" in md2, "a file without /summary/floor: the report says so")

    # ---- 2. a trial sensitive by construction
    base = ["-c", "%s/config/freefall-15m.yaml" % src, "--set", "release.height=3", "--set", "release.roll=60"]
    m = []
    for dt in ("0.001", "0.0005"):
        rc, so, err = run("trial", *base, "--set", "sim.dt=" + dt, "--json")
        m.append(max(json.loads(so)["loads"]["arm_root_moment_max"]) if rc == 0 else float("nan"))
    check(abs(m[0] - m[1]) > 1e-3 * max(m), "largest arm-root moment at dt / dt/2: %.4f / %.4f N m" % tuple(m))
    for allow, expect in ((0.5 * (m[0] + m[1]), 1), (10 * max(m), 0)):
        c1 = os.path.join(d, "one.yaml")
        with open(c1, "w") as f:
            f.write("include: %s/config/freefall-15m.yaml\nrelease.height: 3\nrelease.roll: 60\n"
                    "loads.allowable_arm_moment: %.6f\ncampaign:\n  trials: 1\n  paired: false\n  store_timeseries: 0\n"
                    "dispersions: {}\n" % (src, allow))
        o1 = os.path.join(d, "one.h5")
        rc, _, err = run("campaign", "-c", c1, "-o", o1, "--floor", "--quiet", "--force", "--threads", "1")
        check(rc == 0, "one-trial campaign --floor runs (%s)" % err.strip()[-300:])
        r1, _ = floor_rows(o1) if rc == 0 else ({}, {})
        check(r1.get((2, 0)) == (1, expect), "allowable %.3f N m: arms over allowable flips %s (want (1, %d))" %
              (allow, r1.get((2, 0)), expect))

finish("campaign_floor")
