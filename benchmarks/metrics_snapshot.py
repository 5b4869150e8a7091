"""Snapshot and compare every shipped scenario's metrics.json (refactor regression check).

Not a timing benchmark (``make bench`` runs only ``bench_*.py``). A refactor keeps behaviour:
run ``save`` before it and ``compare`` after it; every number must agree to ``--rtol``
(default 1e-9, relative, with ``--atol`` 1e-12 for values near zero). Wall time, real-time
factor and file lists are not compared. Keys present on one side only are listed (new keys are
allowed with ``--allow-new``).

    python benchmarks/metrics_snapshot.py save out/metrics_before.json
    python benchmarks/metrics_snapshot.py compare out/metrics_before.json [--allow-new]
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import tempfile

IGNORED = {"wall_time_s", "real_time_factor", "files", "controller_tick_time_us", "fast_path"}


def snapshot(names=None, duration=None) -> dict:
    from drake_coop.runner import run
    from drake_coop.scenario import list_scenarios, load_scenario

    out = {}
    for name, _ in list_scenarios():
        if names and name not in names:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            try:
                result = run(
                    load_scenario(name),
                    pathlib.Path(tmp) / name,
                    duration=duration,
                    meshcat=False,
                    progress=False,
                )
            except Exception as err:  # a failed run is part of the snapshot (e.g. a safety stop)
                result = {"error": f"{type(err).__name__}: {err}"}
        out[name] = result
        print(f"{name}: {len(result)} keys", file=sys.stderr, flush=True)
    return out


def _walk(a, b, key, rtol, atol, diffs, only):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            sub = f"{key}.{k}" if key else k
            if k not in a or k not in b:
                only.append((sub, "before" if k in a else "after"))
                continue
            _walk(a[k], b[k], sub, rtol, atol, diffs, only)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{key}[{i}]", rtol, atol, diffs, only)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if math.isnan(a) and math.isnan(b):
            return
        rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
        if abs(a - b) > atol and rel > rtol:
            diffs.append((key, a, b, rel))
    elif a != b:
        diffs.append((key, a, b, float("inf")))


def compare(before: dict, after: dict, rtol: float, atol: float):
    diffs, only = [], []
    _walk(before, after, "", rtol, atol, diffs, only)
    return diffs, only


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("action", choices=["save", "compare"])
    ap.add_argument("file")
    ap.add_argument("--only", nargs="*", help="scenario names (default: all shipped)")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument(
        "--allow-new", action="store_true", help="keys only in the new run are not failures"
    )
    args = ap.parse_args(argv)
    path = pathlib.Path(args.file)
    if args.action == "save":
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(snapshot(args.only), indent=1))
        return 0
    before = json.loads(path.read_text())
    after = snapshot(args.only or list(before))
    diffs, only = compare(before, after, args.rtol, args.atol)
    worst = 0.0
    for key, a, b, rel in diffs:
        print(f"DIFF {key}: {a!r} -> {b!r} (rel {rel:.3g})")
        worst = max(worst, rel)
    for key, side in only:
        if side == "after" and args.allow_new:
            continue
        print(f"ONLY {side}: {key}")
    n = sum(1 for _ in before)
    bad = diffs or any(side == "before" or not args.allow_new for _, side in only)
    print(
        f"{n} scenarios compared: {len(diffs)} numbers differ beyond rtol {args.rtol:g} "
        f"(worst {worst:.3g}); {len(only)} keys on one side only"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
