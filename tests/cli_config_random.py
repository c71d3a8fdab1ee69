#!/usr/bin/env python3
"""cli_config_random: every range in the key table either runs or is refused. Seeded draws of
every scenario key of `droprig config --keys` inside its range (log-uniform where the range spans
decades; enums and booleans uniformly), written as a scenario file and run with `droprig trial`:
each must end with status ok (or no_contact: no ground, or hovering) or be refused with exit 2
and a message naming a key. Never status nan or error, a crash or a hang. Half the draws are
drawn inside the documented cross-key rules (offsets within stage.travel, latch_in <= latch_out,
...) so that most of them run; the other half are independent (mostly refused). The keys that
set a trial's cost (sim.dt, durations, height, iterations, rates) are drawn from sub-ranges that
keep a trial under a second; the rest span their whole range."""
import json, math, os, random, re, subprocess, sys
from drtest import BIN, check, finish, workdir

work = workdir("cli_config_random", chdir=True)
N = int(os.environ.get("DR_RANDOM_CONFIGS", "60"))
SEED = int(os.environ.get("DR_RANDOM_SEED", "20261224"))

text = subprocess.run([BIN, "config", "--keys"], capture_output=True, text=True).stdout.split("\n# campaign keys")[0]
keys = []
for l in text.splitlines():
    m = re.match(r"^([a-z_]+(?:\.[a-z_.0-9]+)?)\s+(.*)$", l)
    if not m:
        continue
    k, rest = m.groups()
    if rest.startswith("one of "):
        keys.append((k, "E", rest.split()[2].split("|")))
    elif rest.startswith("true|false"):
        keys.append((k, "B", None))
    elif rest.startswith("a path") or rest.startswith("text"):
        continue  # rig.vehicle, rig.urdf, rig.urdf_classes: files and patterns, covered by test_vehicle*
    else:
        r = re.match(r"\[(\S+), (\S+)\] ", rest)
        kind = "V" if "(3-vector)" in rest.split("  ")[0] else "I" if "(integer)" in rest.split("  ")[0] else "F"
        keys.append((k, kind, (float(r.group(1)), float(r.group(2)))))
check(len(keys) > 100, "read the key table (%d keys)" % len(keys))
COST = {"sim.dt": (2e-4, 2e-3), "sim.duration": (1, 20), "release.height": (0.05, 20), "sim.after_contact": (0, 2),
        "sim.contact_substeps": (1, 20), "sim.solver_iterations": (1, 50), "sim.flight_iterations": (1, 50),
        "sim.joint_iterations": (0, 50), "telemetry.rate": (0.1, 200), "failure.time": (0, 10),
        "failure.fade_time": (1e-3, 10), "sim.rest_time": (1e-3, 1), "loads.impact_window": (1e-3, 2),
        "imu.rate": (1, 5000), "controller.rate": (1, 2000)}


def draw(rng, lo, hi):
    if lo >= 0 and hi > 0 and (lo == 0 or hi / lo > 1e3):
        if lo == 0 and rng.random() < 0.1:
            return 0.0
        a = max(lo, hi * 1e-7)
        return min(hi, max(lo, math.exp(rng.uniform(math.log(a), math.log(hi)))))
    return rng.uniform(lo, hi)


def sample(rng, ruled):
    d = {}
    for k, kind, arg in keys:
        if kind == "E":
            d[k] = rng.choice(arg)
        elif kind == "B":
            d[k] = rng.choice(["true", "false"])
        else:
            lo, hi = COST.get(k, arg)
            lo, hi = max(lo, arg[0]), min(hi, arg[1])
            if kind == "V":
                d[k] = "[%s]" % ", ".join(repr(draw(rng, lo, hi)) for _ in range(3))
            elif kind == "I":
                d[k] = str(int(round(draw(rng, lo, hi))))
            else:
                d[k] = repr(draw(rng, lo, hi))
    if ruled:  # inside the cross-key rules of dr_spec_validate and dr_model_build
        f = lambda k: float(d[k])
        tr = f("stage.travel")
        d["stage.offset_x"], d["stage.offset_y"] = repr(rng.uniform(-tr, tr)), repr(rng.uniform(-tr, tr))
        a, b = sorted((f("controller.latch_in"), f("controller.latch_out")))
        d["controller.latch_in"], d["controller.latch_out"] = repr(a), repr(b)
        a, b = sorted((f("metrics.upright_tilt"), f("metrics.inverted_tilt")))
        d["metrics.upright_tilt"], d["metrics.inverted_tilt"] = repr(a), repr(b if b > a else a + 1e-3)
        sub = f("sim.dt") / int(d["sim.contact_substeps"])
        d["loads.force_window"] = repr(rng.uniform(sub, min(f("loads.impact_window"), 250 * sub)))
        if d["model"] == "paper_reduced":
            d["flight.enabled"] = "false"
        if f("imu.latency") * f("imu.rate") > 250:
            d["imu.latency"] = repr(250 / f("imu.rate") * rng.random())
        if f("rig.arm_root") >= f("rig.arm_length"):
            d["rig.arm_root"] = repr(f("rig.arm_length") * rng.random())
        m_end = f("rig.motor_mass") + f("rig.arm_mass") / 3
        if d["flight.enabled"] == "true" and f("flight.rotor_drag") * f("rotor.w_max") * f("sim.dt") / m_end > 2:
            d["flight.rotor_drag"] = repr(2 * m_end / (f("rotor.w_max") * f("sim.dt")) * rng.random())
        m_frame = f("rig.hub_mass") + 4 * (f("rig.arm_mass") + f("rig.motor_mass") + f("rig.gear_mass")) + f("rig.stage_mass")
        b = min(f("battery.mass"), 0.5 * 99 * 100 * m_frame)
        lo, hi = max(m_frame / 100, b / 99, 1e-4), min(100 * m_frame, 10.0)
        d["battery.mass"] = repr(b)
        d["rig.carriage_mass"] = repr(math.exp(rng.uniform(math.log(lo), math.log(max(lo, hi)))))
        if f("rig.gear_length") <= 2 * f("rig.gear_radius"):
            d["rig.gear_length"] = repr(min(2.0, 2 * f("rig.gear_radius") * (1 + rng.random())))
    return d


rng = random.Random(SEED)
counts = {}
for i in range(N):
    d = sample(rng, ruled=i % 2 == 0)
    name = "r%03d.yaml" % i
    open(name, "w").write("".join("%s: %s\n" % kv for kv in d.items()))
    try:
        r = subprocess.run([BIN, "trial", "-c", name, "--json"], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        check(False, "%s: no result within 60 s" % name)
        continue
    if r.returncode == 2:
        named = [k for k, _, _ in keys if k in r.stderr]
        check(named and name in r.stderr and len(r.stderr.strip().splitlines()) == 1,
              "%s: a refusal names the file and a key: %s" % (name, r.stderr.strip()[:300]))
        counts["refused"] = counts.get("refused", 0) + 1
        continue
    try:
        st = json.loads(r.stdout)["status"]
    except ValueError:
        st = "exit %d without JSON: %s" % (r.returncode, r.stderr[-200:])
    counts[st] = counts.get(st, 0) + 1
    check(st in ("ok", "no_contact"), "%s: in-range values give status %s (kept as %s)" % (name, st, name))
print("cli_config_random: %d draws (seed %d): %s" % (N, SEED, counts))
check(counts.get("ok", 0) >= N // 4, "a quarter of the draws run (%s)" % counts)
finish("cli_config_random")
