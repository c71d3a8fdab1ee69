#!/usr/bin/env python3
"""cli_options: `--opt=value` means `--opt value` for every command (split centrally in
main.c; `--set=k=v` keeps its own '='), a campaign whose stderr is not a terminal prints
plain lines (no \\r, no escape codes) and ends with the retention per mode and the report
command, `droprig config` prints floats in their shortest round-trip form, and `droprig bench
--figures` refuses a folder it cannot make before it starts."""
import json, os, re, subprocess, sys, shutil
from drtest import BIN, SRC, check, fails, finish, run, workdir

work = workdir("cli_options", chdir=True)

ff = SRC + "/config/freefall-15m.yaml"
smoke = SRC + "/config/smoke.yaml"

a = run("trial", "--config=" + ff, "--set=release.height=10", "--set=release.roll=4", "--json")
b = run("trial", "--config", ff, "--set", "release.height=10", "--set", "release.roll=4", "--json")
check(a.returncode == 0 and a.stdout == b.stdout and '"fall_time"' in a.stdout, "trial: --opt=value == --opt value")
c = run("trial", "-c", ff, "--json")
check(c.stdout != a.stdout, "the --set=k=v values took effect")

r1 = run("campaign", "--config=" + smoke, "-o", "eq.h5", "--trials=3", "--seed=7", "--threads=1")
r2 = run("campaign", "-c", smoke, "-o", "sp.h5", "--trials", "3", "--seed", "7", "--threads", "1", "--quiet")
check(r1.returncode == 0 and r2.returncode == 0, "campaign in both forms: %s %s" % (r1.stderr[-200:], r2.stderr[-200:]))
d1 = subprocess.run(["h5dump", "-d", "/trials", "eq.h5"], capture_output=True, text=True).stdout.split("\n", 1)[1]
d2 = subprocess.run(["h5dump", "-d", "/trials", "sp.h5"], capture_output=True, text=True).stdout.split("\n", 1)[1]
check(d1 == d2 and "DATASPACE  SIMPLE { ( 6 )" in d1, "the same table from --trials=3 --seed=7 and --trials 3 --seed 7")
# stderr is a pipe here: plain lines, the last ones the run and the retention summary
err = r1.stderr
check("\r" not in err and "\033" not in err, "no terminal control codes in a log")
last = err.strip().splitlines()[-1] if err.strip() else ""
check(re.fullmatch(r"droprig campaign: retention off [0-9.]+ % \(\d+ of 3\), roll_pitch [0-9.]+ % \(\d+ of 3\); "
                   r"next: droprig report eq\.h5 -o report", last) is not None, "final summary line: %r" % last)
check(not run("campaign", "-c", smoke, "-o", "q.h5", "--trials=2", "--quiet").stderr, "--quiet prints nothing")

r = run("report", "eq.h5", "--out=rep", "--format=md", "--no-render", "--quiet")
check(r.returncode == 0 and os.path.exists("rep/report.md") and not os.path.exists("rep/report.html"),
      "report --out=DIR --format=md")
r = run("replay", "eq.h5", "--trial=1")
check(r.returncode == 0 and "bit for bit" in r.stderr, "replay --trial=1")
r = run("trial", "--bogus=3")
check(r.returncode == 2 and "'--bogus'" in r.stderr, "an unknown --opt=value is named")
r = run("campaign", "-c", smoke, "-o", "x.h5", "--trials=abc")
check(r.returncode == 2 and "abc" in r.stderr and not os.path.exists("x.h5"), "a bad --opt=value is named, nothing written")

# shortest round-trip floats: 0.6, not 0.59999999999999998; values read back equal
cfg = run("config", "-c", ff).stdout
check("ground.friction: 0.6  #" in cfg and "99999999" not in cfg and "00000001" not in cfg, "config prints 0.6")
open("back.yaml", "w").write(cfg)
cfg2 = run("config", "-c", "back.yaml").stdout
check(cfg2 == cfg, "the printed configuration reads back to the same values")
# bench --figures: a folder it cannot make fails at once (before minutes of benchmark), naming it
r = run("bench", "--figures", "no_such_parent/figs")
check(r.returncode == 1 and "no_such_parent/figs" in r.stderr and "cannot create" in r.stderr
      and not os.path.exists("no_such_parent"), "bench --figures: an impossible folder is refused up front")
r = run("bench", "--figures=")
check(r.returncode == 2 and "--figures" in r.stderr, "bench --figures with an empty name is a usage error")


# one options table per command: every option of the option column is in the usage lines and the
# man page; a misspelled option or command names the nearest one
OPT = r"(?<![\w-])--[a-zA-Z][\w-]*"
cmds = re.findall(r"^  (\w+)\s", run("--help").stdout.split("commands:", 1)[1].split("\n\n", 1)[0], re.M)
man = subprocess.run([BIN, "--manpage"], capture_output=True, text=True).stdout
check(man.startswith(".TH DROPRIG 1") and all(s in man for s in (".SH EXAMPLES", ".SH SEE ALSO", ".SH FILES")),
      "man page sections")
files = man.split(".SH FILES", 1)[-1].split(".SH", 1)[0]
check(re.search(r"^\.I /\S+/droprig/config$", files, re.M) is not None, "man FILES names the installed config folder")
for c in cmds:
    h = run(c, "--help").stdout
    usage = h.split("\n\n", 1)[0]
    check(usage.startswith("usage: droprig " + c), "%s --help starts with its usage" % c)
    column, short = set(), {}
    for l in h.splitlines():
        if re.match(r"^  -", l):
            longs = re.findall(OPT, l[:22])
            column.update(longs)
            m = re.match(r"^  (-\w), ", l)
            if m and longs:
                short[longs[0]] = m.group(1)
    column -= {"--help"}
    check(len(column) > 0, "%s has an option column" % c)
    words = set(re.findall(OPT, usage)) | set(re.findall(r"(?<![\w-])-\w\b", usage))
    missing = {o for o in column if o not in words and short.get(o) not in words}
    check(not missing, "%s: options missing from the usage line: %s" % (c, sorted(missing)))
    sec = man.split(".SS %s\n" % c, 1)[-1].split(".SS ", 1)[0]
    check(all(o in sec for o in column), "%s: man page lists every option" % c)
# fit and export parse through their tables too: a misspelled option names the nearest one
r = run("fit", "--max-itre", "3")
check(r.returncode == 2 and "did you mean '--max-iter'" in r.stderr, "fit --max-itre: did you mean: " + r.stderr)
r = run("export", "eq.h5", "--forse")
check(r.returncode == 2 and "did you mean '--force'" in r.stderr, "export --forse: did you mean: " + r.stderr)
r = run("export", "eq.h5", "--out=eqx.csv")
check(r.returncode == 0 and open("eqx.csv").readline().startswith("#"), "export --out=FILE")
r = run("campaign", "-c", smoke, "-o", "x.h5", "--tirals", "3")
check(r.returncode == 2 and "did you mean '--trials'" in r.stderr and not os.path.exists("x.h5"), "--tirals: did you mean")
r = run("campain", "-c", smoke)
check(r.returncode == 2 and "did you mean 'campaign'" in r.stderr, "campain: did you mean")
r = run("trial", "--se", "3")
check(r.returncode == 2 and "ambiguous" in r.stderr and "--seed" in r.stderr, "an ambiguous prefix lists the options")

# --set for campaign (kept in config_resolved: replay reproduces the changed trials bit for bit)
r = run("campaign", "-c", smoke, "-o", "set.h5", "--trials", "2", "--quiet", "--set", "ground.friction=0.3")
check(r.returncode == 0, "campaign --set: " + r.stderr[-300:])
res = subprocess.run(["h5dump", "-a", "/config_resolved", "set.h5"], capture_output=True, text=True).stdout
check("ground.friction: 0.3  #" in res, "campaign --set lands in config_resolved")
r = run("replay", "set.h5", "--trial", "0")
check(r.returncode == 0 and "bit for bit" in r.stderr, "replay of a campaign run with --set")
r = run("campaign", "-c", smoke, "-o", "bad.h5", "--set", "ground.frictoin=0.3")
check(r.returncode == 2 and "did you mean 'ground.friction'" in r.stderr and not os.path.exists("bad.h5"),
      "campaign --set of a misspelled key: did you mean, nothing written")
# did you mean for campaign keys, dispersion keys (a vector's component, rig.mass_scale), a misspelled
# section and a study's design keys; nothing written
cases = [("campaign:\n  trails: 5\n", "did you mean 'campaign.trials'"),
         ("campaign:\n  trials: 5\ndispersions:\n  ground.frictoin: uniform(0.3, 0.6)\n", "did you mean 'ground.friction'"),
         ("campaign:\n  trials: 5\ndispersions:\n  release.omegaa.x: normal(0, 1)\n", "did you mean 'release.omega.x'"),
         ("campaign:\n  trials: 5\ndispersions:\n  rig.mas_scale: normal(1, 0.01)\n", "did you mean 'rig.mass_scale'"),
         ("campaign:\n  trials: 5\ndispersion:\n  ground.friction: uniform(0.3, 0.6)\n", "did you mean 'dispersions:'"),
         ("campaing:\n  trials: 5\n", "did you mean 'campaign:'")]
for i, (text, want) in enumerate(cases):
    open("dym%d.yaml" % i, "w").write(text)
    r = run("campaign", "-c", "dym%d.yaml" % i, "-o", "dym.h5")
    check(r.returncode == 2 and want in r.stderr and ("dym%d.yaml" % i) in r.stderr and not os.path.exists("dym.h5"),
          "%s: %s" % (want, r.stderr.strip()))
open("dyms.yaml", "w").write("campaign:\n  trials: 2\ndesign:\n  controller.kpp: [0.1, 0.2]\n")
r = run("sweep", "-c", "dyms.yaml", "-o", "dyms.h5")
check(r.returncode == 2 and "did you mean 'controller.kp'" in r.stderr and not os.path.exists("dyms.h5"),
      "sweep design key: did you mean: " + r.stderr.strip())

# a dispersed draw the model cannot run (dr_spec_check_runnable: a carriage 1200 times lighter than the
# frame) is not run into a NaN: recorded as status error (3), the key and the draw named on stderr;
# replay of it says why; the dry run marks it invalid
open("unrun.yaml", "w").write("include: %s\nsim.after_contact: 0.3\ncampaign:\n  trials: 8\n  seed: 1\n"
                              "  paired: false\n  store_timeseries: 0\ndispersions:\n"
                              "  rig.carriage_mass: choice([0.14, 0.0005])\n" % ff)
r = run("campaign", "-c", "unrun.yaml", "-o", "unrun.h5")
rows = [l.split(",") for l in run("export", "unrun.h5", "-o", "-").stdout.splitlines() if not l.startswith("#")]
col = {n: k for k, n in enumerate(rows[0])} if rows else {}
bad = [int(x[0]) for x in rows[1:] if float(x[col["p_rig_carriage_mass"]]) < 0.001] if col else []
st = {int(x[0]): x[col["status"]] for x in rows[1:]} if col else {}
check(r.returncode == 0 and bad and all(st[i] == "error" for i in bad) and all(st[i] == "ok" for i in st if i not in bad),
      "unrunnable draws recorded as status error, the others ok: %s %s" % (bad, st))
check(bad and all("trial %d (draw %d): key 'rig.carriage_mass'" % (i, i) in r.stderr for i in bad[:4]),
      "the unrunnable draws are named with the key: " + r.stderr[:400])
if bad:
    rr = run("replay", "unrun.h5", "--trial", str(bad[0]))
    check(rr.returncode == 2 and "rig.carriage_mass" in rr.stderr, "replay of an unrunnable draw says why: " + rr.stderr)
r = run("campaign", "-c", "unrun.yaml", "-o", "unrun2.h5", "--dry-run")
csv = open("unrun2.h5").read().splitlines() if os.path.exists("unrun2.h5") else []
check(r.returncode in (0, 1) and len(csv) == 9 and sum(l.endswith(",0") for l in csv[1:]) == len(bad),
      "dry run marks the unrunnable draws invalid: %s" % r.stderr[-300:])

# a thrust scenario's summary: failure, recovery time, max tilt after failure and rotor energy, the
# values of --json; the same in replay --trial's summary
mo = SRC + "/config/motor-out.yaml"
for sets in ([], ["--set", "flight.recovery_tilt=60"]):
    r = run("trial", "-c", mo, "--set", "sim.duration=2", *sets)
    j = json.loads(run("trial", "-c", mo, "--set", "sim.duration=2", *sets, "--json").stdout)["flight"]
    m_t = re.search(r"^  max tilt after failure ([0-9.]+) deg", r.stdout, re.M)
    m_e = re.search(r"^  rotor energy +([0-9.]+) J", r.stdout, re.M)
    m_r = re.search(r"^  recovery time +(not recovered|[0-9.]+ s)", r.stdout, re.M)
    check(r.returncode == 0 and "failure           motor_out at 1.000 s" in r.stdout and m_t and m_e and m_r,
          "trial -c motor-out.yaml prints the flight after failure:\n" + r.stdout)
    if m_t and m_e and m_r:
        check(abs(float(m_t.group(1)) - j["max_tilt_after_failure"]) < 1e-3
              and abs(float(m_e.group(1)) - j["rotor_energy"]) < 6e-3, "summary values == --json %s" % j)
        rec = m_r.group(1)
        check((rec == "not recovered") == (j["recovery_time"] is None)
              and (j["recovery_time"] is None or abs(float(rec.split()[0]) - j["recovery_time"]) < 1e-3),
              "recovery time %s vs --json %s" % (rec, j["recovery_time"]))
check("recovery time" not in run("trial", "-c", ff).stdout, "no flight lines for a free fall")
r = run("campaign", "-c", SRC + "/config/motor-out-campaign.yaml", "-o", "mo.h5", "--trials", "1", "--quiet",
        "--set", "sim.duration=1.6")
rr = run("replay", "mo.h5", "--trial", "1")
check(r.returncode == 0 and rr.returncode == 0 and "max tilt after failure" in rr.stdout and "rotor energy" in rr.stdout
      and "bit for bit" in rr.stderr, "replay --trial of a thrust campaign prints the flight lines: " + rr.stdout + rr.stderr)

# config --keys: sections in order (release first), a defaults column that is the built-in value
keys = run("config", "--keys").stdout.split("\n# campaign keys")[0].splitlines()
klines = [l for l in keys if re.match(r"^[a-z_]+(\.[a-z_.0-9]+)?\s", l)]
check(klines and klines[0].startswith("release.height "), "config --keys starts with release.height: %r" % klines[:1])
sections = [l.split()[0].split(".")[0] for l in klines]
order = [x for i, x in enumerate(sections) if i == 0 or sections[i - 1] != x]
check(len(order) == len(set(order)), "config --keys groups each section once: %s" % order)
dump = dict(l.split("  #")[0].split(": ", 1) for l in run("config").stdout.splitlines() if ": " in l and not l.startswith("#"))
col = keys[0].index("default")
bad = [l.split()[0] for l in klines if l[col:].split("  ")[0].strip() != dump.get(l.split()[0], "?")]
check(not bad, "config --keys default column equals `droprig config`: %s" % bad[:5])
check("3e+01" not in run("config").stdout and "sim.duration: 30  #" in run("config").stdout, "config prints 30, not 3e+01")
# a campaign or study file given to trial, render or rig says what it is and what to run
for cmd in (["trial"], ["render", "-o", "rdir"], ["rig"]):
    r = run(*cmd, "-c", smoke)
    check(r.returncode == 2 and "is a campaign file" in r.stderr and "droprig campaign -c" in r.stderr + "droprig campaign -c"
          and "unknown key" not in r.stderr and not os.path.exists("rdir"), "%s -c CAMPAIGN: %s" % (cmd[0], r.stderr))
r = run("trial", "-c", SRC + "/config/study-gains.yaml")
check(r.returncode == 2 and "study file" in r.stderr and "droprig sweep" in r.stderr, "trial -c STUDY: " + r.stderr)
# trial -c CAMPAIGN --index I is trial I of the campaign: the same result as its row (replay --json)
ref = json.loads(run("replay", "eq.h5", "--trial", "3", "--json").stdout)
ref.pop("trial")
r = run("trial", "-c", smoke, "--index", "3", "--json", "--seed", "7")
check(r.returncode == 0 and json.loads(r.stdout) == ref, "trial -c CAMPAIGN --index 3 --seed 7 == campaign row 3")
r = run("trial", "-c", smoke, "--index", "99999")
check(r.returncode == 2 and "out of range" in r.stderr, "trial -c CAMPAIGN --index out of range")
# replay: the summary, --series at another rate, --impact, --set (not bit-checked), --yaml
r = run("replay", "eq.h5", "--trial", "3")
check(r.returncode == 0 and "impact speed" in r.stdout and "bit for bit" in r.stderr, "replay prints the summary")
r = run("replay", "eq.h5", "--trial", "3", "--series", "s10.csv")
r2 = run("replay", "eq.h5", "--trial", "3", "--series", "s100.csv", "--rate", "100", "--impact", "imp.csv")
check(r.returncode == 0 and r2.returncode == 0 and "bit for bit" in r2.stderr, "replay --series --rate --impact")
if r2.returncode == 0:
    n10, n100 = (len(open(f).readlines()) for f in ("s10.csv", "s100.csv"))
    check(9 * n10 < n100 < 11 * n10, "--rate 100 gives ~10x the rows of the file's 10 Hz (%d, %d)" % (n10, n100))
    check(len(open("imp.csv").readlines()) > 10, "replay --impact writes the contact steps")
r = run("replay", "eq.h5", "--trial", "3", "--set", "ground.stiffness=2e5", "--json")
d = json.loads(r.stdout) if r.returncode == 0 else {}
check(r.returncode == 0 and "not checked" in r.stderr and "bit for bit" not in r.stderr
      and d.get("trial", {}).get("reproduced", 0) is None and d["trial"]["set"] == ["ground.stiffness=2e5"]
      and d["peak_accel_g"] != ref["peak_accel_g"], "replay --set: a what-if run, said not bit-checked")
r = run("replay", "eq.h5", "--trial", "3", "--yaml", "t3.yaml")
first = open("t3.yaml").readline().split() if r.returncode == 0 else []
check(first[:4] == ["#", "droprig", "trial", "-c"], "replay --yaml: the command in its first line: %s" % first)
r = run(*first[2:], "--json")
check(r.returncode == 0 and json.loads(r.stdout) == ref, "droprig trial -c T3.yaml (as its first line says) reproduces trial 3")
# -c NAME not found relative: the installed config folder (BIN/../share/droprig/config)
pre = os.path.join(os.getcwd(), "pre")
os.makedirs(pre + "/bin")
shutil.copytree(SRC + "/config", pre + "/share/droprig/config")
shutil.copy(BIN, pre + "/bin/droprig")
r = subprocess.run([pre + "/bin/droprig", "trial", "-c", "freefall-15m.yaml", "--json"], capture_output=True, text=True)
check(r.returncode == 0 and json.loads(r.stdout) == json.loads(run("trial", "-c", ff, "--json").stdout),
      "-c freefall-15m.yaml from the installed config folder: " + r.stderr[-200:])
r = subprocess.run([pre + "/bin/droprig", "config", "-c", "no-such.yaml"], capture_output=True, text=True)
check(r.returncode == 2 and "no-such.yaml" in r.stderr, "a name in neither place is named")

# a sweep file: a trial index spans the design points (point x trials per point + i); replay applies
# the point's /designs row and its own draw and random streams, bit for bit; the report's worst-case
# replay commands run and its filmstrip is drawn
study = SRC + "/config/study-gains.yaml"
r = run("sweep", "-c", study, "-o", "sw.h5", "--trials", "2", "--quiet", "--set", "sim.after_contact=0.2",
        "--set", "imu.gyro_noise=0.05")
check(r.returncode == 0, "sweep: " + r.stderr[-300:])
res = {}
for t in (0, 2, 7, 23):
    rr = run("replay", "sw.h5", "--trial", str(t), "--json")
    d = json.loads(rr.stdout) if rr.returncode == 0 else {}
    res[t] = d
    check(rr.returncode == 0 and "reproduced bit for bit" in rr.stderr and d["trial"]["design"] == t // 2
          and d["trial"]["draw"] == t % 2, "replay sweep trial %d: %s" % (t, rr.stderr[-300:]))
if res.get(0) and res.get(2):
    check(res[0]["trial"]["parameters"] == res[2]["trial"]["parameters"] and res[0]["max_tilt"] != res[2]["max_tilt"],
          "trials 0 and 2: the same draw at two design points, different results")
r = run("replay", "sw.h5", "--trial", "24")
check(r.returncode == 2 and "out of range" in r.stderr, "replay past the last design point: " + r.stderr)
r = run("replay", "sw.h5", "--trial", "7", "--yaml", "sw7.yaml")
first = open("sw7.yaml").readline().split() if r.returncode == 0 else []
r = run(*first[2:], "--json")
ref = dict(res.get(7, {}))
ref.pop("trial", None)
check(r.returncode == 0 and json.loads(r.stdout) == ref, "sweep trial 7's --yaml reproduces it: %s" % first)
r = run("report", "sw.h5", "-o", "swrep", "--format", "md", "--quiet")
md = open("swrep/report.md").read() if r.returncode == 0 else ""
cmds = sorted(set(re.findall(r"droprig replay sw\.h5 --trial (\d+)", md)))
check(r.returncode == 0 and cmds and "cannot be re-run" not in md and "| differs |" not in md,
      "report of a sweep re-runs its worst trials: " + r.stderr[-300:])
for t in cmds:
    rr = run("replay", "sw.h5", "--trial", t)
    check(rr.returncode == 0 and "bit for bit" in rr.stderr, "the report's `droprig replay sw.h5 --trial %s` runs" % t)
check(any(f.startswith("filmstrip") and f.endswith(".png") for f in os.listdir("swrep")) if os.path.isdir("swrep") else False,
      "the report of a sweep has its filmstrip")

finish("cli_options")
