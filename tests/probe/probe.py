#!/usr/bin/env python3
"""A hostile probe of the whole `auvdx` command surface.

Every case runs the real binary in a sandbox directory and is classified by what a user would
see. Beside the files a case names, the sandbox holds an `outside/` directory of canary files
that no command may touch, and after every case the probe checks, for the whole sandbox:

  * the process ended by itself (no signal, no `terminate called`, no internal error or
    assertion, no raw C++ exception text, no gnuplot script lines on stderr);
  * no file outside the directories the command was given changed (the canaries, and any
    victim file a case plants);
  * every output set is whole: each file a manifest lists exists, its figures are complete
    (PNG up to its IEND chunk, SVG up to `</svg>`), and no staging or journal directory is
    left behind;
  * no gnuplot child of the command is still running;
  * a refused command (exit code 2) created no output directory, lock or store.

Each case then falls in one of six classes, printed with their counts:

  clean refusal    bad input refused with exit code 2, the message naming what the user gave
  correct result   a valid command that did what it says
  silently wrong   exit code 0 on bad input, a wrong number, or a file outside --out changed
  mixed or lost    an output set left partial or mixed, or a previous set lost
  uncaught         a crash, an uncaught exception or an internal error
  unclear          the right exit code with a message that does not name the flag or file

The probe exits 1 when any case falls in the last four classes.

    tests/probe/probe.py AUVDX DATA_DIR [--keep DIR] [--only SUBSTRING] [--verbose]
"""

import argparse
import hashlib
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

CLASSES = ["clean refusal", "correct result", "silently wrong", "mixed or lost", "uncaught",
           "unclear"]
BAD_CLASSES = CLASSES[2:]

# Text that only a crash, an uncaught exception or leaked gnuplot output prints.
UNCAUGHT_PATTERNS = [
    r"terminate called", r"internal error", r"Assertion", r"std::bad_alloc",
    r"basic_string", r"vector::", r"max_size\(\)", r"Segmentation", r"what\(\):",
    r"AddressSanitizer", r"runtime error:", r"^\s*(set|plot|splot) ", r"gnuplot>",
    r"MPI_Init", r"PMIx", r"prepare (INSERT|SELECT)",
]


def sha(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def snapshot(root, skip):
    """Hashes of every regular file below root, except below the directories in skip."""
    out = {}
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if os.path.join(d, x) not in skip]
        for f in files:
            p = os.path.join(d, f)
            if os.path.islink(p) or not os.path.isfile(p):
                continue
            out[p] = sha(p)
    return out


def hashes_of(paths):
    """Hashes of the given files, and of every file below the given directories."""
    out = {}
    for w in paths:
        if os.path.isdir(w):
            out.update(snapshot(w, set()))
        elif os.path.isfile(w):
            out[w] = sha(w)
    return out


def figure_complete(path):
    with open(path, "rb") as f:
        data = f.read()
    if path.endswith(".png"):
        return data.startswith(b"\x89PNG") and data[-12:-4] == b"\x00\x00\x00\x00IEND"
    if path.endswith(".svg"):
        return data.rstrip().endswith(b"</svg>")
    return True


def set_problems(root):
    """Problems of the output sets below root (a list of sentences)."""
    problems = []
    for d, dirs, files in os.walk(root):
        for x in dirs:
            if x.startswith(".staging-") or x.startswith(".previous-"):
                problems.append(f"{os.path.join(d, x)} left behind")
        for f in files:
            if not (f.startswith("manifest") and f.endswith(".json")):
                continue
            try:
                with open(os.path.join(d, f)) as fh:
                    listed = json.load(fh).get("files", [])
            except (OSError, ValueError):
                problems.append(f"{os.path.join(d, f)} unreadable")
                continue
            for name in listed:
                p = os.path.join(d, name)
                if not os.path.isfile(p):
                    problems.append(f"{p} listed by {f} but missing")
                elif not figure_complete(p):
                    problems.append(f"{p} is truncated")
    return problems


def gnuplot_children(root):
    """gnuplot processes whose working directory is below root."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/comm") as f:
                if f.read().strip() != "gnuplot":
                    continue
            if os.readlink(f"/proc/{pid}/cwd").startswith(root):
                found.append(int(pid))
        except OSError:
            pass
    return found


class Probe:
    def __init__(self, auvdx, data, keep, verbose):
        self.auvdx = os.path.abspath(auvdx)
        self.data = os.path.abspath(data)
        self.root = keep or tempfile.mkdtemp(prefix="auvdx-probe-")
        os.makedirs(self.root, exist_ok=True)
        self.verbose = verbose
        self.counts = {c: 0 for c in CLASSES}
        self.bad = []
        self.commands = set()
        self.fixtures = {}
        self.env = dict(os.environ)
        self.env.pop("AUVDX_NO_GNUPLOT", None)
        self.env["AUVDX_DATA_DIR"] = self.data

    # --- running ----------------------------------------------------------------------------
    def run(self, argv, cwd, timeout=300, setup=None):
        t0 = time.time()
        p = subprocess.Popen([self.auvdx] + argv, cwd=cwd, env=self.env, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             preexec_fn=setup, start_new_session=True)
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            out, err = p.communicate()
            return -999, out.decode(errors="replace"), err.decode(errors="replace"), time.time() - t0
        return p.returncode, out.decode(errors="replace"), err.decode(errors="replace"), time.time() - t0

    def fixture(self, name, argv):
        """A study directory made once by a valid command and copied for each case."""
        if name not in self.fixtures:
            d = os.path.join(self.root, "fixtures", name)
            if not os.path.isdir(d):
                os.makedirs(os.path.dirname(d), exist_ok=True)
                rc, _, err, _ = self.run([a.replace("{OUT}", d) for a in argv], self.root)
                if rc != 0:
                    raise SystemExit(f"probe: fixture {name} failed ({rc}): {err}")
            self.fixtures[name] = d
        return self.fixtures[name]

    def copy_of(self, fixture, into):
        shutil.copytree(fixture, into, symlinks=True)
        for lock in [os.path.join(into, ".auvdx.lock")]:
            if os.path.exists(lock):
                os.remove(lock)
        return into

    # --- one case ---------------------------------------------------------------------------
    def case(self, name, command, argv, expect, names=(), out=None, prepare=None, check=None,
             victims=(), rlimit=None, timeout=300):
        """Runs one case. expect: 0, 1 or 2 (or a tuple of allowed codes); names: what the
        message of a refusal must contain; out: the --out the command was given (relative to
        the case directory); prepare(dir): builds the case's inputs; check(dir, rc, out, err):
        returns (class, sentence) for a wrong result, or None; victims: files (relative) that
        must survive unchanged."""
        self.commands.add(command)
        d = os.path.join(self.root, "cases", re.sub(r"[^A-Za-z0-9_.-]+", "_", name))
        if os.path.exists(d):
            shutil.rmtree(d)
        os.makedirs(os.path.join(d, "outside"))
        for i in range(3):
            with open(os.path.join(d, "outside", f"canary-{i}.txt"), "w") as f:
                f.write(f"canary {i}\n")
        if prepare:
            prepare(d)
        argv = [a.replace("{D}", d).replace("{DATA}", self.data) for a in argv]
        out_abs = os.path.join(d, out) if out else None
        out_existed = out_abs is not None and os.path.exists(out_abs)
        watched = {os.path.join(d, "outside")} | {os.path.join(d, v) for v in victims}
        before = hashes_of(watched)
        whole_before = snapshot(d, set())
        problems_before = set(set_problems(d))  # what a case planted on purpose
        setup = None
        if rlimit is not None:
            import resource

            def setup():
                resource.setrlimit(resource.RLIMIT_FSIZE, (rlimit, rlimit))
                signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        rc, sout, serr, secs = self.run(argv, d, timeout=timeout, setup=setup)
        time.sleep(0.05)
        verdict = self.classify(d, rc, sout, serr, expect, names, out_abs, out_existed, watched,
                                before, check, whole_before, problems_before)
        cls, why = verdict
        self.counts[cls] += 1
        if cls in BAD_CLASSES:
            self.bad.append((name, cls, why, rc, serr.strip()[-600:]))
        if self.verbose or cls in BAD_CLASSES:
            print(f"[{cls}] {name} (exit {rc}, {secs:.1f} s){': ' + why if why else ''}",
                  flush=True)
            if self.verbose and serr.strip():
                print("    " + serr.strip().replace("\n", "\n    ")[:800], flush=True)

    def classify(self, d, rc, sout, serr, expect, names, out_abs, out_existed, watched, before,
                 check, whole_before, problems_before):
        if rc < 0 and rc != -999:
            return "uncaught", f"killed by signal {-rc}"
        if rc == -999:
            return "uncaught", "did not finish in time"
        for pat in UNCAUGHT_PATTERNS:
            if re.search(pat, serr, re.MULTILINE):
                return "uncaught", f"stderr matches {pat!r}"
        if gnuplot_children(d):
            return "mixed or lost", "a gnuplot child is still running"
        after = hashes_of(watched)
        if after != before:
            changed = sorted(set(before) ^ set(after) |
                             {k for k in before if k in after and before[k] != after[k]})
            return "silently wrong", "changed outside --out: " + ", ".join(
                os.path.relpath(c, d) for c in changed[:4])
        problems = [x for x in set_problems(d) if x not in problems_before]
        if problems:
            return "mixed or lost", "; ".join(problems[:3])
        allowed = expect if isinstance(expect, tuple) else (expect,)
        if rc not in allowed:
            if rc == 0:
                return "silently wrong", f"exit 0, expected {allowed}"
            if 2 in allowed and rc == 1:
                return "unclear", "exit 1 (a failure) where bad input (exit 2) was expected"
            return "unclear", f"exit {rc}, expected {allowed}"
        if rc == 2:
            if out_abs is not None and not out_existed and os.path.exists(out_abs):
                return "mixed or lost", "a refused command created its --out"
            whole_after = snapshot(d, set())
            wrote = sorted(k for k in set(whole_before) | set(whole_after)
                           if whole_before.get(k) != whole_after.get(k) and
                           not k.endswith(".auvdx.lock"))
            if wrote:
                return "mixed or lost", "a refused command changed " + ", ".join(
                    os.path.relpath(w, d) for w in wrote[:4])
            low = serr.lower()
            missing = [n for n in names if n.lower() not in low]
            if missing:
                return "unclear", "the message does not name " + ", ".join(
                    repr(m) for m in missing)
        if check:
            res = check(d, rc, sout, serr)
            if res:
                return res
        return ("clean refusal" if rc == 2 else "correct result"), ""

    def summary(self):
        total = sum(self.counts.values())
        print(f"probe: {total} cases over {len(self.commands)} commands "
              f"({', '.join(sorted(self.commands))})")
        for c in CLASSES:
            print(f"  {c:15s} {self.counts[c]}")
        for name, cls, why, rc, err in self.bad:
            print(f"  - [{cls}] {name}: {why} (exit {rc})")
        bad = sum(self.counts[c] for c in BAD_CLASSES)
        print(f"probe: {total - bad} cases as they should be, {bad} not")
        return 1 if bad else 0


# --- helpers for cases ---------------------------------------------------------------------

def edit_json(path, f):
    with open(path) as fh:
        j = json.load(fh)
    f(j)
    with open(path, "w") as fh:
        json.dump(j, fh)


def edit_text(path, f):
    with open(path) as fh:
        t = fh.read()
    with open(path, "w") as fh:
        fh.write(f(t))


def sql(path, *statements):
    con = sqlite3.connect(path)
    try:
        for s in statements:
            con.execute(s)
        con.commit()
    finally:
        con.close()


def no_file(rel):
    def check(d, rc, out, err):
        if os.path.exists(os.path.join(d, rel)):
            return "silently wrong", f"{rel} was created"
        return None
    return check


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("auvdx")
    ap.add_argument("data")
    ap.add_argument("--keep", help="work in this directory and keep it")
    ap.add_argument("--only", help="run only the cases whose name contains this")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args()
    from cases import add_cases  # the case list lives beside this file
    probe = Probe(a.auvdx, a.data, a.keep, a.verbose)
    try:
        add_cases(probe, a.only)
    finally:
        if not a.keep:
            shutil.rmtree(probe.root, ignore_errors=True)
    return probe.summary()


if __name__ == "__main__":
    sys.exit(main())
