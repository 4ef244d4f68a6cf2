"""The certifier's soundness campaign: ``python benchmarks/certify_campaign.py --cases 200``.

Random robots, wrench sets and tasks (``tests.certify_campaign``): for each, the sampled robust
optimum and the certified design are certified, and every certificate is compared with a
sampled check at 100 times the samples. Prints one line per case and a summary; exits 1 if a
certified lower bound lies above the dense minimum, a certified design is in backlash at the
dense samples, or a counterexample is not one.

``--tolerances-every 2``: every second case (odd seeds) gets manufacturing tolerances (every
leg's base and anchor points, each spring's rate and assembly angle), and its certified designs
are also checked on 300 manufactured robots at the dense samples. The summary gives the share of
undecided results and the median time of a case.

``--time-limit inf --max-boxes N``: no clock at all, every stage (the certified design's
refinement, each proof) ends on boxes only (a proof at N, the refinement once its splits pass
N), so that the output depends neither
on the machine's speed and load nor on the interval layer: what compares ``--intervals numpy`` with
``--intervals compiled`` (a time limit lets the faster layer get further; see
docs/certification.md). ``--figures`` prints what to compare: each design's preloads, lower
bounds and box count. On 2026-12-24, ``--cases 50 --figures --time-limit inf`` with
``--max-boxes 300000`` (numpy 531 s, compiled 375 s) and ``1000000`` (650 s, 495 s) printed the
same statuses and figures to the last digit with both layers, 0 problems.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from preloadcli.core import intervals  # noqa: E402
from preloadcli.core.certifier_problem import Budget  # noqa: E402
from tests.certify_campaign import run_certify_case  # noqa: E402


def toleranced(seed: int, every: int) -> bool:
    """Whether case ``seed`` gets tolerances under ``--tolerances-every N``: the seeds 1, 1 + N,
    1 + 2 N, ... (the odd ones for N = 2, all for N = 1, none for N = 0)."""
    return every > 0 and seed % every == 1 % every


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=200, help="random cases (seeds 0..N-1)")
    parser.add_argument("--start", type=int, default=0, help="first seed")
    parser.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        help="certifier seconds per stage (inf: no clock, every stage ends on boxes only)",
    )
    parser.add_argument(
        "--max-boxes", type=int, default=2_000_000, help="certifier boxes per stage"
    )
    parser.add_argument(
        "--tolerances-every", type=int, default=0, help="tolerances in every N-th case (0: none)"
    )
    parser.add_argument(
        "--intervals",
        choices=("auto", "numpy", "compiled"),
        help="the interval layer's implementation (default: PRELOADCLI_INTERVALS, else auto)",
    )
    parser.add_argument(
        "--figures",
        action="store_true",
        help="also print each design's preloads, certified lower bounds and box count",
    )
    args = parser.parse_args()
    if not args.time_limit > 0 or args.max_boxes < 1:
        parser.error("--time-limit and --max-boxes must be positive")
    intervals.use(args.intervals)
    budget = Budget(max_boxes=args.max_boxes, time_limit=args.time_limit)
    counts: collections.Counter[str] = collections.Counter()
    problems: list[str] = []
    skipped = 0
    started = time.perf_counter()
    seconds: list[float] = []
    for seed in range(args.start, args.start + args.cases):
        tick = time.perf_counter()
        with_tolerances = toleranced(seed, args.tolerances_every)
        outcome = run_certify_case(seed, budget, tolerances=with_tolerances)
        if outcome.skipped:
            skipped += 1
            print(f"seed {seed}: skipped ({outcome.skipped})", flush=True)
            continue
        seconds.append(time.perf_counter() - tick)
        counts.update(status.split(": ", 1)[-1] for status in outcome.statuses)
        found = outcome.bound_above_dense + outcome.certified_in_backlash
        found += outcome.bad_counterexamples
        problems += found
        print(
            f"seed {seed}{' (tolerances)' if with_tolerances else ''}: "
            f"{'; '.join(outcome.statuses)} "
            f"({time.perf_counter() - tick:.1f} s)" + (f"  PROBLEM: {found}" if found else ""),
            flush=True,
        )
        if args.figures:
            for line in outcome.figures:
                print(f"    {line}", flush=True)
    print()
    print(f"interval layer: {intervals.implementation()}")
    print(f"budget: {args.max_boxes} boxes, time limit {args.time_limit:g} s")
    print(f"cases: {args.cases}, skipped (invalid or infeasible specs): {skipped}")
    print("certificates: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    total = sum(counts.values())
    if total:
        print(f"undecided: {100 * counts['undecided'] / total:.0f} % of {total} certificates")
    if seconds:
        print(f"median time of a case: {float(np.median(seconds)):.1f} s")
    print(f"problems: {len(problems)}")
    for problem in problems:
        print(f"  {problem}")
    print(f"time: {time.perf_counter() - started:.0f} s")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
