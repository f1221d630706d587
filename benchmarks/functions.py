"""Where a run's time goes, by compiled function (a script, not a test; needs ``perf``).

    python benchmarks/functions.py                         # the podium's 2DOF, El Centro x20, peaks only
    python benchmarks/functions.py --system section4-foundation --modes 10 --record noise --energy

A run loaded from numba's cache exposes only its entry points, so ``perf`` alone cannot tell
the engine's functions apart. This script runs the case in a child process whose numba
cache is an empty folder: everything is compiled there, and the child writes the address of
every compiled function of :mod:`rockflex.engine` (each overload's library:
``get_pointer_to_function``). ``perf record`` samples the child; each sample is put in the
compiled function that starts at or below it. Functions inlined into others (most of the
small ones) count as their callers. A function compiled again into another's library (LLVM
may copy a callee there) has one address by its name, so samples in its other copies fall
to the function laid out before them: a "(wrapper)" line (the Python entry of a function,
never on a run's path) with a large share is such a copy. Compiling takes a few minutes.
"""
from __future__ import annotations

import argparse
import bisect
import collections
import importlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODULES = ("kernel", "guards", "resets", "propagation", "energy", "shared", "batch")


def readable(symbol):
    """``module.function`` of a numba symbol (``_ZN8rockflex6engine6kernel8run_fromB3v25…``)."""
    wrapper = symbol.startswith("cfunc.") or "_ZN7cpython" in symbol
    start = symbol.find("8rockflex")
    if start < 0:
        return symbol[:40]
    parts, i = [], start
    while (m := re.match(r"\d+", symbol[i:])) is not None:
        n = int(m.group())
        i += len(m.group())
        parts.append(symbol[i:i + n])
        i += n
    name = ".".join(parts[2:]) or symbol[:40]
    return name + " (wrapper)" if wrapper else name


def child(args):
    """Run the case ``args.runs`` times, then write every compiled engine function's address."""
    import rockflex as rf
    sys.path.insert(0, str(HERE))
    from engine import records
    run = importlib.import_module("rockflex.simulate").run_hybrid
    recs = records(20)
    rec = recs["El Centro x20"] if args.record == "El Centro x20" else recs["noise 3000 s 0.35 g"]
    hs = rf.HybridSystem(rf.load_system(args.system), args.modes)
    run(hs, rec, series=args.energy, energy=args.energy)
    t = time.perf_counter()
    for _ in range(args.runs):
        run(hs, rec, series=args.energy, energy=args.energy)
    print(f"{args.runs} runs: {(time.perf_counter() - t) / args.runs * 1e3:.3g} ms each", flush=True)
    addresses, seen = {}, set()
    for name in MODULES:
        for obj in vars(importlib.import_module("rockflex.engine." + name)).values():
            for cres in getattr(obj, "overloads", {}).values():
                lib = cres.library
                if id(lib) in seen:
                    continue
                seen.add(id(lib))
                for fn in lib._final_module.functions:
                    if not fn.is_declaration:
                        addresses[fn.name] = lib.get_pointer_to_function(fn.name)
    Path(args.addresses).write_text(json.dumps(addresses))


def shares(addresses, ips, top):
    """Print each compiled function's share of the samples that fall in the engine."""
    starts = sorted((a, readable(k)) for k, a in addresses.items() if a)
    keys = [a for a, _ in starts]
    counts, outside = collections.Counter(), 0
    for ip in ips:
        i = bisect.bisect_right(keys, ip) - 1
        if i < 0 or ip - keys[i] > (1 << 20):
            outside += 1
        else:
            counts[starts[i][1]] += 1
    inside = sum(counts.values())
    print(f"{inside} samples in {len(keys)} compiled functions, {outside} elsewhere (Python, compiling)")
    for name, n in counts.most_common(top):
        print(f"  {name:40s} {100.0 * n / max(inside, 1):5.1f} %")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--system", default="section4-podium")
    ap.add_argument("--modes", type=int, default=1)
    ap.add_argument("--record", choices=["El Centro x20", "noise"], default="El Centro x20")
    ap.add_argument("--energy", action="store_true", help="the default call (series and energy on)")
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--top", type=int, default=12)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--addresses", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return child(args)
    if shutil.which("perf") is None:
        sys.exit("benchmarks/functions.py: perf is not installed (apt-get install linux-perf)")
    with tempfile.TemporaryDirectory() as tmp:
        addresses, data = os.path.join(tmp, "addresses.json"), os.path.join(tmp, "perf.data")
        cmd = [sys.executable, __file__, "--child", "--addresses", addresses, "--system", args.system,
               "--modes", str(args.modes), "--record", args.record, "--runs", str(args.runs)]
        cmd += ["--energy"] if args.energy else []
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "cache"))
        subprocess.run(["perf", "record", "-q", "-o", data, "-F", "4000", "--", *cmd], env=env, check=True)
        out = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True, text=True,
                             check=True).stdout
        ips = [int(word, 16) for word in out.split()]
        shares(json.loads(Path(addresses).read_text()), ips, args.top)


if __name__ == "__main__":
    main()
