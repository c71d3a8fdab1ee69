#!/usr/bin/env python3
"""make_trace.py: a force-plate trace from droprig's own contact history, for droprig fit.

  droprig trial --set release.height=2 --set sim.after_contact=0.3 --impact impact.csv
  tests/data/fit/make_trace.py impact.csv trace.csv --rate 2000 --noise 10 --seed 1

The vertical ground force of `droprig trial --impact` (one row per physics sub-step in contact:
t_s, h_s, fz_N; zero between the rows) is averaged over each sample interval of a plate sampling
at --rate from --start for --duration seconds, Gaussian noise of sd --noise N is added and the
clock is shifted by --offset s (the fit finds the contact, it does not assume it). Writes t_s,force_N.
drop2m_2k.csv here is: --rate 2000 --noise 10 --seed 1 --start 0.56 --duration 0.2 --offset 0.0123."""
import argparse
import bisect
import random

ap = argparse.ArgumentParser()
ap.add_argument("impact")
ap.add_argument("out")
ap.add_argument("--rate", type=float, default=2000.0)
ap.add_argument("--noise", type=float, default=10.0)
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--start", type=float, default=0.56)
ap.add_argument("--duration", type=float, default=0.2)
ap.add_argument("--offset", type=float, default=0.0123)
a = ap.parse_args()
rows = [l.split(",") for l in open(a.impact).read().split("\n")[1:] if l]
seg = sorted((float(r[0]), float(r[1]), float(r[4])) for r in rows)
starts = [s[0] for s in seg]


def integral(lo, hi):
    s = 0.0
    for t, h, f in seg[max(0, bisect.bisect_left(starts, lo) - 1):bisect.bisect_right(starts, hi)]:
        a0, b0 = max(lo, t), min(hi, t + h)
        if b0 > a0:
            s += f * (b0 - a0)
    return s


random.seed(a.seed)
n = int(round(a.duration * a.rate))
with open(a.out, "w") as f:
    f.write("t_s,force_N\n")
    for i in range(n):
        t = a.start + i / a.rate
        lo, hi = t - 0.5 / a.rate, t + 0.5 / a.rate
        f.write("%.6f,%.3f\n" % (t + a.offset, integral(lo, hi) / (hi - lo) + random.gauss(0, a.noise)))
