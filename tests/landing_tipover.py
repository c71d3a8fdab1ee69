#!/usr/bin/env python3
"""landing_tipover: landing detection and the device after touchdown, on a paired campaign
of the paper's free fall (15 and 25 m, 2-3 deg perturbations): every device-on trial sees its
touchdown within a few ms of first contact, and device-on does not tip over more often than
device-off (exact one-sided McNemar on the discordant pairs, p > 0.05)."""
import math, os, tempfile

import h5py

import drtest
from drtest import BIN as exe, SRC as src, check, finish

drtest.SAY_OK = True  # the measured numbers are in the checks' texts


with tempfile.TemporaryDirectory() as d:
    cfg = os.path.join(d, "land.yaml")
    with open(cfg, "w") as f:
        f.write("include: %s/config/paper-table3.yaml\ncampaign:\n  trials: 60\n  store_timeseries: 0\n" % src)
    out = os.path.join(d, "land.h5")
    r = drtest.run("campaign", "-c", cfg, "-o", out, "--quiet")
    check(r.returncode == 0, "campaign runs (%s)" % r.stderr.strip()[-200:])
    t = h5py.File(out, "r")["trials"][:]
    on = t["device"] == 1
    check(all(t["landing_detected"][on] == 1), "every device-on trial detected its touchdown")
    lag = t["landing_time"][on] - t["fall_time"][on]
    check(lag.min() >= 0 and lag.max() < 0.01, "detected 0..10 ms after first contact (IMU latency 2 ms): %.4f..%.4f s"
          % (lag.min(), lag.max()))
    check(all(t["landing_detected"][~on] == 0), "device-off trials have no firmware running")
    pairs = {}
    for row in t:
        pairs.setdefault(int(row["draw"]), {})[int(row["device"])] = int(row["tipped_over"])
    b = sum(1 for v in pairs.values() if v.get(0) == 1 and v.get(1) == 0)  # off only
    c = sum(1 for v in pairs.values() if v.get(0) == 0 and v.get(1) == 1)  # on only
    n = b + c
    # one-sided exact p of c or more "on only" tip-overs out of n discordant pairs
    p = sum(math.comb(n, k) for k in range(c, n + 1)) / 2 ** n if n else 1.0
    tip_off = sum(1 for v in pairs.values() if v.get(0) == 1)
    tip_on = sum(1 for v in pairs.values() if v.get(1) == 1)
    print("tip-over off %d, on %d of %d pairs; b = %d, c = %d, one-sided McNemar p = %.3f" % (tip_off, tip_on, len(pairs), b, c, p))
    check(p > 0.05, "device-on does not tip over significantly more often than device-off")

finish("landing_tipover")
