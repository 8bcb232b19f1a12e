"""The cases of the command-surface probe (probe.py): every subcommand, with valid runs, bad
input, hostile study directories, planted journals, foreign stores, exhausted disks and MPI."""

import glob
import os
import shutil
import signal
import sqlite3
import subprocess
import time

from probe import edit_json, edit_text, gnuplot_children, no_file, sql, write

LINEAR = "{DATA}/scenarios/qv-linear.yaml"
COMPLEX = "{DATA}/scenarios/qv-complex-1.yaml"
COEFFS = "{DATA}/uncertainty/coefficients-20pct.yaml"
GROUPS = "{DATA}/uncertainty/groups-6.yaml"
GAINS_QV = "{DATA}/gains/eq26-qv-linear.yaml"
SPACE = "{DATA}/spaces/gains-qv.yaml"
INJECT = "m'\nsystem 'touch {D}/outside/PWNED'\nset xlabel 'x"


def add_cases(p, only=None):
    data = p.data

    def d(text):
        return text.replace("{DATA}", data)

    sweep2d = p.fixture("sweep2d", [d(a) for a in [
        "sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0:0.2:3", "--jobs", "2",
        "--out", "{OUT}"]])
    sweep1d = p.fixture("sweep1d", [d(a) for a in [
        "sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0.1", "--jobs", "2",
        "--out", "{OUT}"]])
    mc = p.fixture("mc", [d(a) for a in [
        "montecarlo", "--scenario", LINEAR, "--uncertainty", COEFFS, "--samples", "8",
        "--jobs", "2", "--out", "{OUT}"]])
    mc_args = [d(a) for a in ["montecarlo", "--scenario", LINEAR, "--uncertainty", COEFFS,
                              "--samples", "8", "--jobs", "2"]]
    mc16_args = [a if a != "8" else "16" for a in mc_args]
    shard1 = p.fixture("mc-shard1", mc_args + ["--threshold", "RMS_e_L<=5", "--shard", "1/2",
                                               "--out", "{OUT}"])
    shard2 = p.fixture("mc-shard2", mc_args + ["--threshold", "RMS_e_L<=5", "--shard", "2/2",
                                               "--out", "{OUT}"])
    shard2_thr = p.fixture("mc-shard2-thr", mc_args + ["--threshold", "RMS_e_L<=0.01",
                                                       "--shard", "2/2", "--out", "{OUT}"])
    mc5 = p.fixture("mc-thr5", mc_args + ["--threshold", "RMS_e_L<=5", "--out", "{OUT}"])
    morris = p.fixture("morris", [d(a) for a in [
        "sensitivity", "--method", "morris", "--scenario", LINEAR, "--controllers", "qv",
        "--uncertainty", GROUPS, "--trajectories", "4", "--jobs", "2", "--out", "{OUT}"]])

    def case(name, command, argv, expect, **kw):
        if only and only not in name:
            return
        p.case(name, command, argv, expect, **kw)

    def copy(fixture, rel="S"):
        return lambda dd: p.copy_of(fixture, os.path.join(dd, rel))

    # --- top level ------------------------------------------------------------------------
    case("version", "auvdx", ["--version"], 0)
    case("help", "auvdx", ["--help"], 0)
    case("unknown subcommand", "auvdx", ["simualte"], 2, names=["simualte", "simulate"])
    case("no subcommand", "auvdx", [], 2, names=["simulate"])
    for sub in ["simulate", "tune", "reproduce", "sweep", "report", "montecarlo", "sensitivity",
                "merge"]:
        case(f"{sub} --help", sub, [sub, "--help"], 0,
             check=lambda dd, rc, out, err: None if "Examples" in out else
             ("unclear", "--help has no examples"))

    # --- simulate ---------------------------------------------------------------------------
    case("simulate ok", "simulate", ["simulate", "--scenario", LINEAR, "--out", "O"], 0)
    case("simulate missing scenario", "simulate",
         ["simulate", "--scenario", "nope.yaml", "--out", "O"], 2, names=["nope.yaml"], out="O")
    case("simulate --out empty", "simulate", ["simulate", "--scenario", LINEAR, "--out", ""], 2,
         names=["--out"])
    case("simulate --dt > --duration", "simulate",
         ["simulate", "--scenario", LINEAR, "--dt", "5", "--duration", "1", "--out", "O"], 2,
         names=["--dt", "--duration"], out="O")
    case("simulate --duration 1e6", "simulate",
         ["simulate", "--scenario", LINEAR, "--duration", "1e9", "--out", "O"], 2,
         names=["--duration"], out="O")
    case("simulate --xg empty", "simulate", ["simulate", "--scenario", LINEAR, "--xg", "",
                                             "--out", "O"], 2, names=["--xg"], out="O")
    case("simulate over a montecarlo set", "simulate",
         ["simulate", "--scenario", LINEAR, "--out", "S"], 2, names=["montecarlo"],
         prepare=copy(mc), victims=["S/samples.csv", "S/report.html"])

    def plant_journal(dd):
        write(os.path.join(dd, "victim.txt"), "victim\n")
        os.makedirs(os.path.join(dd, "O", ".previous-99999"))
        write(os.path.join(dd, "O", ".previous-99999", ".old-set-aside"), "\n")
        write(os.path.join(dd, "O", ".staging-99999", "manifest.json"),
              '{"format":"auvdx-output-set-1","command":"auvdx simulate","transaction":"99999",'
              f'"files":["../victim.txt","{dd}/outside/canary-0.txt"]}}')
    case("simulate planted journal", "simulate", ["simulate", "--scenario", LINEAR, "--out", "O"],
         (0, 2), prepare=plant_journal, victims=["victim.txt"])

    def plant_symlink_manifest(dd):
        os.makedirs(os.path.join(dd, "O"))
        os.symlink(os.path.join(dd, "outside"), os.path.join(dd, "O", "lnk"))
        write(os.path.join(dd, "O", "manifest.json"),
              '{"format":"auvdx-output-set-1","command":"auvdx simulate","transaction":"1",'
              '"files":["lnk/canary-1.txt","../outside/canary-2.txt"]}')
    case("simulate manifest through a symlink", "simulate",
         ["simulate", "--scenario", LINEAR, "--out", "O"], (0, 2), prepare=plant_symlink_manifest)

    case("simulate file size limit", "simulate",
         ["simulate", "--scenario", LINEAR, "--out", "O"], 1, rlimit=8192,
         check=no_file("O/manifest.json"))

    # --- reproduce --------------------------------------------------------------------------
    case("reproduce one case", "reproduce",
         ["reproduce", "--cases", "qv-linear", "--no-figures", "--out", "O"], 0)
    case("reproduce planted journal", "reproduce",
         ["reproduce", "--cases", "qv-linear", "--no-figures", "--out", "O"], (0, 2),
         prepare=plant_journal, victims=["victim.txt"])
    case("reproduce unknown case", "reproduce", ["reproduce", "--cases", "qv-lin", "--out", "O"],
         2, names=["--cases", "qv-lin"], out="O")

    def foreign_table(dd):
        write(os.path.join(dd, "A", "table2.md"), "my own notes\n")
    case("reproduce --readme-assets over a foreign file", "reproduce",
         ["reproduce", "--cases", "qv-linear", "--no-figures", "--readme-assets", "A", "--out",
          "O"], 2, names=["table2.md"], prepare=foreign_table, victims=["A/table2.md"])

    # --- tune -------------------------------------------------------------------------------
    case("tune tiny", "tune", ["tune", "--scenario", LINEAR, "--space", SPACE, "--method",
                               "heuristic", "--budget", "6", "--duration", "20", "--out", "O"], 0)
    case("tune over a montecarlo set", "tune",
         ["tune", "--scenario", LINEAR, "--space", SPACE, "--method", "heuristic", "--budget", "6",
          "--duration", "20", "--out", "S"], 2, names=["montecarlo", "--replace"],
         prepare=copy(mc))
    case("tune unknown method", "tune", ["tune", "--scenario", LINEAR, "--space", SPACE,
                                         "--method", "magic", "--out", "O"], 2,
         names=["--method", "magic"], out="O")

    # --- sweep ------------------------------------------------------------------------------
    case("sweep --zg empty", "sweep", ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3",
                                       "--zg", "", "--out", "O"], 2, names=["--zg"], out="O")
    case("sweep bad --retune-method", "sweep",
         ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0", "--retune", SPACE,
          "--retune-method", "magic", "--out", "O"], 2, names=["--retune-method"], out="O")
    case("sweep --shard empty", "sweep", ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3",
                                          "--zg", "0", "--shard", "", "--out", "O"], 2,
         names=["--shard"], out="O")
    case("sweep huge grid", "sweep", ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:100000",
                                      "--zg", "0:0.2:100000", "--out", "O"], 2,
         names=["--xg"], out="O")

    def foreign_store(dd):
        os.makedirs(os.path.join(dd, "O"))
        sql(os.path.join(dd, "O", "store.sqlite"), "CREATE TABLE customers(name TEXT)",
            "INSERT INTO customers VALUES ('alice')")
    def store_untouched(dd, rc, out, err):
        con = sqlite3.connect(os.path.join(dd, "O", "store.sqlite"))
        try:
            tables = [r[0] for r in con.execute("SELECT name FROM sqlite_master")]
        finally:
            con.close()
        return None if tables == ["customers"] else ("silently wrong", f"tables now {tables}")
    case("sweep over a foreign sqlite file", "sweep",
         ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0", "--out", "O"], 2,
         names=["store.sqlite", "not an auvdx store"], prepare=foreign_store,
         check=store_untouched)

    def foreign_runs(dd):
        p.copy_of(sweep2d, os.path.join(dd, "O"))
        sql(os.path.join(dd, "O", "store.sqlite"), "DROP TABLE runs",
            "CREATE TABLE runs(point INTEGER PRIMARY KEY, x TEXT)")
    case("sweep over a foreign runs table", "sweep",
         ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0:0.2:3", "--out", "O"],
         2, names=["store.sqlite"], prepare=foreign_runs)

    def symlink_store(dd):
        os.makedirs(os.path.join(dd, "O"))
        os.symlink("/dev/null", os.path.join(dd, "O", "store.sqlite"))
    case("sweep store is a symlink to /dev/null", "sweep",
         ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0", "--out", "O"], 2,
         names=["store.sqlite"], prepare=symlink_store)

    def copied_record(dd):
        p.copy_of(sweep2d, os.path.join(dd, "O"))
        db = os.path.join(dd, "O", "store.sqlite")
        con = sqlite3.connect(db)
        rec = con.execute("SELECT record FROM runs WHERE point = 1").fetchone()[0]
        con.execute("UPDATE runs SET record = ? WHERE point = 0", (rec,))
        con.commit()
        con.close()
        for f in glob.glob(os.path.join(dd, "O", "*.csv")) + [os.path.join(dd, "O", "summary.json")]:
            os.remove(f)
        os.remove(os.path.join(dd, "O", "manifest.json"))
    def same_as_fixture(rel, fixture, name):
        def check(dd, rc, out, err):
            a = open(os.path.join(dd, rel, name), "rb").read()
            b = open(os.path.join(fixture, name), "rb").read()
            return None if a == b else ("silently wrong", f"{name} differs from a clean run")
        return check
    case("sweep resume with a record copied onto another point", "sweep",
         ["sweep", "--scenario", LINEAR, "--xg", "-0.1:0.1:3", "--zg", "0:0.2:3", "--jobs", "2",
          "--out", "O"], 0, prepare=copied_record,
         check=same_as_fixture("O", sweep2d, "sweep.csv"))

    # --- report -----------------------------------------------------------------------------
    case("report ok", "report", ["report", "S"], 0, prepare=copy(sweep2d))

    def inject_unit(dd):
        p.copy_of(sweep2d, os.path.join(dd, "S"))
        edit_json(os.path.join(dd, "S", "summary.json"),
                  lambda j: j["axes"][0].__setitem__("unit", INJECT.replace("{D}", dd)))
    case("report axis unit injection", "report", ["report", "S"], (0, 2), prepare=inject_unit,
         check=no_file("outside/PWNED"))

    def inject_controller(dd):
        p.copy_of(sweep1d, os.path.join(dd, "S"))
        edit_text(os.path.join(dd, "S", "sweep.csv"),
                  lambda t: t.replace(",cl,", f",cl' ; system 'touch {dd}/outside/PWNED' ; x=',"))
    case("report controller name injection", "report", ["report", "S"], (0, 2),
         prepare=inject_controller, check=no_file("outside/PWNED"))
    case("report hidden --out", "report", ["report", "S", "--out", "S/.hidden.html"], 2,
         names=["--out"], prepare=copy(sweep2d))
    case("report of a montecarlo dir", "report", ["report", "S"], 2, names=["montecarlo"],
         prepare=copy(mc))
    case("report file size limit", "report", ["report", "S"], 1, prepare=copy(sweep2d),
         rlimit=8192, check=no_file("S/report.html"))

    dmaps = p.fixture("dmaps", [d(a) for a in [
        "sensitivity", "--method", "local", "--scenario", LINEAR, "--grid", "x_g=-0.1:0.1:3",
        "--grid", "z_g=0:0.2:3", "--jobs", "2", "--out", "{OUT}"]])

    def inject_derivative_unit(dd):
        p.copy_of(sweep2d, os.path.join(dd, "S"))
        p.copy_of(dmaps, os.path.join(dd, "G"))
        edit_json(os.path.join(dd, "G", "summary.json"),
                  lambda j: j["axes"][1].__setitem__("unit", INJECT.replace("{D}", dd)))
    case("report --derivatives with an injected unit", "report",
         ["report", "S", "--derivatives", "G"], (0, 2), prepare=inject_derivative_unit,
         check=no_file("outside/PWNED"))

    def interrupted_commit(dd):
        p.copy_of(sweep2d, os.path.join(dd, "S"))
        os.makedirs(os.path.join(dd, "S", ".previous-4242"))
        write(os.path.join(dd, "S", ".previous-4242", "summary.json"), "{}")
    case("report of a sweep with an interrupted commit", "report", ["report", "S"], 2,
         names=["auvdx sweep"], prepare=interrupted_commit)

    # --- montecarlo -------------------------------------------------------------------------
    case("montecarlo ok", "montecarlo", mc_args + ["--out", "O"], 0)
    for n in ["1e9", "2147483648", "1e20"]:
        case(f"montecarlo --samples {n}", "montecarlo",
             [d(a) for a in ["montecarlo", "--scenario", LINEAR, "--uncertainty", COEFFS]] +
             ["--samples", n, "--out", "O"], 2, names=["--samples"], out="O")
    case("montecarlo all infeasible", "montecarlo",
         mc_args + ["--threshold", "RMS_e_L<=0", "--out", "O"], 0)

    # A run killed with SIGKILL while it draws its figures leaves no gnuplot behind, and no
    # file of its directory changes after it died; the same command then completes the set.
    survivors = []

    def mtimes(root):
        out = {}
        for base, _, files in os.walk(root):
            for f in files:
                try:
                    out[os.path.join(base, f)] = os.stat(os.path.join(base, f)).st_mtime_ns
                except OSError:
                    out[os.path.join(base, f)] = None
        return out

    def killed_while_drawing(dd):
        argv = [a.replace("{D}", dd) for a in mc16_args + ["--out", "O"]]
        for attempt in range(3):
            proc = subprocess.Popen([p.auvdx] + argv, cwd=dd, env=p.env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            # Kill it the moment a gnuplot child of it is drawing (each attempt a later figure).
            seen = 0
            deadline = time.time() + 20
            while proc.poll() is None and time.time() < deadline:
                if gnuplot_children(dd):
                    seen += 1
                    if seen > 2 * attempt:
                        break
                    time.sleep(0.05)
                time.sleep(0.005)
            if proc.poll() is not None:
                survivors.append(f"attempt {attempt}: the run ended before it drew a figure")
                continue
            proc.kill()
            proc.wait()
            time.sleep(0.3)
            left = gnuplot_children(dd)
            state = mtimes(os.path.join(dd, "O"))
            time.sleep(1.0)
            later = mtimes(os.path.join(dd, "O"))
            if left or state != later:
                survivors.append(f"killed while drawing (attempt {attempt}): {len(left)} gnuplot "
                                 f"left, {len(set(later.items()) - set(state.items()))} files "
                                 "written after the kill")
            for pid in left:
                os.kill(pid, signal.SIGKILL)

    case("montecarlo killed while drawing, then resumed", "montecarlo",
         mc16_args + ["--out", "O"], 0, prepare=killed_while_drawing,
         check=lambda dd, rc, out, err: ("mixed or lost", "; ".join(survivors))
         if survivors else None)

    # --- sensitivity ------------------------------------------------------------------------
    case("sensitivity morris ok", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "morris", "--scenario", LINEAR,
                         "--controllers", "qv", "--uncertainty", GROUPS, "--trajectories", "4",
                         "--jobs", "2", "--out", "O"]], 0)
    case("sensitivity morris over a foreign sqlite file", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "morris", "--scenario", LINEAR,
                         "--controllers", "qv", "--uncertainty", GROUPS, "--trajectories", "4",
                         "--out", "O"]], 2, names=["not an auvdx store"], prepare=foreign_store,
         check=store_untouched)
    case("sensitivity morris 2e9 trajectories", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "morris", "--scenario", LINEAR,
                         "--uncertainty", GROUPS, "--trajectories", "2000000000", "--out", "O"]],
         2, names=["--trajectories"], out="O")
    case("sensitivity sobol 2^30 samples", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "sobol", "--scenario", LINEAR,
                         "--uncertainty", GROUPS, "--samples", "1073741824", "--out", "O"]],
         2, names=["--samples"], out="O")
    case("sensitivity sobol 2e9 bootstrap", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "sobol", "--scenario", LINEAR,
                         "--uncertainty", GROUPS, "--samples", "16", "--bootstrap",
                         "2000000000", "--out", "O"]], 2, names=["--bootstrap"], out="O")
    case("sensitivity local 1e5 x 1e5 grid", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "local", "--scenario", LINEAR,
                         "--grid", "x_g=-0.1:0.1:100000", "--grid", "z_g=0:0.2:100000",
                         "--out", "O"]], 2, names=["--grid"], out="O")
    case("sensitivity local --shard", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "local", "--scenario", LINEAR,
                         "--shard", "1/2", "--out", "O"]], 2, names=["--shard"], out="O")

    def edited_morris_record(dd):
        p.copy_of(morris, os.path.join(dd, "O"))
        db = os.path.join(dd, "O", "store.sqlite")
        con = sqlite3.connect(db)
        (pt, rec), = con.execute("SELECT point, record FROM runs LIMIT 1").fetchall()
        con.execute("UPDATE runs SET record = ? WHERE point = ?",
                    (rec.replace('"v":', '"v":[],"x":'), pt))
        con.commit()
        con.close()
        for f in glob.glob(os.path.join(dd, "O", "*")):
            if os.path.isfile(f) and not os.path.basename(f).startswith("store"):
                os.remove(f)
        shutil.rmtree(os.path.join(dd, "O", "figures"), ignore_errors=True)
    case("sensitivity resume with an edited record", "sensitivity",
         [d(a) for a in ["sensitivity", "--method", "morris", "--scenario", LINEAR,
                         "--controllers", "qv", "--uncertainty", GROUPS, "--trajectories", "4",
                         "--jobs", "2", "--out", "O"]], 0, prepare=edited_morris_record,
         check=same_as_fixture("O", morris, "morris.csv"))

    # --- merge ------------------------------------------------------------------------------
    def shards(*fx):
        def prep(dd):
            for i, f in enumerate(fx):
                p.copy_of(f, os.path.join(dd, f"s{i + 1}"))
        return prep
    case("merge ok", "merge", ["merge", "--out", "M", "s1", "s2"], 0,
         prepare=shards(shard1, shard2), check=same_as_fixture("M", mc5, "summary.json"))
    case("merge with different thresholds", "merge", ["merge", "--out", "M", "s1", "s2"], 2,
         names=["threshold"], prepare=shards(shard1, shard2_thr), out="M")

    def recorded_command(cmd, study):
        def prep(dd):
            shards(shard1, shard2)(dd)
            for s in ["s1", "s2"]:
                sql(os.path.join(dd, s, "store.sqlite"),
                    f"UPDATE metadata SET value = '{cmd}' WHERE key = 'command'",
                    f"UPDATE metadata SET value = '{study}' WHERE key = 'study'")
            write(os.path.join(dd, "A", "table2.md"), "my own notes\n")
        return prep
    case("merge of a store recording reproduce --readme-assets", "merge",
         ["merge", "--out", "M", "s1", "s2"], 2, names=["s1"], out="M",
         prepare=recorded_command('["reproduce","--readme-assets","A"]', "montecarlo"),
         victims=["A/table2.md"])
    case("merge of a store recording simulate", "merge", ["merge", "--out", "M", "s1", "s2"], 2,
         names=["s1"], out="M",
         prepare=recorded_command(f'["simulate","--scenario","{d(LINEAR)}","--out","X"]',
                                  "montecarlo"),
         check=no_file("X"))

    case("merge of one shard of two", "merge", ["merge", "--out", "M", "s1"], 2,
         names=["in no shard"], prepare=shards(shard1), out="M")
    case("merge of a shard given twice", "merge", ["merge", "--out", "M", "s1", "s1"], 2,
         names=["s1"], prepare=shards(shard1), out="M")
    case("merge into a directory holding a store", "merge", ["merge", "--out", "s2", "s1", "s2"],
         2, names=["store.sqlite"], prepare=shards(shard1, shard2))

    def read_only_shards(dd):
        shards(shard1, shard2)(dd)
        for s in ["s1", "s2"]:
            for f in glob.glob(os.path.join(dd, s, "*")):
                os.chmod(f, 0o444)
            os.chmod(os.path.join(dd, s), 0o555)
    case("merge of read-only shards", "merge", ["merge", "--out", "M", "s1", "s2"], 0,
         prepare=read_only_shards)

    # --- MPI --------------------------------------------------------------------------------
    mpirun = shutil.which("mpirun")
    if mpirun:
        saved = p.auvdx

        def mpi(argv):
            return ["--allow-run-as-root", "--oversubscribe", "-np", "2", saved] + argv
        p.auvdx = mpirun
        try:
            case("mpirun merge", "merge", mpi(["merge", "--out", "M", "s1", "s2"]), (0, 2),
                 prepare=shards(shard1, shard2))
            case("mpirun report", "report", mpi(["report", "S"]), (0, 2), prepare=copy(sweep2d))
            case("mpirun simulate", "simulate", mpi(["simulate", "--scenario", d(LINEAR), "--out",
                                                      "O"]), (0, 2))
        finally:
            p.auvdx = saved
