"""drtest.py: the frame the Python ctest scripts share: the droprig binary and the source tree
from the environment (DROPRIG_BIN, DROPRIG_SOURCE_DIR), a fresh work directory, check() that
records a failure and prints it, run() for a droprig command, and finish() that prints the
failure count and exits 1 when there was any."""
import os, shutil, subprocess, sys

BIN = os.environ["DROPRIG_BIN"]
SRC = os.environ["DROPRIG_SOURCE_DIR"]
fails = []


def workdir(name, chdir=False, sub=None):
    """NAME_work, emptied (with subdirectory sub when given); chdir: make it the current one"""
    work = os.path.abspath(name + "_work")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, sub) if sub else work)
    if chdir:
        os.chdir(work)
    return work


SAY_OK = False  # a script that sets it True has its passing checks printed too ("ok:   what")


def check(cond, what):
    """records what as a failure unless cond (printed "FAIL: what")"""
    if cond:
        if SAY_OK:
            print("ok:  ", what)
    else:
        fails.append(what)
        print("FAIL:", what)


def run(*args, **kw):
    """droprig ARGS..., output captured as text (keyword arguments go to subprocess.run)"""
    return subprocess.run([BIN, *args], capture_output=True, text=True, **kw)


def finish(name):
    print("%s: %d failures" % (name, len(fails)))
    sys.exit(1 if fails else 0)
