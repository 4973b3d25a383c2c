"""Who a mission's offers go to: standing guests and moving ones (docs/benchmarks.md).

    PYTHONPATH=. python bench/offers_by_kind.py missions/evening.yaml --seeds 100

Runs the mission on the randomised ballroom (or ``--world``), 600 s an evening, as
``waiterbt run MISSION --world W --seed S`` would, and counts, per evening, the offers to
guests who stand and to guests who move (``wander`` and ``waypoints``), and how many distinct
guests of each kind had one. For the moving guests it also prints what a robot that meets
them at random would reach with as many offers (the coupon collector: ``n (1 - (1 - 1/n)^m)``
of ``n`` for ``m`` offers) and how many offers such a robot needs on average to offer every
one of them (``n H_n``): the robot's IR cannot tell one guest from another, so a guest who
walks away from where they were served looks like a new one.
"""

from __future__ import annotations

import argparse
import statistics
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from typing import Any

WORLD = "missions/worlds/ballroom_random.yaml"


def one(job: tuple[str, str, int, float]) -> dict[str, Any]:
    from waiterbt.mission import load_mission
    from waiterbt.runtime.runner import Run, RunOptions

    mission, world, seed, duration = job
    run = Run(load_mission(mission), RunOptions(duration_s=duration, seed=seed, world=world))
    summary = run.execute().summary
    driver: Any = run.driver
    moving = {int(g) for g in driver.crowd.moving}
    counts = driver.serving.offers_to
    stand = [c for g, c in enumerate(counts) if g not in moving]
    move = [c for g, c in enumerate(counts) if g in moving]
    return {
        "seed": seed,
        "status": summary["status"],
        "standing": len(stand),
        "standing_offers": sum(stand),
        "standing_offered": sum(c > 0 for c in stand),
        "moving": len(move),
        "moving_offers": sum(move),
        "moving_offered": sum(c > 0 for c in move),
    }


def at_random(n: int, m: int) -> float:
    """Distinct guests of ``n`` a robot meeting them at random reaches with ``m`` offers."""
    return n * (1 - (1 - 1 / n) ** m) if n else 0.0


def to_offer_all(n: int) -> float:
    """Offers a robot meeting ``n`` guests at random needs, on average, to offer each one."""
    return n * sum(1 / k for k in range(1, n + 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mission")
    ap.add_argument("--seeds", type=int, default=100, help="seeds 0..N-1")
    ap.add_argument("--world", default=WORLD)
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    jobs = [(args.mission, args.world, s, args.duration) for s in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, jobs))

    def mean(key: str) -> float:
        return statistics.mean(r[key] for r in rows)

    def share(key: str, of: str) -> str:
        return f"{100 * sum(r[key] for r in rows) / max(sum(r[of] for r in rows), 1):.0f} %"

    rand = statistics.mean(at_random(r["moving"], r["moving_offers"]) for r in rows)
    need = statistics.mean(to_offer_all(r["moving"]) for r in rows)
    all_moving = sum(r["moving_offered"] == r["moving"] for r in rows)
    all_standing = sum(r["standing_offered"] == r["standing"] for r in rows)
    print(f"{args.mission}: {len(rows)} evenings of {args.duration:g} s on {args.world}")
    print("| per evening | standing guests | moving guests |")
    print("|---|---|---|")
    print(f"| guests | {mean('standing'):.1f} | {mean('moving'):.1f} |")
    print(f"| offers to them | {mean('standing_offers'):.1f} | {mean('moving_offers'):.1f} |")
    print(
        f"| distinct guests offered | {mean('standing_offered'):.2f}"
        f" | {mean('moving_offered'):.2f} |"
    )
    print(
        f"| share offered | {share('standing_offered', 'standing')}"
        f" | {share('moving_offered', 'moving')} |"
    )
    print(f"| evenings with every one offered | {all_standing} | {all_moving} |")
    print(
        f"moving guests: {rand:.2f} distinct for a robot meeting them at random with as many"
        f" offers; {need:.1f} offers on average to offer every one of them"
    )
    print("statuses:", dict(Counter(r["status"] for r in rows)))


if __name__ == "__main__":
    main()
