#!/usr/bin/env python3
"""MPI runs of lincov (issue 17): the same bytes as one process, faults, Ctrl-C.

Usage: mpi_test.py LINCOV SOURCE_DIR CASE, CASE one of sweep, circumlunar, validate, fault,
interrupt (one CTest each). Each runs `mpirun --oversubscribe --allow-run-as-root -n N` (CI runs
as root; 2 cores here, so 3 ranks oversubscribe) and compares with the same binary run without
mpirun (one rank). Every subprocess is bounded by a timeout, so a hung rank fails the test
instead of hanging it.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MPIRUN = ["mpirun", "--oversubscribe", "--allow-run-as-root"]
# Seconds: a sweep of 3 points with 100 entry samples takes ~3 s here, a 30-sample circumlunar
# run ~20 s (2 cores shared by 3 ranks): 300 s only stops a hang.
TIMEOUT_S = 300


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, **kw)


def tree(d):
    """Every file under d, by relative path, with its bytes."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(Path(d).rglob("*"))
            if p.is_file()}


def same_trees(a, b):
    ta, tb = tree(a), tree(b)
    if ta.keys() != tb.keys():
        sys.exit(f"FAIL: files differ: {sorted(ta.keys() ^ tb.keys())}")
    for k in ta:
        if ta[k] != tb[k]:
            sys.exit(f"FAIL: {k} differs between 1 process and mpirun")
    if not ta:
        sys.exit("FAIL: no files written")
    print(f"ok: {len(ta)} files byte-identical")


def check(cond, what, result=None):
    if not cond:
        extra = f"\nstdout:\n{result.stdout}\nstderr:\n{result.stderr}" if result else ""
        sys.exit(f"FAIL: {what}{extra}")


def compare_dirs(lincov, args, tmp, ranks, out_flag="-o"):
    one = run([lincov] + args + [out_flag, f"{tmp}/one"])
    check(one.returncode == 0, "1-process run failed", one)
    many = run(MPIRUN + ["-n", str(ranks), lincov] + args + [out_flag, f"{tmp}/many"])
    check(many.returncode == 0, f"mpirun -n {ranks} failed", many)
    # Rank 0 alone prints: the same stdout as one process (the lines name the directory).
    check(many.stdout.replace("many", "one") == one.stdout, "stdout differs", many)
    same_trees(f"{tmp}/one", f"{tmp}/many")


def case_sweep(lincov, src, tmp):
    compare_dirs(lincov, ["sweep", f"{src}/configs/mclean1966.yaml", "--vary",
                          "errors.cutoff_sigma_mps=0.05:0.2:0.05", "--set", "entry.samples=100",
                          "--threads", "2"], tmp, 3)


def case_circumlunar(lincov, src, tmp):
    compare_dirs(lincov, ["run", f"{src}/configs/levine1963.yaml", "--set",
                          "monte_carlo.samples=30", "--set", "report.geometry_points=2", "--set",
                          "report.geometry_mc_samples=4", "--threads", "1"], tmp, 3)


def case_validate(lincov, src, tmp):
    args = ["validate", f"{src}/configs/mclean1966.yaml", "--samples", "20", "--set",
            "entry.samples=100", "--threads", "2"]
    one = run([lincov] + args + ["--json", f"{tmp}/one.json"])
    check(one.returncode == 0, "1-process validate failed", one)
    many = run(MPIRUN + ["-n", "3", lincov] + args + ["--json", f"{tmp}/many.json"])
    check(many.returncode == 0, "mpirun validate failed", many)
    check(not Path(f"{tmp}/one.json").samefile(f"{tmp}/many.json"), "distinct files")
    # wall_s is the run's wall time, the one field that may differ; every other byte may not.
    a = Path(f"{tmp}/one.json").read_text().splitlines()
    b = Path(f"{tmp}/many.json").read_text().splitlines()
    strip = lambda lines: [l for l in lines if '"wall_s"' not in l]
    check(strip(a) == strip(b), "validate.json differs between 1 process and mpirun")
    check(json.loads("\n".join(b))["samples"] == 20, "20 samples")
    print("ok: validate.json identical but for wall_s")


def case_fault(lincov, src, tmp):
    # Point 3 (held by rank 1 of 2: blocks [1, 2], [3]) has a sextant error of 1e12 arcsec:
    # its filter goes NaN, a numerical failure (exit 1).
    args = ["sweep", f"{src}/configs/mclean1966.yaml", "--vary",
            "errors.observation_base_sigma_arcsec=10,20,1e12", "--set", "entry.samples=50",
            "--threads", "1"]
    one = run([lincov] + args + ["-o", f"{tmp}/one"])
    check(one.returncode == 1, "1 process: exit 1 expected", one)
    many = run(MPIRUN + ["-n", "2", lincov] + args + ["-o", f"{tmp}/many"])
    check(many.returncode == one.returncode, "mpirun: the same exit status expected", many)
    check("sweep point 3" in many.stderr and "1e12" in many.stderr, "point 3 named", many)
    check(many.stderr.count("numerical failure at sweep point") == 1, "rank 0 alone says so",
          many)
    print("ok: failing point named, exit", many.returncode)


def rank_wrapper(status_dir, cmd):
    """Runs as each rank under mpirun: runs lincov, records its exit status per rank. Ignores
    SIGTERM/SIGINT itself (lincov installs its own handlers)."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    rank = os.environ.get("OMPI_COMM_WORLD_RANK", "x")
    child = subprocess.Popen(cmd)
    # The test interrupts only once every rank's lincov has started (a loaded CI machine once
    # took over 4 s to start the second rank, which then was not running when the signal came).
    Path(status_dir, f"started{rank}").write_text(str(child.pid))
    rc = child.wait()
    Path(status_dir, f"rank{rank}").write_text(str(rc))
    return rc


def case_interrupt(lincov, src, tmp):
    cfg = f"{src}/configs/mclean1966.yaml"
    base = ["sweep", cfg, "--set", "entry.samples=50", "--threads", "1", "-o", f"{tmp}/rep"]
    first = run([lincov] + base + ["--vary", "errors.cutoff_sigma_mps=0.1"])
    check(first.returncode == 0, "previous report", first)
    before = tree(f"{tmp}/rep")
    status = Path(tmp, "status")
    status.mkdir()
    # 1000 points: minutes of work even at 20+ points/s, so the interrupt lands mid-sweep.
    long_sweep = base + ["--vary", "errors.cutoff_sigma_mps=0.001:1:0.001"]
    p = subprocess.Popen(MPIRUN + ["-n", "2", sys.executable, __file__, "--rank-wrapper",
                                   str(status), lincov] + long_sweep,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + TIMEOUT_S
    while not all(Path(status, f"started{r}").exists() for r in (0, 1)):
        if p.poll() is not None or time.monotonic() > deadline:
            sys.exit(f"FAIL: the ranks did not start (mpirun status {p.poll()})")
        time.sleep(0.1)
    # Both ranks run lincov; 2 s more puts them past MPI_Init (< 1 s here) and into the points
    # (the sweep takes minutes), where the interrupt has to reach the computation.
    time.sleep(2)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        sys.exit("FAIL: mpirun did not end within 60 s of SIGINT")
    ranks = {f.name: f.read_text() for f in status.iterdir() if f.name.startswith("rank")}
    check(ranks == {"rank0": "130", "rank1": "130"},
          f"every rank ends with 130, got {ranks} (mpirun {p.returncode})\n{err}")
    # Open MPI 4.1's mpirun itself exits 1 after it forwarded the interrupt as SIGTERM.
    check(p.returncode != 0, "mpirun exits non-zero")
    check(tree(f"{tmp}/rep") == before, "the previous report is intact")
    print(f"ok: ranks {ranks}, mpirun {p.returncode}, previous report intact")


def main():
    if sys.argv[1] == "--rank-wrapper":
        return rank_wrapper(sys.argv[2], sys.argv[3:])
    lincov, src, case = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as tmp:
        globals()["case_" + case](lincov, src, tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
