#!/usr/bin/env python3
"""readme_cli: the README's numbers and option lists agree with the binary (the spec and
campaign key counts with `droprig config --keys`, the dispersion kinds with
`droprig config --dispersions`, every command row of the command table with the options
that `droprig COMMAND --help` defines, and the command list with `droprig --help`), and
`cmake --install` puts a working droprig, its configs, data and a man page made from the
help texts under a prefix. The README's first-campaign walkthrough is run as written: the
sample trial output is what `droprig trial` prints, the campaign file it shows is valid and
runs, and the numbers it quotes from the report and the replay are the ones droprig gives;
every docs/ page it points to exists and stays short."""
import os, re, subprocess, sys, shutil
from drtest import BIN, SRC, check, fails, finish, workdir

BUILD = os.environ["DROPRIG_BUILD_DIR"]
work = workdir("readme_cli")

def out(*a, binary=BIN):
    return subprocess.run([binary, *a], capture_output=True, text=True, cwd=work)

readme = open(os.path.join(SRC, "README.md")).read()
keys_text = out("config", "--keys").stdout
spec_part, _, camp_part = keys_text.partition("\n# campaign keys")
check(camp_part != "", "config --keys has a campaign keys section")
key_line = lambda l: re.match(r"^[a-z_]+(\.[a-z_.0-9]+)?\s", l)
nkeys = len([l for l in spec_part.splitlines() if key_line(l)])
m = re.search(r"`droprig config --keys` lists all (\d+) keys", readme)
check(m is not None and int(m.group(1)) == nkeys, "README key count %s vs config --keys %d" % (m and m.group(1), nkeys))
camp_keys = [l.split()[0][len("campaign."):] for l in camp_part.splitlines() if key_line(l)]
check(all(key_line(l) is None or l.startswith("campaign.") for l in camp_part.splitlines()),
      "config --keys: every key after the campaign header is campaign.KEY")
check(len(camp_keys) >= 7, "config --keys lists the campaign keys (%d)" % len(camp_keys))
m = re.search(r"then the (\d+) `campaign\.\*` keys", readme)
check(m is not None and int(m.group(1)) == len(camp_keys),
      "README campaign key count %s vs config --keys %d" % (m and m.group(1), len(camp_keys)))
m = re.search(r"A campaign file adds `campaign:` \((\d+) keys: ([^)]*)\)", readme)
check(m is not None and int(m.group(1)) == len(camp_keys), "README campaign section count %s vs %d" % (m and m.group(1), len(camp_keys)))
if m:
    listed = set(re.findall(r"[a-z_]+", m.group(2)))
    check(set(camp_keys) <= listed, "README campaign section lacks %s" % sorted(set(camp_keys) - listed))

# the README's dispersion kinds are the DR_DISPERSION_KINDS table, in order, as printed
kinds = [re.match(r"^(\w+\(.*?\))\s", l).group(1) for l in out("config", "--dispersions").stdout.splitlines()
         if re.match(r"^\w+\(", l)]
check(len(kinds) >= 6, "config --dispersions lists the kinds (%d)" % len(kinds))
m = re.search(r"KIND one of\s+(.*?), which `droprig config --dispersions` lists", readme, re.S)
listed = re.findall(r"`([^`]+)`", m.group(1)) if m else []
check(listed == kinds, "README dispersion kinds %s vs config --dispersions %s" % (listed, kinds))

def help_options(cmd):
    """canonical option names a command's --help defines: its usage lines and option column"""
    text = out(cmd, "--help").stdout
    lines = text.splitlines()
    opts, alias = set(), {}
    in_usage = False
    for l in lines:
        if l.startswith("usage:"):
            in_usage = True
        elif not l.strip():
            in_usage = False
        if in_usage:
            opts.update(re.findall(r"(?<![\w-])--?[a-zA-Z][\w-]*", l.split(cmd, 1)[-1]))
        elif re.match(r"^ {1,4}-", l):
            col = l[:22]
            names = re.findall(r"(?<![\w-])--?[a-zA-Z][\w-]*", col)
            longs = [n for n in names if n.startswith("--")]
            for n in names:
                alias[n] = longs[0] if longs and not n.startswith("--") else n
            opts.update(names)
    canon = {alias.get(o, o) for o in opts} - {"--help", "-h"}
    return canon, alias

cmds = re.findall(r"^  (\w+)\s", out("--help").stdout.split("commands:", 1)[1].split("\n\n", 1)[0], re.M)
table = {}
for row in re.findall(r"^\| `droprig (\w+)([^`]*)` \|", readme, re.M):
    table[row[0]] = row[1]
check(set(cmds) == set(table), "README command table %s vs droprig --help %s" % (sorted(table), sorted(cmds)))
for c in cmds:
    want, alias = help_options(c)
    got = {alias.get(o, o) for o in re.findall(r"(?<![\w-])--?[a-zA-Z][\w-]*", table.get(c, ""))}
    check(got == want, "README row of %s: missing %s, not in --help %s" % (c, sorted(want - got), sorted(got - want)))
check("build/src/cli/droprig" in readme, "README says where the binary is")

# the README stays a guide (issue 29: at most ~350 lines), and the pages it points to exist
nlines = readme.count("\n")
check(nlines <= 360, "README is %d lines (a guide of at most ~350)" % nlines)
for page in sorted(set(re.findall(r"\]\((docs/[\w./-]+\.md)\)", readme))):
    check(os.path.exists(os.path.join(SRC, page)), "README points to %s, which exists" % page)
for page in ("docs/physics.md", "docs/hdf5.md", "docs/studies.md", "docs/cluster.md", "docs/benchmarks.md"):
    check("](%s)" % page in readme, "README points to %s" % page)

# the walkthrough, as written: 1. the sample trial output is droprig's
m = re.search(r"prints what happened:\n```\n(.*?)```", readme, re.S)
check(m is not None, "README has the sample trial output")
if m:
    r = out("trial", "-c", os.path.join(SRC, "config", "freefall-15m.yaml"))
    check(r.returncode == 0 and r.stdout == m.group(1),
          "README's sample is `droprig trial -c config/freefall-15m.yaml`'s output; it prints:\n" + r.stdout)
# 2. the campaign file, next to the repository's config/ as the README says (includes are
# relative to the including file)
walk = os.path.join(work, "walk")
os.makedirs(os.path.join(walk, "out"))
os.symlink(os.path.join(SRC, "config"), os.path.join(walk, "config"))
m = re.search(r"Save this as `first\.yaml`.*?```yaml\n(.*?)```", readme, re.S)
check(m is not None, "README has the first campaign file")
first = m.group(1) if m else ""
open(os.path.join(walk, "first.yaml"), "w").write(first)
wrun = lambda *a: subprocess.run([BIN, *a], capture_output=True, text=True, cwd=walk)
r = wrun("config", "-c", "first.yaml")
check(r.returncode == 0 and "p_release_omega_x" in r.stdout, "config -c first.yaml: " + r.stderr[-300:])
for cmd in re.findall(r"^droprig ((?:campaign|report) [^#\n]*?)\s*(?:#.*)?$", readme, re.M):
    if "first" not in cmd:
        continue
    args = cmd.split() + ["--quiet"] + (["--no-render"] if cmd.startswith("report") else [])
    r = wrun(*args)
    check(r.returncode == 0, "README walkthrough: droprig %s: %s" % (cmd, r.stderr[-300:]))
rep = os.path.join(walk, "out", "first-report", "report.md")
md = open(rep).read() if os.path.exists(rep) else ""
check(md != "", "the walkthrough's report exists")
m = re.search(r"here retention ([0-9.]+) % off against\s+([0-9.]+) % on over (\d+) pairs, p = ([0-9.]+)", readme)
r_m = re.search(r"retention ([0-9.]+) % off vs ([0-9.]+) % on \([^)]*\) over (\d+) pairs;.*?exact McNemar p = ([0-9.e-]+)\.", md)
check(m is not None and r_m is not None, "README and report state the paired retention")
if m and r_m:
    check(abs(float(m.group(1)) - float(r_m.group(1))) < 0.05 and abs(float(m.group(2)) - float(r_m.group(2))) < 0.05
          and m.group(3) == r_m.group(3) and abs(float(m.group(4)) - float(r_m.group(4))) < 0.005,
          "README's paired retention %s vs the report's %s" % (m.groups(), r_m.groups()))
m = re.search(r"on `out/first\.h5`: trial (\d+), device (\w+), (\d+) m, (\d+) N, the report's\s+first worst case", readme)
r_m = re.search(r"\| peak force \(N\) \| (\d+) \| device (\w+) \([^)]*\), (\d+) m \| (\d+) \|", md)
check(m is not None and r_m is not None and m.groups() == r_m.groups(),
      "README's worst case %s vs the report's %s" % (m and m.groups(), r_m and r_m.groups()))
# 3. the replay commands of the walkthrough, each as written
for cmd, note in re.findall(r"^droprig ((?:replay|render) out/first\.h5 [^#\n]*?)\s*(?:#\s*(.*))?$", readme, re.M):
    r = wrun(*cmd.split())
    check(r.returncode == 0, "README walkthrough: droprig %s: %s" % (cmd, r.stderr[-300:]))
    q = re.match(r'"(.*)"$', note.strip())
    if q:
        check(q.group(1) in r.stderr + r.stdout, "droprig %s says %s: %s" % (cmd, q.group(1), (r.stderr + r.stdout)[-300:]))

# install under a prefix, then use the installed droprig as the README does
prefix = os.path.join(work, "prefix")
r = subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], capture_output=True, text=True)
check(r.returncode == 0, "cmake --install: " + r.stderr[-300:])
ibin = os.path.join(prefix, "bin", "droprig")
share = os.path.join(prefix, "share", "droprig")
for p in (ibin, share + "/config/smoke.yaml", share + "/config/rig/quad7.yaml", share + "/data/paper/table3.csv",
          prefix + "/share/man/man1/droprig.1"):
    check(os.path.exists(p), "installed " + os.path.relpath(p, prefix))
if os.path.exists(prefix + "/share/man/man1/droprig.1"):
    man = open(prefix + "/share/man/man1/droprig.1").read()
    check(man.startswith(".TH DROPRIG 1"), "man page header")
    for c in cmds:
        check(".SS %s\n" % c in man, "man page has the %s command" % c)
    check("--trials N" in man and "--no-render" in man, "man page carries the options of the help texts")
env = dict(os.environ, PATH=os.path.dirname(ibin) + os.pathsep + os.environ.get("PATH", ""))
env.pop("DROPRIG_DATA_DIR", None)
run = lambda *a: subprocess.run(list(a), capture_output=True, text=True, cwd=work, env=env)
r = run("droprig", "campaign", "-c", share + "/config/smoke.yaml", "-o", "smoke.h5", "--quiet")
check(r.returncode == 0, "installed droprig runs a campaign: " + r.stderr[-300:])
r = run("droprig", "report", "smoke.h5", "-o", "report", "--no-render", "--quiet")
check(r.returncode == 0, "installed droprig writes a report: " + r.stderr[-300:])
if r.returncode == 0:
    md = open(os.path.join(work, "report", "report.md")).read()
    check("could not be read" not in md, "the installed report finds the paper's Table 3")
finish("readme_cli")
