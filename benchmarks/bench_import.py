"""Start-up cost of ``import invpose`` and of ``invpose --help``, against ``import numpy``.

Each row is the median (and the minimum) wall time of ``--runs`` fresh interpreters
(``python -c ...``), after one warm-up run that fills the caches; the first row is the bare interpreter.
By default the subprocesses may write bytecode (to a temporary ``PYTHONPYCACHEPREFIX``, so the tree
stays clean), as an installed package has it; ``--no-bytecode`` measures the source being compiled on
every import (what ``PYTHONDONTWRITEBYTECODE=1`` gives in a development checkout).

Then the heavy libraries that each start-up imports (the goal: none) and the heaviest modules of one
``python -X importtime -c "import invpose"`` run, by cumulative and by self time.

``--baseline SRC`` adds the rows of another checkout's ``src`` folder (put first on ``PYTHONPATH``), e.g.
an older commit from ``git archive COMMIT src | tar x -C /tmp/before``, measured in the same run.

Run: ``python benchmarks/bench_import.py [--runs 7] [--top 12] [--no-bytecode] [--baseline /tmp/before/src]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

#: Libraries that ``import invpose`` should not import (each costs tens to hundreds of ms, or is optional).
HEAVY = ("scipy", "trimesh", "nibabel", "kingdon", "sympy", "IPython", "anywidget", "rich", "SimpleITK",
         "pydicom", "matplotlib", "dask", "distributed", "pyarrow", "cv2", "numba", "tifffile", "PIL", "imageio")

CASES = (
    ("python -c pass", "pass"),
    ("import numpy", "import numpy"),
    ("import invpose", "import invpose"),
    ("invpose --help", "from invpose.cli import build_parser; build_parser().format_help()"),
)


def _env(bytecode: bool, cache_dir: str, src: str | None = None) -> dict[str, str]:
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(src), *filter(None, [env.get("PYTHONPATH")])])
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.pop("PYTHONPROFILEIMPORTTIME", None)
    if bytecode:
        env["PYTHONPYCACHEPREFIX"] = cache_dir
    else:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _times(code: str, env: dict[str, str], runs: int) -> tuple[list[float], list[float]]:
    """Wall and CPU (user + system) times (s) of ``runs`` fresh ``python -c code`` processes, after one
    unmeasured warm-up. CPU time is what a busy machine disturbs least (no waiting for a core)."""
    wall, cpu = [], []
    for i in range(runs + 1):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], env=env, check=True, stdout=subprocess.DEVNULL)
        t1 = time.perf_counter()
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if i:
            wall.append(t1 - t0)
            cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return wall, cpu


def _heavy_imported(code: str, env: dict[str, str]) -> list[str]:
    probe = f"{code}\nimport sys\nprint(' '.join(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))"
    out = subprocess.run([sys.executable, "-c", probe], env=env, check=True, capture_output=True, text=True)
    return out.stdout.split()


def _importtime(code: str, env: dict[str, str]) -> list[tuple[int, int, str]]:
    """(self us, cumulative us, module) of one ``-X importtime`` run."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", code], env=env, check=True,
                         capture_output=True, text=True).stderr
    rows = []
    for line in out.splitlines():
        if line.startswith("import time:") and "self [us]" not in line:
            own, cumulative, name = line.removeprefix("import time:").split("|")
            rows.append((int(own), int(cumulative), name.strip()))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=7, help="fresh interpreters per row (default 7)")
    ap.add_argument("--top", type=int, default=12, help="modules listed by cumulative and by self time")
    ap.add_argument("--no-bytecode", action="store_true", help="compile the sources on every import")
    ap.add_argument("--baseline", metavar="SRC", help="also time the invpose package in this src folder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as cache_dir:
        env = _env(not args.no_bytecode, cache_dir)
        mode = "no bytecode cache" if args.no_bytecode else "bytecode cached"
        print(f"start-up: median (min) wall time of {args.runs} fresh interpreters and their median CPU time, {mode}, "
              f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}\n")
        medians = {}
        cases = [(label, code, env) for label, code in CASES]
        if args.baseline:
            base = _env(not args.no_bytecode, cache_dir, args.baseline)
            cases += [(f"{label} (base)", code, base) for label, code in CASES if "invpose" in label]
        print(f"{'command':<21} {'median s':>9} {'min s':>7} {'/ numpy':>8} {'cpu s':>7}  heavy libraries imported")
        for label, code, case_env in cases:
            t, cpu = _times(code, case_env, args.runs)
            medians[label] = statistics.median(t)
            ratio = f"{medians[label] / medians['import numpy']:8.2f}" if "import numpy" in medians else f"{'':8}"
            heavy = (" ".join(_heavy_imported(code, case_env)) or "none") if "invpose" in label else ""
            print(f"{label:<21} {medians[label]:9.3f} {min(t):7.3f} {ratio} {statistics.median(cpu):7.3f}  {heavy}")
        extra = medians["import invpose"] - medians["import numpy"]
        print(f"\nimport invpose costs {extra:.3f} s on top of import numpy (goal: import invpose < 0.3 s)\n")
        rows = _importtime("import invpose", env)
        own_ms = sum(r[0] for r in rows if r[2].split(".")[0] == "invpose") / 1e3
        print(f"invpose's own modules (self time, summed): {own_ms:.1f} ms of {rows[-1][1] / 1e3:.1f} ms in all\n")
        top_level = [r for r in rows if "." not in r[2] or r[2].startswith("invpose.")]
        print(f"heaviest modules of `import invpose` (one -X importtime run, ms)\n{'cumulative':>10}  module")
        for _own, cumulative, name in sorted(top_level, key=lambda r: -r[1])[: args.top]:
            print(f"{cumulative / 1e3:10.1f}  {name}")
        print(f"\n{'self':>10}  module")
        for own, _cumulative, name in sorted(rows, key=lambda r: -r[0])[: args.top]:
            print(f"{own / 1e3:10.1f}  {name}")


if __name__ == "__main__":
    main()
