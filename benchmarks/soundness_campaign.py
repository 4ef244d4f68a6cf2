"""Soundness campaign: random designs checked by ``preload check`` and judged by an independent
statics simulation (``tests/soundness.py``: finite-difference Jacobians, Eq. 20 solved directly,
wrenches sampled from each set's definition).

    python benchmarks/soundness_campaign.py --cases 5000

Prints the designs checked, the verdicts, and the false verdicts found (a "backlash-free" design
the simulation breaks; a reported backlash event it does not confirm). Exit 1 if any is found.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.soundness import run_case  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=2000, help="random designs (default 2000)")
    parser.add_argument("--samples", type=int, default=300, help="wrenches per pose (300)")
    parser.add_argument("--seed", type=int, default=2010, help="random seed (2010)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    verdicts: Counter[str] = Counter()
    false_free, false_unsafe, events, found_by_sampling = [], [], 0, 0
    start = time.perf_counter()
    for index in range(args.cases):
        outcome = run_case(rng, samples=args.samples)
        verdicts[outcome.verdict] += 1
        events += outcome.events
        if outcome.verdict == "unsafe" and outcome.lowest_sampled < -outcome.epsilon:
            found_by_sampling += 1
        if outcome.false_free:
            false_free.append((index, outcome.notes))
        if outcome.false_unsafe:
            false_unsafe.append((index, outcome.notes))
    seconds = time.perf_counter() - start
    checked = verdicts["backlash-free"] + verdicts["unsafe"]
    print(f"cases drawn: {args.cases} (seed {args.seed}, {args.samples} wrenches per pose)")
    print(
        f"designs checked: {checked} ({verdicts['skipped']} cases skipped: invalid or infeasible)"
    )
    print(f"verdicts: {verdicts['backlash-free']} backlash-free, {verdicts['unsafe']} unsafe")
    print(f"backlash events verified by solving Eq. 20 directly: {events}")
    print(f"unsafe designs whose backlash random sampling also finds: {found_by_sampling}")
    print(f"false 'backlash-free' verdicts: {len(false_free)}")
    print(f"unconfirmed backlash events: {len(false_unsafe)}")
    for index, notes in false_free + false_unsafe:
        print(f"  case {index}: {'; '.join(notes)}")
    print(f"time: {seconds:.1f} s")
    return 1 if false_free or false_unsafe else 0


if __name__ == "__main__":
    raise SystemExit(main())
