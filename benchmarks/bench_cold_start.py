"""First run (empty numba cache) and later run of mintraj's commands: wall and CPU time.

Run by hand from the repository root:

    PYTHONPATH=src python benchmarks/bench_cold_start.py [--commands profile,profile-off,racetrack]

Each command runs as ``python -m mintraj ...`` in a fresh process twice
against one new, empty NUMBA_CACHE_DIR: the first run compiles every kernel
it needs, the second loads them from that cache.  The package's own cache
beside the sources is not touched.  CPU time is the child's user + system
time.  The load average (``uptime``) is printed before and after each
command: wall times taken at a load above the number of cores are longer
than a quiet machine's, CPU times much less so.

- ``profile``: ``mintraj profile DEMO.json`` (the demo path of
  ``mintraj.geometry.demo_path``, paper limits, default ``--polish auto``);
- ``profile-off``: the same with ``--polish off``;
- ``readme-path``: ``mintraj profile`` on the README's example path file;
- ``racetrack``: ``mintraj racetrack`` (default track) into a temporary folder.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]

README_PATH = {"segments": [
    {"type": "line", "start": [0.0, 0.0], "end": [2.0, 0.0]},
    {"type": "bezier", "control_points": [[2.0, 0.0], [2.8, 0.0], [3.2, 0.0],
                                          [4.0, 0.0], [4.0, 1.2], [4.0, 2.0]]},
    {"type": "line", "start": [4.0, 2.0], "end": [4.0, 4.0]},
]}


def load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def run(args: list[str], env: dict) -> tuple[float, float, int]:
    """Wall and CPU seconds of one ``python -m mintraj ARGS`` process, and its exit status."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "mintraj", *args], env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        print(proc.stderr, file=sys.stderr)
    return wall, cpu, proc.returncode


def commands(work: FsPath, env: dict) -> dict[str, list[str]]:
    demo = work / "demo.json"
    # written by a child process with a cache of its own (building the demo
    # path compiles geometry kernels)
    subprocess.run([sys.executable, "-c", "import sys; from mintraj.geometry import demo_path; "
                    "demo_path().to_json(sys.argv[1])", str(demo)], check=True,
                   env=dict(env, NUMBA_CACHE_DIR=str(work / "numba-cache-setup")))
    readme = work / "readme.json"
    readme.write_text(json.dumps(README_PATH))
    return {
        "profile": ["profile", str(demo), "--quiet"],
        "profile-off": ["profile", str(demo), "--polish", "off", "--quiet"],
        "readme-path": ["profile", str(readme), "--quiet"],
        "racetrack": ["racetrack", "--out", str(work / "racetrack-out"), "--quiet"],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--commands", default="profile,profile-off,racetrack",
                    help="comma-separated: profile, profile-off, readme-path, racetrack")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="mintraj-coldstart-") as tmp:
        work = FsPath(tmp)
        base_env = dict(os.environ)
        base_env["PYTHONPATH"] = os.pathsep.join(
            [str(ROOT / "src")] + [p for p in base_env.get("PYTHONPATH", "").split(os.pathsep) if p])
        table = commands(work, base_env)
        wanted = [c.strip() for c in args.commands.split(",") if c.strip()]
        unknown = [c for c in wanted if c not in table]
        if unknown:
            ap.error(f"unknown command(s) {', '.join(unknown)}; choose from {', '.join(table)}")
        print(f"{'command':12s} {'first wall':>10s} {'first CPU':>10s} {'later wall':>10s} "
              f"{'later CPU':>10s}  load before / after")
        status = 0
        for name in wanted:
            cache = work / f"numba-cache-{name}"
            cache.mkdir()
            env = dict(base_env, NUMBA_CACHE_DIR=str(cache))
            load0 = load()
            w1, c1, r1 = run(table[name], env)
            w2, c2, r2 = run(table[name], env)
            status |= r1 | r2
            print(f"{name:12s} {w1:9.1f}s {c1:9.1f}s {w2:9.1f}s {c2:9.1f}s  {load0} / {load()}"
                  + ("" if r1 == r2 == 0 else f"  (exit status {r1}, {r2})"), flush=True)
    return 1 if status else 0


if __name__ == "__main__":
    sys.exit(main())
