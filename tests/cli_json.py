#!/usr/bin/env python3
"""cli_json: `droprig trial --json` and `droprig replay --json` are strict JSON (a parser that
rejects duplicate keys accepts them), every nested object is written once with all its fields
(stage.* fields are not adjacent in DR_RESULT_FIELDS), and every literal path of
include/droprig/trial.h (DR_RESULT_FIELDS) appears exactly once as a leaf."""
import json, os, re, subprocess, sys, shutil
from drtest import BIN, SRC, check, fails, finish, run, workdir

work = workdir("cli_json", chdir=True)


class Dup(Exception):
    pass

def strict(pairs):
    keys = [k for k, _ in pairs]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise Dup(", ".join(dup))
    return dict(pairs)

def leaves(o, p=""):
    for k, v in o.items():
        if isinstance(v, dict):
            yield from leaves(v, p + k + ".")
        else:
            yield p + k

# the literal paths of the result table (the per-class ones are generated, not literal)
paths = re.findall(r'\b[DINA]\(\s*\w+,\s*"([a-z_][a-z_.0-9]*)"', open(SRC + "/include/droprig/trial.h").read())
check(len(paths) > 40 and any(p.startswith("stage.") for p in paths), "read the paths of include/droprig/trial.h (%d)" % len(paths))

def check_doc(text, what):
    try:
        d = json.loads(text, object_pairs_hook=strict)
    except Dup as e:
        check(False, "%s: duplicate keys %s" % (what, e))
        return None
    except ValueError as e:
        check(False, "%s: not JSON (%s)" % (what, e))
        return None
    got = list(leaves(d))
    for p in paths:
        check(got.count(p) == 1, "%s: %s appears %d times" % (what, p, got.count(p)))
    return d

for cfg, sets in (("freefall-15m.yaml", []), ("freefall-15m-on.yaml", []), ("pivot-roll.yaml", []),
                  ("motor-out.yaml", ["--set", "sim.duration=1.5"])):
    r = run("trial", "-c", SRC + "/config/" + cfg, "--json", *sets)
    check(r.returncode == 0, "trial %s: exit %d %s" % (cfg, r.returncode, r.stderr[-300:]))
    d = check_doc(r.stdout, "trial " + cfg)
    if d is not None:
        stage = [p for p in paths if p.startswith("stage.")]
        check(sorted("stage." + k for k in d["stage"]) == sorted(stage), "trial %s: stage object %s" % (cfg, sorted(d["stage"])))

# replay adds its own members after the result's
r = run("campaign", "-c", SRC + "/config/smoke.yaml", "--trials", "2", "-o", "c.h5", "--quiet")
check(r.returncode == 0, "campaign: " + r.stderr[-300:])
if r.returncode == 0:
    r = run("replay", "c.h5", "--trial", "1", "--json")
    check(r.returncode == 0, "replay: exit %d %s" % (r.returncode, r.stderr[-300:]))
    d = check_doc(r.stdout, "replay")
    check(d is not None and d.get("trial", {}).get("index") == 1, "replay JSON names its trial")

# a file name with quotes, a backslash, a newline, a tab, a control character and bytes that are not
# UTF-8 still gives valid JSON (RFC 8259 escaping, one writer: src/json.h) from replay and sensitivity
name = os.fsencode('we"ird\\na\nme\t\x01') + b"\xff\xfe.h5"
r = subprocess.run([BIN, "campaign", "-c", SRC + "/config/smoke.yaml", "--trials", "4", "-o", name, "--quiet"],
                   capture_output=True)
check(r.returncode == 0, "campaign into a hostile file name: " + r.stderr.decode(errors="replace")[-300:])
if r.returncode == 0:
    for args in (["replay", name, "--trial", "2", "--json"], ["sensitivity", name, "--json", "--boot", "10"]):
        r = subprocess.run([BIN, *args], capture_output=True)
        what = args[0] + " of a hostile file name"
        check(r.returncode == 0, "%s: exit %d %s" % (what, r.returncode, r.stderr[-300:]))
        try:
            d = json.loads(r.stdout.decode("utf-8"), object_pairs_hook=strict)
        except (ValueError, Dup) as e:
            check(False, "%s: not JSON (%s): %r" % (what, e, r.stdout[:300]))
            continue
        got = d["trial"]["file"] if args[0] == "replay" else d["file"]
        check(got == 'we"ird\\na\nme\t\x01\ufffd\ufffd.h5', "%s: the name reads back (%r)" % (what, got))
        check(b"\n" not in r.stdout.rstrip(b"\n").replace(b"\n  {", b"") or args[0] != "replay", "%s: one line" % what)
# numbers: the shortest form that reads back, nothing JSON cannot hold
r = run("trial", "--set", "release.height=2", "--set", "sim.after_contact=0.2", "--json")
check(re.search(r"[:,\[]\s*-?(nan|inf|infinity)\b", r.stdout, re.I) is None, "no NaN or Infinity values in trial JSON")
check('"total_mass":1.08,' in r.stdout, "trial JSON writes 1.08, not 1.0800000000000001")
d = json.loads(r.stdout)
check(d["total_mass"] == 1.08, "total_mass reads back as 1.08 (%r)" % d["total_mass"])

finish("cli_json")
