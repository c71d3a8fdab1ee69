#!/usr/bin/env python3
"""hdf5_pandas: a campaign file read with Debian's python3-h5py and python3-pandas (no droprig
code). `pd.DataFrame(f["trials"][:])` works and gives numeric columns only (format 2: /trials
holds scalar members, the arrays are in /trials_arrays, row for row, equal to the split
columns of /trials); the README's snippet, run as written, gives one DataFrame row per trial
with every enum column by name and the units from /columns; h5dump shows the enum names.
Files of format 1 (arrays inside /trials, as droprig wrote them before; and the oldest ones
without enums or split columns) still read: export gives the same CSV, replay reproduces a
trial bit for bit, report, sensitivity, compare, merge and a journal-less --resume work on
them and give what the format 2 file gives. A damaged pair of tables is bad input (exit 2)."""
import json, os, re, subprocess, sys, shutil
import h5py
import numpy as np
import pandas as pd
from drtest import BIN, SRC, check, fails, finish, workdir

work = workdir("hdf5_pandas", sub="out")
CFG = SRC + "/config/smoke.yaml"


def run(*args):
    return subprocess.run([BIN, *args], cwd=work, capture_output=True, text=True)


r = run("campaign", "-c", CFG, "-o", "out/smoke.h5", "--quiet")
check(r.returncode == 0, "campaign: " + r.stderr[-300:])
os.chdir(work)

# ---- format 2: /trials is a plain table, the arrays beside it
with h5py.File("out/smoke.h5", "r") as f:
    check(int(f.attrs["format_version"]) == 2, "format_version 2")
    df0 = pd.DataFrame(f["trials"][:])  # the one-liner
    t, a = f["trials"][:], f["trials_arrays"][:]
    pos = [int(p) for p in f["trials_arrays"].attrs["positions"]]
    ta_units = [u.decode() if isinstance(u, bytes) else u for u in f["trials_arrays"].attrs["units"]]
    tr_units = [u.decode() if isinstance(u, bytes) else u for u in f["trials"].attrs["units"]]
    colnames = [x.decode() for x in f["columns"]["name"]]
check(len(df0) == 20 and len(df0.columns) == len(t.dtype.names), "pd.DataFrame(/trials): one row per trial, a column per member")
nonnum = [c for c in df0.columns if not pd.api.types.is_numeric_dtype(df0[c])]
check(not nonnum, "every column numeric (int32 codes, float64): %s" % nonnum)
check(all(t.dtype[n].ndim == 0 for n in t.dtype.names), "no array member in /trials")
check(colnames == list(t.dtype.names) and len(tr_units) == len(t.dtype.names), "/columns and units: one per /trials member, in order")
check(a.dtype.names[0] == "index" and (a["index"] == t["index"]).all(), "/trials_arrays: index first, row for row with /trials")
check(len(pos) == len(a.dtype.names) == len(ta_units) and pos[0] == 0, "positions and units: one per /trials_arrays member")
xyz = "xyz"
def split_names(n, k):
    if k == 3: return [n + "_" + c for c in xyz]
    if k == 9: return [n + "_" + r + c for r in xyz for c in xyz]
    return ["%s_%d" % (n, i) for i in range(k)]
for n in ("com", "inertia", "loads_arm_root_moment_max", "loads_total_impulse"):
    check(n in a.dtype.names, "array %s in /trials_arrays" % n)
for n in a.dtype.names[1:]:
    k = a.dtype[n].shape[0] if a.dtype[n].ndim else 1
    check(k > 1, "%s is an array" % n)
    for i, s in enumerate(split_names(n, k)):
        same = s in t.dtype.names and np.array_equal(a[n][:, i], t[s], equal_nan=True)
        check(same, "/trials_arrays %s[%d] equals the split column %s" % (n, i, s))
check(abs(t["loads_total_impulse_z"].mean()) > 1.0 and abs(a["loads_total_impulse"][:, 2].mean()) > 1.0,
      "the arrays carry the values (not zeros)")
check((df0["inertia_yz"].values == a["inertia"][:, 5]).all(), "inertia is row-major: element 5 is yz")

# ---- the README's snippet, run as written
readme = open(os.path.join(SRC, "README.md")).read()
m = re.search(r"<!-- pandas-snippet -->\n```python\n(.*?)```", readme, re.S)
check(m is not None, "README has the snippet")
snippet = m.group(1) if m else ""
check(4 <= len(snippet.strip().splitlines()) <= 9, "the snippet is short")
ns = {}
exec(compile(snippet, "README.md snippet", "exec"), ns)
df, units, t = ns["df"], ns["units"], ns["t"]
check(len(df) == 20, "one row per trial: %d" % len(df))
for c in ("com_x", "com_y", "com_z", "inertia_xx", "inertia_yz", "inertia_zz", "loads_arm_root_moment_max_0",
          "loads_arm_root_moment_max_3", "loads_total_impulse_x", "loads_total_impulse_z", "cfg_release_height"):
    check(c in df.columns, "column %s" % c)
enums = [n for n in t.dtype.names if h5py.check_enum_dtype(t.dtype[n])]
check(set(enums) >= {"status", "device", "cfg_controller_mode", "first_contact_part", "orientation_at_impact"},
      "the code columns are enums: %s" % enums)
for n in enums:
    names = set(h5py.check_enum_dtype(t.dtype[n]))
    check(n in df.columns and set(df[n]) <= names, "the snippet maps %s to names: %s" % (n, set(df[n]) if n in df.columns else "-"))
check(set(df["status"]) == {"ok"}, "status names from the enum: %s" % set(df["status"]))
for c, names in (("device", {"off", "on"}), ("first_contact_part", {"hub", "arm", "motor", "gear", "stage", "prop", "none"}),
                 ("orientation_at_impact", {"none", "upright", "side", "inverted"}),
                 ("cfg_controller_mode", {"off", "center", "roll_only", "roll_pitch"})):
    # the names a script relies on are there (a part class added to rig.h adds a name)
    e = h5py.check_enum_dtype(t.dtype[c])
    check(e is not None and names <= set(e) and (c == "first_contact_part" or set(e) == names),
          "%s is an enum with names %s" % (c, e))
check(units.get("cfg_release_height") == "m" and units.get("impact_speed") == "m/s", "units from /columns")
dump = subprocess.run(["h5dump", "-H", "out/smoke.h5"], capture_output=True, text=True).stdout
check(re.search(r'"no_contact"\s+2;', dump) is not None, "h5dump shows the status names")
check('DATASET "trials_arrays"' in dump and "H5T_ARRAY { [9] H5T_IEEE_F64LE }" in dump, "h5dump shows /trials_arrays")


# ---- format 1 files, made from the format 2 file with h5py
def format1(dst, split=True, enums=True, rows=None, complete=None):
    """/trials with the array members back at their positions (split: keep the split columns;
    enums: keep the enum types, else plain int32; rows: a subset of the rows), no
    /trials_arrays, format_version 1"""
    with h5py.File("out/smoke.h5", "r") as f, h5py.File(dst, "w") as g:
        for k, v in f.attrs.items():
            g.attrs[k] = v
        g.attrs.modify("format_version", np.int32(1))
        if complete is not None:
            g.attrs.modify("complete", np.int64(complete))
        tr, ar = f["trials"][:], f["trials_arrays"][:]
        p = [int(x) for x in f["trials_arrays"].attrs["positions"]]
        un = {"t": list(f["trials"].attrs["units"]), "a": list(f["trials_arrays"].attrs["units"])}
        dc = {"t": list(f["trials"].attrs["docs"]), "a": list(f["trials_arrays"].attrs["docs"])}
        order = [None] * (len(tr.dtype.names) + len(ar.dtype.names) - 1)
        for i, n in enumerate(ar.dtype.names[1:], 1):
            order[p[i]] = ("a", n, i)
        it = iter(enumerate(tr.dtype.names))
        order = [o or ("t",) + tuple(reversed(next(it))) for o in order]
        splits = {s for n in ar.dtype.names[1:] for s in split_names(n, ar.dtype[n].shape[0])}
        order = [o for o in order if split or o[1] not in splits]
        def dt(o):
            d = (tr if o[0] == "t" else ar).dtype[o[1]]
            return np.int32 if (not enums and h5py.check_enum_dtype(d)) else d
        old = np.zeros(len(tr), np.dtype([(o[1], dt(o)) for o in order]))
        for o in order:
            old[o[1]] = (tr if o[0] == "t" else ar)[o[1]]
        if rows is not None:
            old = old[rows]
        d = g.create_dataset("trials", data=old, maxshape=(None,), chunks=True)
        d.attrs["units"] = [un[o[0]][o[2]] for o in order]
        d.attrs["docs"] = [dc[o[0]][o[2]] for o in order]
        if split and enums:  # /columns as format 1 wrote it: one row per member
            s = h5py.string_dtype()
            c = np.array([(o[1], un[o[0]][o[2]], dc[o[0]][o[2]]) for o in order],
                         dtype=[("name", s), ("unit", s), ("doc", s)])
            g.create_dataset("columns", data=c)
        for grp in ("summary", "timeseries"):
            if grp in f and (grp != "summary" or complete is None):
                f.copy(grp, g)
    return old


old = format1("out/old.h5")
with h5py.File("out/old.h5", "r") as g:
    check("trials_arrays" not in g and g["trials"].dtype["com"].shape == (3,), "format 1: the arrays in /trials")

# export: the same CSV from both layouts
for name in ("smoke", "old"):
    r = run("export", "out/%s.h5" % name, "-o", "out/%s.csv" % name)
    check(r.returncode == 0, "export of %s.h5: %s" % (name, r.stderr[-300:]))
def body(path):  # the CSV after export's first comment line, which names the input file
    return open(path).read().split("\n", 1)[1]


check(os.path.exists("out/old.csv") and body("out/old.csv") == body("out/smoke.csv"),
      "export: format 1 and format 2 give the same CSV")
# replay: bit for bit from both
for name in ("smoke", "old"):
    r = run("replay", "out/%s.h5" % name, "--trial", "3")
    check(r.returncode == 0 and "bit for bit" in r.stderr, "replay of %s.h5: %s" % (name, r.stderr[-300:]))
# report: the same trials.csv
for name in ("smoke", "old"):
    r = run("report", "out/%s.h5" % name, "-o", "rep_" + name, "--no-render", "--quiet")
    check(r.returncode == 0, "report of %s.h5: %s" % (name, r.stderr[-300:]))
if os.path.exists("rep_old/trials.csv") and os.path.exists("rep_smoke/trials.csv"):
    check(open("rep_old/trials.csv").read() == open("rep_smoke/trials.csv").read(), "report: the same trials.csv")
    md = open("rep_old/report.md").read()
    check("| 15 m | device off (off) | 5 | 5 |" in md, "format 1: the summary counts per height and group")
# sensitivity: the same JSON but for the file name
js = {}
for name in ("smoke", "old"):
    r = run("sensitivity", "out/%s.h5" % name, "--json")
    check(r.returncode == 0, "sensitivity of %s.h5: %s" % (name, r.stderr[-300:]))
    js[name] = r.stdout.replace("out/%s.h5" % name, "FILE")
check(js["smoke"] == js["old"] and len(js["old"]) > 100, "sensitivity: the same JSON from both layouts")
# compare: format 1 against format 2
r = run("compare", "out/old.h5", "out/smoke.h5", "-o", "cmp")
check(r.returncode == 0, "compare format 1 with format 2: " + r.stderr[-300:])
# merge of a format 1 shard, and a journal-less --resume of a format 1 checkpoint: format 2,
# the table of the uninterrupted run
def same_tables(path, what):
    with h5py.File("out/smoke.h5", "r") as f, h5py.File(path, "r") as g:
        check(int(g.attrs["format_version"]) == 2, "%s: format_version 2" % what)
        for ds in ("trials", "trials_arrays"):
            ok = ds in g and g[ds].dtype == f[ds].dtype and g[ds][:].tobytes() == f[ds][:].tobytes()
            check(ok, "%s: /%s byte for byte as the uninterrupted run's" % (what, ds))
r = run("merge", "out/old.h5", "-o", "out/merged.h5")
check(r.returncode == 0, "merge of a format 1 file: " + r.stderr[-300:])
if r.returncode == 0:
    same_tables("out/merged.h5", "merge")
keep = [i for i in range(20) if i % 3 != 1]
format1("out/part.h5", rows=keep, complete=0)
r = run("campaign", "-c", CFG, "-o", "out/part.h5", "--resume", "--quiet")
check(r.returncode == 0, "--resume of a format 1 checkpoint: " + r.stderr[-300:])
if r.returncode == 0:
    same_tables("out/part.h5", "resume")

# a damaged pair of tables (an index that differs between /trials and /trials_arrays) is bad
# input for every command: exit 2 naming the file, nothing written
shutil.copy("out/smoke.h5", "out/damaged.h5")
with h5py.File("out/damaged.h5", "r+") as g:
    ar = g["trials_arrays"][:]
    ar["index"][4] = 17
    g["trials_arrays"][...] = ar
for args in (("export", "out/damaged.h5", "-o", "out/damaged.csv"), ("replay", "out/damaged.h5", "--trial", "3"),
             ("report", "out/damaged.h5", "-o", "rep_damaged", "--no-render", "--quiet"),
             ("sensitivity", "out/damaged.h5"), ("merge", "out/damaged.h5", "-o", "out/dmerged.h5")):
    r = run(*args)
    check(r.returncode == 2 and "out/damaged.h5" in r.stderr and "index" in r.stderr,
          "%s of a damaged pair: exit 2 naming the file (%d: %s)" % (args[0], r.returncode, r.stderr.strip()[-200:]))
check(not os.path.exists("out/damaged.csv") and not os.path.exists("rep_damaged") and not os.path.exists("out/dmerged.h5"),
      "a damaged pair: nothing written")

# the oldest files (before the enums and the split columns: plain int32 codes, arrays only,
# no /columns) still read: report and replay work on them
format1("out/oldest.h5", split=False, enums=False)
check(h5py.check_enum_dtype(h5py.File("out/oldest.h5", "r")["trials"].dtype["status"]) is None, "oldest file: plain ints")
r = run("report", "out/oldest.h5", "-o", "oldest_report", "--no-render")
check(r.returncode == 0, "report of an oldest-layout file: " + r.stderr[-300:])
if r.returncode == 0:
    md = open("oldest_report/report.md").read()
    check("| 15 m | device off (off) | 5 | 5 |" in md, "oldest file: the summary counts per height and group")
    csv = open("oldest_report/trials.csv").readline()
    check(",status," in csv and ",first_contact_part," in csv, "oldest file: trials.csv keeps the code columns")
r = run("replay", "out/oldest.h5", "--trial", "3")
check(r.returncode == 0 and "bit for bit" in r.stderr, "replay of an oldest-layout file: " + r.stderr[-300:])

# tip-over: a file with the result fields tipped_over and rested (0/1) gets them counted per
# release height and device group in the summary, and named in the conclusion
with h5py.File("out/smoke.h5", "r") as f, h5py.File("out/tip.h5", "w") as g:
    for k, v in f.attrs.items():
        g.attrs[k] = v
    tr = f["trials"][:]
    extra = [(n, "<i4") for n in ("tipped_over", "rested") if n not in tr.dtype.names]
    dt = np.dtype([(n, tr.dtype[n]) for n in tr.dtype.names] + extra)
    new = np.zeros(len(tr), dt)
    for n in tr.dtype.names:
        new[n] = tr[n]
    new["tipped_over"] = [(i % 3 == 0) for i in tr["index"]]
    new["rested"] = 1
    g.create_dataset("trials", data=new, maxshape=(None,), chunks=True)
    for grp in ("trials_arrays", "summary", "timeseries"):
        f.copy(grp, g)
r = run("report", "out/tip.h5", "-o", "tip_report", "--no-render")
check(r.returncode == 0, "report with tipped_over: " + r.stderr[-300:])
if r.returncode == 0:
    md = open("tip_report/report.md").read()
    summary = md[md.find("## Summary"):md.find("## 1.")]
    tot = {}
    for h in (15, 25):
        for dev, lab in ((0, "device off (off)"), (1, "device on (roll_pitch)")):
            sel = (new["cfg_release_height"] == h) & (new["device"] == dev) & (new["status"] == 0)
            k, n = int(new["tipped_over"][sel].sum()), int(sel.sum())
            tot.setdefault(dev, [0, 0])
            tot[dev][0] += k
            tot[dev][1] += n
            check(re.search(r"\| %d m \| %s \| %d \| \d+ \| [^|]+ \| %d of %d \| [0-9.]+ %% \(" % (h, re.escape(lab), n, k, n),
                            summary) is not None, "tip-over of %d m, %s: %d of %d" % (h, lab, k, n))
    want = "tip-over after the bounce is %.2f %% off vs %.2f %% on" % (100.0 * tot[0][0] / tot[0][1], 100.0 * tot[1][0] / tot[1][1])
    check(want in summary, "the conclusion names the tip-over: " + want)
    check("Tip-over is not reported" not in summary, "no missing-column sentence")
check(os.path.exists("rep_smoke/trials.csv") and ",status," in open("rep_smoke/trials.csv").readline(),
      "enum columns are in trials.csv")
finish("hdf5_pandas")
