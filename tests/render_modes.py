#!/usr/bin/env python3
"""render_modes: `droprig render --camera follow|side|fixed` (the side camera frames the
vehicle: its coloured parts fill a good share of the view near the middle, at release and
just before contact alike), the filmstrip picked by event (release = frame 0, first contact
= the HIT frame, the peak contact force = a frame rendered at that step, the last frame
"end" for a trial that did not come to rest, never "rest"; mid-fall = the frame nearest half
the fall time), the contact colour bar scaled to the trial's peak contact force (above the
old fixed 2 kN for a 15 m drop), and a bad --camera value refused before anything is
written. Needs EGL (Mesa llvmpipe is enough)."""
import os, re, subprocess, sys, shutil, struct, zlib
from drtest import BIN, SRC, check, fails, finish, workdir

work = workdir("render_modes", chdir=True)

def png_rgb(path):
    """8-bit RGB PNG (as droprig writes them) -> (w, h, rows of bytes)"""
    d = open(path, "rb").read()
    w, h, depth, ctype = struct.unpack(">IIBB", d[16:26])
    assert depth == 8 and ctype == 2
    idat, i = b"", 8
    while i < len(d):
        n, t = struct.unpack(">I4s", d[i:i + 8])
        if t == b"IDAT":
            idat += d[i + 8:i + 8 + n]
        i += 12 + n
    raw, rows, prev, bpp, stride = zlib.decompress(idat), [], bytearray(w * 3), 3, w * 3
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b, c = prev[x], prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, rows

def vehicle_px(path):
    """share of the image in saturated colours (the vehicle's parts; sky, ground and text are
    grey) and the mean row of those pixels as a fraction of the height"""
    w, h, rows = png_rgb(path)
    ys = [y for y in range(h) for x in range(w)
          if max(rows[y][3 * x:3 * x + 3]) - min(rows[y][3 * x:3 * x + 3]) > 60]
    return len(ys) / float(w * h), (sum(ys) / len(ys) / h if ys else -1)

base = ["render", "-c", SRC + "/config/freefall-15m.yaml", "--set", "sim.after_contact=0.4", "--fps", "10",
        "--size", "320x240"]
out = {}
for cam in ("follow", "side", "fixed"):
    r = subprocess.run([BIN, *base, "--camera", cam, "-o", cam], capture_output=True, text=True)
    check(r.returncode == 0, "--camera %s: %s" % (cam, r.stderr[-300:]))
    out[cam] = r.stdout
    check(os.path.exists(cam + "/filmstrip.png"), "%s: filmstrip written" % cam)
    check("camera            %s;" % cam in r.stdout, "%s: the summary names the camera" % cam)

s = out["side"]
n = len([f for f in os.listdir("side") if f.startswith("frame_")])
m = re.search(r"first contact     t ([0-9.]+) s .*-> frame_(\d+)\.png", s)
ev = dict((k, int(v)) for k, v in re.findall(r"([a-zA-Z-]+) (\d+)", (re.search(r"\(events: ([^)]*)\)", s) or [None, ""])[1]))
check(m is not None and ev, "summary has the first contact and the filmstrip events: %s" % s)
if m and ev:
    t_c, k_c = float(m.group(1)), int(m.group(2))
    # sim.after_contact 0.4 s: the trial does not come to rest, so the last tile is "end"
    check(ev.get("release") == 0 and ev.get("HIT") == k_c and ev.get("end") == n - 1 and "rest" not in ev,
          "release, HIT, end frames (no rest) %s" % ev)
    check(ev.get("peak", k_c) >= k_c and (ev.get("peak") is None or ev["peak"] <= k_c + 1),
          "the peak-force frame is the step after first contact or the HIT frame itself: %s" % ev)
    check(abs(ev.get("mid-fall", -9) / 10.0 - t_c / 2) <= 0.051, "mid-fall near half the fall time (%s, %g s)" % (ev.get("mid-fall"), t_c))
    for k in (0, k_c - 2):
        share, yc = vehicle_px("side/frame_%04d.png" % k)
        check(share > 0.01, "side view frame %d: the vehicle fills %.1f %% of the image (> 1 %%; a speck before)" % (k, 100 * share))
        check(0.25 < yc < 0.75, "side view frame %d: the vehicle near the middle (row %.2f of the height)" % (k, yc))
f = re.search(r"contact colour bar 0 \.\. (\d+) N", s)
check(f is not None and int(f.group(1)) > 2000, "colour bar scaled to the trial's peak (> 2 kN for 15 m): %s" % (f and f.group(1)))

r = subprocess.run([BIN, *base, "--camera", "bogus", "-o", "bad"], capture_output=True, text=True)
check(r.returncode == 2 and "'bogus'" in r.stderr and not os.path.exists("bad"), "--camera bogus: exit 2, nothing written")
finish("render_modes")
