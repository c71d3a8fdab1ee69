#!/usr/bin/env python3
"""mpi_campaign: `droprig campaign --mpi` under mpirun against the single-run table.

  table  -np 2 (2 threads a rank) and -np 3 (1 thread) write /trials byte for byte as
         `--threads 1` does, and the same /timeseries; progress and the summary come once.
  kill   a worker rank killed (SIGKILL) mid-run ends the job (no hang), the writer rank
         killed mid-resume too; --resume with another rank count ends at the same table.
  stop   SIGTERM to mpirun stops every rank (exit != 0, rank 0's message, a checkpoint);
         a worker rank stopped (SIGSTOP) while it holds trials fails the job with a message
         naming the rank after DROPRIG_MPI_TIMEOUT s instead of hanging; --resume finishes.
  sbatch scripts/slurm/campaign.sbatch with mpirun as the launcher, run twice (a requeue).
usage: mpi_campaign.py table|kill|stop|sbatch   (env DROPRIG_BIN, DROPRIG_SOURCE_DIR, DR_MPIRUN)"""
import os, signal, subprocess, sys, tempfile, time

import h5py
import numpy as np

exe = os.environ["DROPRIG_BIN"]
src = os.environ["DROPRIG_SOURCE_DIR"]
mpirun = os.environ.get("DR_MPIRUN", "mpirun")
mode = sys.argv[1]
fails = 0
tag = "drmpi%d" % os.getpid()


def check(cond, what):
    global fails
    print(("ok:   " if cond else "FAIL: ") + what, flush=True)
    fails += 0 if cond else 1


def mpi(np_, args, **kw):
    env = dict(os.environ, DR_MPI_TEST_TAG=tag, OMPI_MCA_rmaps_base_oversubscribe="1")
    env.update(kw.pop("env", {}))
    cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(np_), exe, "campaign", "--mpi"] + args
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def finish(p, timeout=120):
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, _ = p.communicate()
        return None, out
    return p.returncode, out


def rank_pid(rank):
    """pid of this test's MPI rank `rank` (from the environment mpirun gives it)"""
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            env = open("/proc/%s/environ" % d, "rb").read().split(b"\0")
        except OSError:
            continue
        if (b"DR_MPI_TEST_TAG=" + tag.encode()) in env and (b"OMPI_COMM_WORLD_RANK=%d" % rank) in env:
            return int(d)
    return None


def journal_rows(path):
    """ROW records (type 2) in a journal, by walking its record headers"""
    try:
        data = open(path, "rb").read()
    except OSError:
        return 0
    at, n = 8, 0
    while at + 24 <= len(data):
        magic, typ = np.frombuffer(data[at:at + 8], "<u4")
        ln = int(np.frombuffer(data[at + 16:at + 24], "<u8")[0])
        if magic != 0x4A524344 or at + 24 + ln + 8 > len(data):
            break
        n += typ == 2
        at += 24 + ln + 8
    return n


def wait_rows(journal, p, k, limit=60):
    t0 = time.time()
    while time.time() - t0 < limit and p.poll() is None:
        if journal_rows(journal) >= k:
            return True
        time.sleep(0.05)
    return False


def same_table(ref, out, what):
    try:
        a, b = h5py.File(ref, "r"), h5py.File(out, "r")
    except OSError as e:
        check(False, "%s: %s opens (%s)" % (what, out, e))
        return
    ta, tb = a["trials"][()], b["trials"][()]
    check(ta.dtype == tb.dtype and len(ta) == len(tb) and ta.tobytes() == tb.tobytes(),
          "%s: /trials bit-identical to --threads 1 (%d rows)" % (what, len(tb)))
    ka, kb = sorted(a["timeseries"]), sorted(b["timeseries"])
    check(ka == kb and all(np.array_equal(a["timeseries"][k][()], b["timeseries"][k][()]) for k in ka),
          "%s: the same /timeseries (%s)" % (what, ",".join(ka)))
    check(int(b.attrs["complete"]) == 1, "%s: complete = 1" % what)


with tempfile.TemporaryDirectory() as d:
    cfg = os.path.join(d, "mpi.yaml")
    # kill and stop need a run that lasts: on two free cores a smoke trial takes ~30 ms, so 20 draws
    # (40 trials) on 3 ranks were over before the first signal; 80 draws last a few seconds
    draws = {"table": 12, "sbatch": 4}.get(mode, 80)
    # kill: on loaded cores the job took long to notice a killed rank, and one run was 155 of 160
    # trials in before it ended, so the resume had nothing left to be killed in; the job ends
    # at the kill whatever its length, so a longer one costs no time
    if mode == "kill":
        draws = 160
    # and each of those trials runs its full 3 s after contact (no early end at rest): with the
    # faster stepping of issue 13 a 160-trial run was 156 trials in before SIGTERM arrived
    longer = "sim:\n  rest_time: 60\n" if mode in ("kill", "stop") else ""
    with open(cfg, "w") as f:  # smoke's paired draws, journal synced at every row
        f.write("include: %s/config/smoke.yaml\ncampaign:\n  trials: %d\n  flush_every: 1\n%s" % (src, draws, longer))
    ref = os.path.join(d, "ref.h5")
    r = subprocess.run([exe, "campaign", "-c", cfg, "-o", ref, "--threads", "1", "--quiet"], capture_output=True,
                       text=True)
    check(r.returncode == 0, "single run --threads 1 (%s)" % r.stderr.strip()[-200:])
    n = 2 * draws

    if mode == "table":
        for np_, th in ((2, 2), (3, 1)):
            out = os.path.join(d, "np%d.h5" % np_)
            rc, text = finish(mpi(np_, ["-c", cfg, "-o", out, "--threads", str(th)]))
            check(rc == 0, "mpirun -np %d --threads %d exits 0 (%s)" % (np_, th, (text or "").strip()[-300:]))
            same_table(ref, out, "-np %d" % np_)
            check(text.count("trials run") == 1 and ("on %d MPI ranks, %d threads" % (np_, np_ * th)) in text,
                  "-np %d: one summary line, from rank 0, counting every rank's threads" % np_)
            per = [int(x) for x in text.split("trials per MPI rank:")[1].split("\n")[0].split()] \
                if "trials per MPI rank:" in text else []
            check(len(per) == np_ and sum(per) == n and min(per) > 0,
                  "-np %d: every rank ran trials (%s), %d in all" % (np_, per, n))
            check(not os.path.exists(out + ".journal"), "-np %d: journal removed at the end" % np_)
        # bad input under --mpi: exit 2 from every rank, the existing file untouched
        done = os.path.join(d, "np2.h5")
        before = open(done, "rb").read()
        rc, text = finish(mpi(2, ["-c", cfg, "-o", done, "--threads", "1"]))
        check(rc == 2 and "exists; use --force" in text and text.count("exists; use --force") == 1
              and open(done, "rb").read() == before, "an existing OUT without --force: exit %s, one message, "
              "file untouched" % rc)
        rc, text = finish(mpi(2, ["-c", os.path.join(d, "nope.yaml"), "-o", os.path.join(d, "x.h5")]))
        check(rc == 2 and text.count("nope.yaml") >= 1 and text.count("droprig campaign:") == 1
              and not os.path.exists(os.path.join(d, "x.h5")), "a missing campaign file: exit %s, rank 0's message "
              "only (%s)" % (rc, " ".join(text.split())[-160:]))
        # --resume of the finished file: nothing to do, on any rank count
        rc, text = finish(mpi(3, ["-c", cfg, "-o", os.path.join(d, "np2.h5"), "--threads", "1", "--resume"]))
        check(rc == 0 and "already complete" in text, "--mpi --resume of a finished file does nothing")

    elif mode == "kill":
        out = os.path.join(d, "kill.h5")
        jr = out + ".journal"
        p = mpi(3, ["-c", cfg, "-o", out, "--threads", "1", "--quiet"])
        ok = wait_rows(jr, p, 4)
        pid = rank_pid(1)
        check(ok and pid is not None, "run under way (>= 4 rows journalled), worker rank 1 found (pid %s)" % pid)
        if pid:
            os.kill(pid, signal.SIGKILL)
        t0 = time.time()
        rc, text = finish(p, 60)
        check(rc is not None and rc != 0, "killing rank 1 ends the job in %.1f s, exit %s (no hang)" % (time.time() - t0, rc))
        check("rank 1" in text, "the job says rank 1 failed (%s)" % " ".join(text.split())[-200:])
        k1 = journal_rows(jr)
        check(0 < k1 < n, "journal keeps %d of %d trials" % (k1, n))
        check(not os.path.exists(out) or h5py.is_hdf5(out), "OUT is absent or a whole HDF5 file")
        # resume on 2 ranks; the writer (rank 0) killed mid-way
        p = mpi(2, ["-c", cfg, "-o", out, "--threads", "1", "--quiet", "--resume"])
        ok = wait_rows(jr, p, k1 + 3)
        pid = rank_pid(0)
        if ok and pid:
            os.kill(pid, signal.SIGKILL)
        rc, text = finish(p, 60)
        k2 = journal_rows(jr)
        check(ok and pid and rc not in (None, 0) and k1 < k2 < n,
              "writer rank 0 killed mid-resume: job ends (exit %s), journal has %d trials" % (rc, k2))
        rc, text = finish(mpi(3, ["-c", cfg, "-o", out, "--threads", "1", "--resume"]))
        check(rc == 0, "--resume on 3 ranks finishes (%s)" % (text or "").strip()[-300:])
        same_table(ref, out, "killed twice, resumed")

    elif mode == "stop":
        out = os.path.join(d, "stop.h5")
        jr = out + ".journal"
        # SIGTERM to mpirun (as a scheduler's time limit or scancel does): every rank stops,
        # rank 0 says so and leaves a checkpoint of what the journal holds
        p = mpi(3, ["-c", cfg, "-o", out, "--threads", "1", "--quiet"])
        ok = wait_rows(jr, p, 3)
        p.send_signal(signal.SIGTERM)
        rc, text = finish(p, 60)
        check(ok and rc not in (None, 0) and "interrupted (SIGTERM)" in text and "--resume" in text,
              "SIGTERM to mpirun: the job stops (exit %s) with rank 0's message (%s)" % (rc, " ".join(text.split())[-200:]))
        try:
            t = h5py.File(out, "r")
            nck, complete = len(t["trials"]), int(t.attrs["complete"])
        except (OSError, KeyError):
            nck, complete = -1, -1
        check(complete == 0 and 0 < nck == journal_rows(jr) < n,
              "checkpoint OUT: complete = 0, the %d journalled rows (%d)" % (journal_rows(jr), nck))
        p = mpi(2, ["-c", cfg, "-o", out, "--threads", "1", "--quiet", "--resume"], env={"DROPRIG_MPI_TIMEOUT": "3"})
        k0 = journal_rows(jr)
        ok = wait_rows(jr, p, k0 + 2)
        pid = rank_pid(1)
        check(ok and pid is not None, "resume under way, worker rank 1 found (pid %s)" % pid)
        if pid:
            os.kill(pid, signal.SIGSTOP)
        t0 = time.time()
        rc, text = finish(p, 60)
        dt = time.time() - t0
        check(rc == 1 and dt < 30, "a silent rank fails the job: exit %s after %.1f s" % (rc, dt))
        check("MPI rank 1 failed: no message for" in text and "--resume" in text,
              "rank 0 names the rank and says how to go on (%s)" % " ".join(text.split())[-300:])
        rc, text = finish(mpi(3, ["-c", cfg, "-o", out, "--threads", "1", "--resume"]))
        check(rc == 0, "--resume finishes (%s)" % (text or "").strip()[-300:])
        same_table(ref, out, "stopped rank, resumed")

    elif mode == "sbatch":
        out = os.path.join(d, "runs", "sb.h5")
        script = os.path.join(src, "scripts", "slurm", "campaign.sbatch")
        env = dict(os.environ, DROPRIG=exe, DR_THREADS="1", DR_MPI_TEST_TAG=tag,
                   DR_LAUNCH="%s --allow-run-as-root --oversubscribe -np 2" % mpirun)
        for run in ("first", "requeued"):
            r = subprocess.run(["bash", script, cfg, out, "--quiet"], env=env, capture_output=True, text=True,
                               timeout=120)
            check(r.returncode == 0 and (run == "first") == ("--resume" not in r.stderr),
                  "campaign.sbatch (%s run, mpirun as the launcher) exits 0, %s --resume (%s)"
                  % (run, "with" if run != "first" else "without", " ".join(r.stderr.split())[-200:]))
        same_table(ref, out, "campaign.sbatch")

sys.exit(1 if fails else 0)
