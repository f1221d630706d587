"""Start-up benchmark: the wall time of fresh interpreters running ``import rockflex``,
``rockflex --help`` and ``rockflex simulate section4-foundation --record Northridge --json``
for this checkout and, with ``--baseline PATH`` (another checkout, e.g. an export of an
older commit), for that one too — interleaved run by run, so both see the same machine,
after one warm-up run each (numba's cache, the file cache, the bytecode); medians. Then
the largest entries of ``python -X importtime -c 'import rockflex'`` for both, the import
time of the simulation command by package, and where the time of one simulation goes in
one process. Not a test: prints tables.

    python benchmarks/startup.py [--baseline /path/to/checkout] [--repeats 11] [--top 10]

Each checkout runs with ``PYTHONPATH=<checkout>/src`` and ``python -m rockflex`` (the
console script without the shell wrapper some installations put in front of it). The
bytecode of everything it imports is cached in a folder of its own for the run
(``PYTHONPYCACHEPREFIX``), written by the warm-up whatever ``PYTHONDONTWRITEBYTECODE``
says, as an installed package has its ``.pyc`` files (a checkout run under
``PYTHONDONTWRITEBYTECODE=1`` compiles rockflex's modules in every run instead: about
0.1 s more for a simulation).
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
COMMANDS = {
    "import rockflex": ["-c", "import rockflex"],
    "rockflex --help": ["-m", "rockflex", "--help"],
    "rockflex simulate … --json": ["-m", "rockflex", "simulate", "section4-foundation",
                                   "--record", "Northridge", "--json"],
}
PHASES = """
import time
t0 = time.process_time()
def lap(label, t=[t0]):
    now = time.process_time(); print(f"{label}\\t{now - t[0]:.4f}"); t[0] = now
import rockflex.cli; lap("import rockflex.cli (typer)")
import numpy; lap("import numpy")
import numba; lap("import numba")
import rockflex.simulate; lap("import the engine (numba dispatchers)")
from rockflex.io.systems import load_system
from rockflex.io.records import get_record
system = load_system("section4-foundation"); lap("the system (its modes: numpy)")
record = get_record("Northridge"); lap("the record (h5py)")
import scipy.linalg; lap("scipy.linalg (numba's BLAS check imports it)")
from numba.core.registry import cpu_target
cpu_target.target_context.refresh(); lap("numba's typing and target contexts")
rockflex.simulate(system, record); lap("first simulate (cache load of kernel.run)")
rockflex.simulate(system, record); lap("the simulation itself (second call)")
"""


BYTECODE = {"folder": Path(tempfile.mkdtemp(prefix="rockflex-startup-pyc-"))}


def env_for(checkout: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(checkout / "src"), PYTHONWARNINGS="ignore", NO_COLOR="1",
               PYTHONPYCACHEPREFIX=str(BYTECODE["folder"] / re.sub(r"\W", "_", str(checkout))))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run(checkout: Path, args: list[str]) -> tuple[float, float]:
    """(wall time, CPU time: user + system) of one fresh interpreter, s."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, *args], env=env_for(checkout), capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{checkout}: {' '.join(args)} failed:\n{proc.stderr}")
    return elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def timings(checkouts: dict, repeats: int) -> dict:
    """{(checkout label, command): (median wall time, median CPU time)}, the checkouts
    interleaved run by run."""
    times = {(label, cmd): [] for label in checkouts for cmd in COMMANDS}
    for path in checkouts.values():                                # warm-up
        for args in COMMANDS.values():
            run(path, args)
    for _ in range(repeats):
        for cmd, args in COMMANDS.items():
            for label, path in checkouts.items():
                times[label, cmd].append(run(path, args))
    return {key: tuple(statistics.median(x) for x in zip(*v)) for key, v in times.items()}


def importtime(checkout: Path, repeats: int = 3) -> dict:
    """{module: (median cumulative µs, depth)} of what ``import rockflex`` imports (the
    subtree of ``rockflex`` in ``-X importtime``: not the interpreter's own start-up)."""
    runs: dict = {}
    for _ in range(repeats):
        proc = subprocess.run([sys.executable, "-X", "importtime", "-c", "import rockflex"],
                              env=env_for(checkout), capture_output=True, text=True)
        pending = []
        for line in proc.stderr.splitlines():
            m = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( *)(\S+)", line)
            if not m:
                continue
            pending.append((m.group(3), int(m.group(1)), (len(m.group(2)) - 1) // 2))
            if pending[-1][2] == 0:                       # a top-level import closes its subtree
                if pending[-1][0] == "rockflex":
                    for mod, us, depth in pending:
                        runs.setdefault(mod, ([], depth))[0].append(us)
                pending = []
    return {mod: (statistics.median(us), depth) for mod, (us, depth) in runs.items()}


def print_importtime(label: str, table: dict, top: int) -> None:
    total = table.get("rockflex", (0, 0))[0]
    print(f"\n`python -X importtime -c 'import rockflex'`, {label}: {total / 1e3:.0f} ms; "
          f"largest entries (cumulative ms, indented by depth)")
    rows = sorted(((us, depth, mod) for mod, (us, depth) in table.items() if depth <= 3), reverse=True)
    for us, depth, mod in rows[:top]:
        print(f"  {us / 1e3:8.1f}  {'  ' * depth}{mod}")


def import_packages(checkout: Path, repeats: int = 3) -> dict:
    """{top-level package: median self time of its modules, µs} over everything the
    simulation command imports (``-X importtime``), the interpreter's own start-up
    included."""
    runs: dict = {}
    for _ in range(repeats):
        proc = subprocess.run([sys.executable, "-X", "importtime", *COMMANDS["rockflex simulate … --json"]],
                              env=env_for(checkout), capture_output=True, text=True)
        totals: dict = {}
        for line in proc.stderr.splitlines():
            m = re.match(r"import time:\s+(\d+) \|\s+\d+ \|\s*(\S+)", line)
            if m:
                package = m.group(2).split(".")[0]
                totals[package] = totals.get(package, 0) + int(m.group(1))
        for package, us in totals.items():
            runs.setdefault(package, []).append(us)
    return {package: statistics.median(us + [0] * (repeats - len(us))) for package, us in runs.items()}


def print_import_packages(tables: dict, top: int) -> None:
    labels = list(tables)
    print(f"\n`python -X importtime -m rockflex simulate …`: self time of the modules of each package, "
          f"ms (median of 3), largest {top}")
    print("  " + f"{'package':22s}" + "".join(f" {label:>10s}" for label in labels))
    print("  " + f"{'(all)':22s}" + "".join(f" {sum(t.values()) / 1e3:10.0f}" for t in tables.values()))
    packages = sorted(set().union(*tables.values()), key=lambda p: -max(t.get(p, 0) for t in tables.values()))
    for package in packages[:top]:
        print("  " + f"{package:22s}" + "".join(f" {t.get(package, 0) / 1e3:10.1f}" for t in tables.values()))


def phases(checkout: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", PHASES], env=env_for(checkout), capture_output=True,
                          text=True)
    if proc.returncode != 0:
        raise SystemExit(proc.stderr)
    print(f"\none simulation in one process, {checkout} (CPU time, s)")
    for line in proc.stdout.splitlines():
        label, seconds = line.split("\t")
        print(f"  {label:45s} {float(seconds):7.3f}")


def main():
    try:
        report()
    finally:
        shutil.rmtree(BYTECODE["folder"], ignore_errors=True)


def report():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", type=Path, help="another checkout to compare with (its root folder)")
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--top", type=int, default=10, help="importtime entries shown")
    args = ap.parse_args()
    checkouts = {"this": HERE}
    if args.baseline is not None:
        if not (args.baseline / "src" / "rockflex" / "__init__.py").is_file():
            raise SystemExit(f"error: baseline: no src/rockflex in {args.baseline}")
        checkouts["baseline"] = args.baseline.resolve()
    medians = timings(checkouts, args.repeats)
    floor = [statistics.median(x) for x in zip(*(run(HERE, ["-c", "pass"]) for _ in range(args.repeats)))]
    print(f"fresh interpreters, medians of {args.repeats}, wall and CPU (user + system) time in s; "
          f"`python -c pass`: {floor[0]:.3f} wall, {floor[1]:.3f} CPU; bytecode cached (.pyc, as installed)")
    print("(on a busy machine the CPU time is what the wall time is on a quiet one)")
    head = f"  {'command':28s} {'this':>13s}"
    if len(checkouts) > 1:
        head += f" {'baseline':>13s} {'ratio':>13s}"
    print(head + "\n" + " " * 30 + "   wall    CPU" * (3 if len(checkouts) > 1 else 1))
    for cmd in COMMANDS:
        this = medians["this", cmd]
        row = f"  {cmd:28s} {this[0]:6.3f} {this[1]:6.3f}"
        if len(checkouts) > 1:
            base = medians["baseline", cmd]
            row += f" {base[0]:6.3f} {base[1]:6.3f} {base[0] / this[0]:5.2f}× {base[1] / this[1]:5.2f}×"
        print(row)
    for label, path in checkouts.items():
        print_importtime(f"{label} ({path})", importtime(path), args.top)
    print_import_packages({label: import_packages(path) for label, path in checkouts.items()}, 2 * args.top)
    for path in checkouts.values():
        phases(path)


if __name__ == "__main__":
    main()
