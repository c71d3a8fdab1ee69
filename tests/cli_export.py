#!/usr/bin/env python3
"""cli_export: `droprig export OUT.h5 -o trials.csv` writes the /trials table as CSV
(`#` lines with the units, names, one line per trial) whose numbers read back to the stored
doubles, with code names, split array columns and tip_outcome (outcomes.h's tri-state);
pd.read_csv(f, comment="#") gives numeric dtypes; `-o -` writes standard output; refuses to
overwrite without --force (file untouched) and leaves nothing behind on bad input."""
import csv, io, os, subprocess, sys, shutil
import h5py
import pandas as pd
from drtest import BIN, SRC, check, fails, finish, run, workdir

work = workdir("cli_export", chdir=True)

r = run("campaign", "-c", SRC + "/config/smoke.yaml", "-o", "smoke.h5", "--quiet")
check(r.returncode == 0, "campaign: " + r.stderr[-300:])
r = run("export", "smoke.h5", "-o", "trials.csv")
check(r.returncode == 0, "export: " + r.stderr[-300:])
lines = open("trials.csv").read().splitlines()
check(lines[0].startswith("# droprig export of smoke.h5") and lines[1].startswith("# units:"),
      "two leading comment lines: the file, the units")
units = lines[1][len("# units:"):].split(",")
rows = list(csv.reader(lines[2:]))
names, data = rows[0], rows[1:]
check(len(units) == len(names), "one unit per column: %d vs %d" % (len(units), len(names)))
with h5py.File("smoke.h5", "r") as f:
    t = f["trials"][:]
    colunit = {n.decode(): u.decode() for n, u in zip(f["columns"]["name"], f["columns"]["unit"])}
check(len(data) == len(t) == 20, "one line per trial: %d" % len(data))
check(all(len(x) == len(names) for x in rows), "every line has every column")
check("com_x" in names and "inertia_zz" in names and "com" not in names and "com_0" not in names,
      "array members as their split columns only")
for n, u in zip(names, units):
    want = "-" if n == "tip_outcome" else (colunit[n] or "-")
    check(u == want, "unit of %s: %s vs %s" % (n, u, want))
col = {n: [row[i] for row in data] for i, n in enumerate(names)}
check(set(col["status"]) == {"ok"} and set(col["device"]) == {"off", "on"}, "code columns as names")
check(set(col["cfg_controller_mode"]) == {"off", "roll_pitch"}, "controller modes as names")
for n in ("impact_speed", "fall_time", "com_z", "loads_gear_peak_force", "p_release_roll"):
    same = all(float(a) == float(b) for a, b in zip(col[n], t[n]))
    check(same, "%s reads back to the stored doubles" % n)
check(all(int(a) == b for a, b in zip(col["index"], t["index"])), "index column")
# the tri-state of outcomes.h beside tipped_over: -1 (did not rest) is undetermined, never tipped
names_of = {0: "upright", 1: "tipped", -1: "undetermined"}
check(names.index("tip_outcome") == names.index("tipped_over") + 1, "tip_outcome right after tipped_over")
check(all(names_of[int(a)] == b for a, b in zip(col["tipped_over"], col["tip_outcome"])), "tip_outcome of tipped_over")
# pandas reads numbers: every column but the code names is numeric
df = pd.read_csv("trials.csv", comment="#")
text_cols = {"status", "device", "cfg_controller_mode", "first_contact_part", "orientation_at_impact", "tip_outcome"}
bad = [c for c in df.columns if c not in text_cols and not pd.api.types.is_numeric_dtype(df[c])]
check(not bad, "numeric dtypes with comment='#': " + ", ".join(bad[:5]))
check(len(df) == len(t) and list(df.columns) == names, "pandas sees the same rows and columns")
# -o - writes standard output, byte for byte the file's content
r = run("export", "smoke.h5", "-o", "-")
check(r.returncode == 0 and r.stdout == open("trials.csv").read() and not os.path.exists("-"),
      "-o - writes the CSV to standard output (no file named '-')")

before = open("trials.csv").read()
r = run("export", "smoke.h5", "-o", "trials.csv")
check(r.returncode == 2 and "--force" in r.stderr and open("trials.csv").read() == before,
      "an existing file is refused without --force and untouched")
r = run("export", "smoke.h5", "-o", "trials.csv", "--force")
check(r.returncode == 0 and open("trials.csv").read() == before, "--force replaces it (same content)")
open("not.h5", "w").write("not hdf5\n")
r = run("export", "not.h5", "-o", "bad.csv")
check(r.returncode == 2 and "not.h5" in r.stderr, "bad input: exit 2 naming the file")
check(not os.path.exists("bad.csv") and not os.path.exists("bad.csv.tmp"), "bad input leaves no file")
check(not os.path.exists("trials.csv.tmp"), "no temporary file left")
r = run("export", "--help")
check(r.returncode == 0 and "usage: droprig export" in r.stdout, "export --help")
finish("cli_export")
