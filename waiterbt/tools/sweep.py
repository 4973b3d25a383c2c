"""Sweeps: one mission over many (seed, world) pairs, run in parallel and aggregated.

:func:`plan_sweep` checks everything before any run starts -- the mission, every world, the
robot, and every seed's sampled world (a randomised world is drawn from each seed) -- and
returns one :class:`RunJob` per run. :func:`run_sweep` hands the jobs to worker processes,
locally through :class:`concurrent.futures.ProcessPoolExecutor` or, with a scheduler address,
to a Dask distributed cluster, streams each finished run to the results CSV, and aggregates
(:mod:`waiterbt.tools.stats`).

Every job is run by :func:`run_job` exactly as ``waiterbt run MISSION --seed S [--world W]
[--duration D]`` runs it: the same :func:`~waiterbt.runtime.runner.run_mission` with the same
options, so each row's summary equals that command's (``wall_time_s`` aside). The client
loads the mission once -- its tree, robot, world, map and includes
(:class:`~waiterbt.mission.model.Mission`) -- and each world given once; each job carries
the resolved mission of its world, pickled once per world, and a worker reads no file: it
unpickles the mission and samples the seed's world from it, as the runner does.

A sweep succeeds (:attr:`SweepResult.exit_code` 0) only when every run does: a run that
collided, spilled, was held, failed, faulted or ended in any other status but ``success`` or
``completed`` (the statuses ``waiterbt run`` exits 0 with, ``docs/outcomes.md``) makes it 1.
"""

from __future__ import annotations

import csv
import multiprocessing
import os
import pickle
import shlex
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from waiterbt.bt.registry import Registry
from waiterbt.core.errors import Diagnostics, UsageError, WaiterbtError
from waiterbt.core.shipped import resolve_option
from waiterbt.runtime.outcome import EXIT_CODES
from waiterbt.runtime.summary import csv_columns, csv_values
from waiterbt.tools.stats import aggregate

if TYPE_CHECKING:
    from waiterbt.mission import Mission

#: the results CSV: one row per run, in the order runs finish ("world" empty: the mission's);
#: the columns come from the summary's fields (waiterbt.runtime.summary.FIELDS)
CSV_FIELDS = csv_columns()


@dataclass(frozen=True)
class RunJob:
    """One run, as sent to a worker: the resolved mission (pickled) and numbers only."""

    seed: int
    #: the resolved mission in the job's world (:class:`~waiterbt.mission.model.Mission`,
    #: with its registry if one was given), pickled once per world: the jobs of a world
    #: share the bytes
    mission: bytes
    duration_s: float | None
    world_given: str | None = None  # the world as the user wrote it, for the results


@dataclass(frozen=True)
class RunRecord:
    """A finished run: its seed, its world as the user wrote it, and its summary."""

    seed: int
    world: str | None
    summary: dict[str, Any]

    @property
    def incident(self) -> bool:
        return self.summary["collisions"] > 0 or bool(self.summary["spilled"])

    @property
    def success(self) -> bool:
        """It ended in a status ``waiterbt run`` exits 0 with (``success``, ``completed``)
        and neither collided nor spilled."""
        return EXIT_CODES.get(self.summary["status"]) == 0 and not self.incident


@dataclass
class SweepPlan:
    mission_file: str  # as given
    mission_name: str
    seeds: list[int]
    worlds: list[str | None]  # as given; [None]: the mission's world
    duration_s: float | None
    jobs: list[RunJob]


@dataclass
class SweepResult:
    plan: SweepPlan
    records: list[RunRecord] = field(default_factory=list)  # in the order they finished
    interrupted: bool = False
    wall_time_s: float = 0.0
    where: str = ""  # "2 local workers" or the scheduler's address

    @property
    def incidents(self) -> list[RunRecord]:
        return sorted((r for r in self.records if r.incident), key=_order)

    @property
    def not_successes(self) -> list[RunRecord]:
        """Every run that is not a success (the incidents among them), by world and seed."""
        return sorted((r for r in self.records if not r.success), key=_order)

    @property
    def exit_code(self) -> int:
        """130 interrupted, 1 if any run is not a success (collided, spilled, held, failed
        ...), else 0."""
        return 130 if self.interrupted else 1 if self.not_successes else 0

    def replay(self, record: RunRecord) -> str:
        """The ``waiterbt run`` command that replays one run."""
        words = ["waiterbt", "run", self.plan.mission_file, "--seed", str(record.seed)]
        if record.world is not None:
            words += ["--world", record.world]
        if self.plan.duration_s is not None:
            words += ["--duration", f"{self.plan.duration_s:g}"]
        return shlex.join(words)

    def summary(self) -> dict[str, Any]:
        """The sweep's JSON summary: what was run, the aggregates, every incident and every
        run that is not a success."""
        done = len(self.records)
        out: dict[str, Any] = {
            "mission": self.plan.mission_name,
            "mission_file": self.plan.mission_file,
            "seeds": self.plan.seeds,
            "worlds": self.plan.worlds,
            "duration_s": self.plan.duration_s,
            "planned": len(self.plan.jobs),
            "interrupted": self.interrupted,
            "workers": self.where,
            "wall_time_s": round(self.wall_time_s, 3),
            "runs_per_minute": round(60.0 * done / self.wall_time_s, 3) if done else 0.0,
        }
        out.update(aggregate([r.summary for r in sorted(self.records, key=_order)]))
        out["incidents"] = [
            {
                "seed": r.seed,
                "world": r.world,
                "collisions": r.summary["collisions"],
                "spilled": r.summary["spilled"],
                "replay": self.replay(r),
            }
            for r in self.incidents
        ]
        out["not_a_success"] = [
            {
                "seed": r.seed,
                "world": r.world,
                "status": r.summary["status"],
                "replay": self.replay(r),
            }
            for r in self.not_successes
        ]
        return out


# --- planning ---------------------------------------------------------------------------------
def parse_seeds(text: str) -> list[int]:
    """``N`` -> seeds 0..N-1; ``A..B`` -> seeds A..B inclusive."""
    bad = UsageError(f"--seeds must be N or A..B (e.g. 200 or 100..299), not '{text}'")
    try:
        if ".." in text:
            first, last = (int(part) for part in text.split("..", 1))
        else:
            first, last = 0, int(text) - 1
    except ValueError:
        raise bad from None
    if first < 0 or last < first:
        raise bad
    return list(range(first, last + 1))


def plan_sweep(
    mission: str | Mission,
    seeds: Sequence[int],
    worlds: Sequence[str] = (),
    duration_s: float | None = None,
    registry: Registry | None = None,
) -> SweepPlan:
    """Check the mission, every world and every seed's world; raise InvalidFile/UsageError
    before any run.

    ``mission`` is a mission file (loaded here, once, against ``registry``: default the
    built-ins and installed plug-ins) or a mission loaded already (its own registry goes
    with it). Each world given is read once; a randomised one is sampled for every seed.
    """
    from waiterbt.mission import Mission, load_mission
    from waiterbt.mission.loader import Given
    from waiterbt.mission.resolve import world_option
    from waiterbt.world.model import check_start
    from waiterbt.world.randomise import sample_world

    if duration_s is not None and duration_s <= 0:
        raise UsageError("--duration must be positive")
    if not seeds:
        raise UsageError("--seeds selects no seed")
    mission_file = mission.source if isinstance(mission, Mission) else mission
    chosen: list[str | None] = list(worlds) or [None]
    jobs: list[RunJob] = []
    name = mission.name if isinstance(mission, Mission) else None
    for given in chosen:
        # a name is a shipped world; a path is relative to the working directory. A file's
        # mission is checked against each world it is swept in, and its own world is then
        # not read (a Mission object given is taken as checked)
        world, path = None, None
        if given is not None:
            path = resolve_option("world", given, "--world")
            world = world_option(path, "--world")
        if isinstance(mission, Mission):
            variant = mission if world is None else mission.with_world(world, path)
        else:
            variant = load_mission(mission, registry, given=Given(world=world, world_path=path))
        name = variant.name
        base = variant.world
        if base is not None:
            diags = Diagnostics()
            for seed in seeds if base.randomised else seeds[:1]:
                check_start(sample_world(base, seed), variant.robot.radius_m, diags)
                diags.raise_if_errors()
        payload = pickle.dumps(variant, protocol=pickle.HIGHEST_PROTOCOL)
        jobs += [RunJob(seed, payload, duration_s, given) for seed in seeds]
    assert name is not None
    return SweepPlan(mission_file, name, list(seeds), chosen, duration_s, jobs)


# --- one run, in a worker ---------------------------------------------------------------------
def run_job(job: RunJob) -> dict[str, Any]:
    """Run one job exactly as ``waiterbt run`` would; returns ``{"summary"}`` or ``{"error"}``.

    The job's mission is resolved already: the worker reads no file, and the seed's world is
    sampled from the mission's by the runner, as ``waiterbt run --seed`` does. A problem (a
    plug-in the worker lacks, a world that cannot be placed) comes back as an error text
    rather than an exception, so it crosses process and network boundaries intact.
    """
    from waiterbt.runtime.runner import RunOptions, run_mission

    try:
        mission = _unpacked(job.mission)
        options = RunOptions(seed=job.seed, duration_s=job.duration_s)
        return {"summary": run_mission(mission, options).summary}
    except WaiterbtError as exc:
        return {"error": str(exc), "exit_code": exc.exit_code}


#: in a worker: the last job's mission as unpickled, by its bytes (a sweep's jobs of one
#: world share them): the mission is immutable and each run builds its own tree, driver and
#: world of the seed from it, so a worker unpickles it once, not once per seed
_UNPACKED: dict[bytes, Any] = {}


def _unpacked(payload: bytes) -> Any:
    found = _UNPACKED.get(payload)
    if found is None:
        try:
            found = pickle.loads(payload)
        except (ImportError, AttributeError) as exc:  # a plug-in the client has
            raise UsageError(
                f"worker {os.uname().nodename} cannot unpack the mission: {exc}"
            ) from None
        _UNPACKED.clear()  # one sweep at a time: keep only the latest
        _UNPACKED[payload] = found
    return found


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group; the client alone decides how a sweep stops
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _LocalPool:
    """Worker processes on this machine (spawned: no state inherited from the client)."""

    def __init__(self, workers: int):
        self.pool = ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint
        )
        self.where = f"{workers} local worker{'s' if workers != 1 else ''}"

    def results(self, jobs: list[RunJob]) -> Iterator[tuple[RunJob, dict[str, Any]]]:
        futures = {self.pool.submit(run_job, job): job for job in jobs}
        for future in as_completed(futures):
            yield futures[future], future.result()

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class _DaskPool:
    """The workers of a Dask distributed cluster (the optional 'cluster' extra)."""

    def __init__(self, address: str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise UsageError(
                "--scheduler needs Dask distributed: pip install 'waiterbt[cluster]'"
            ) from None
        try:
            self.client = Client(address, timeout="10s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise UsageError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        self.where = address
        self.futures: list[Any] = []

    def results(self, jobs: list[RunJob]) -> Iterator[tuple[RunJob, dict[str, Any]]]:
        from dask.distributed import as_completed as dask_completed

        self.futures = self.client.map(run_job, jobs, pure=False)
        by_key = {f.key: job for f, job in zip(self.futures, jobs)}
        with self.client.as_current():  # as_completed looks the client up
            for future in dask_completed(self.futures):
                yield by_key[future.key], future.result()

    def close(self) -> None:
        if self.futures:
            self.client.cancel(self.futures)
        self.client.close()


# --- the sweep --------------------------------------------------------------------------------
def run_sweep(
    plan: SweepPlan,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | None = None,
    progress: Callable[[int, int, int, float], None] | None = None,
    stop: Callable[[RunRecord], bool] | None = None,
) -> SweepResult:
    """Run every job of ``plan``; each finished run is written to ``out`` (CSV) at once.

    ``progress(done, planned, failing, elapsed_s)`` is called after each run (``failing``: the
    runs so far that are not a success, as :attr:`SweepResult.exit_code` counts them); ``stop``
    (for tests and embedding) ends the sweep early, as Ctrl-C does, when it returns True.
    Ctrl-C (KeyboardInterrupt) ends the sweep with ``interrupted`` set and what finished kept.
    """
    result = SweepResult(plan)
    sink = _open_results(out)
    start = time.monotonic()
    pool: _LocalPool | _DaskPool | None = None
    try:
        if scheduler:
            pool = _DaskPool(scheduler)
        else:
            count = workers if workers is not None else os.cpu_count() or 1
            if count < 1:
                raise UsageError("--workers must be at least 1")
            pool = _LocalPool(min(count, len(plan.jobs)))
        result.where = pool.where
        failing = 0
        for job, outcome in pool.results(plan.jobs):
            if "error" in outcome:
                raise UsageError(f"the run of seed {job.seed} failed: {outcome['error']}")
            record = RunRecord(job.seed, job.world_given, outcome["summary"])
            result.records.append(record)
            if sink is not None:
                _write_row(sink, record)
            failing += not record.success
            if progress is not None:
                elapsed = time.monotonic() - start
                progress(len(result.records), len(plan.jobs), failing, elapsed)
            if stop is not None and stop(record):
                result.interrupted = True
                break
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        if sink is not None:
            sink[0].close()
        if pool is not None:
            pool.close()
        result.wall_time_s = time.monotonic() - start
    return result


def _open_results(out: str | None) -> tuple[IO[str], Any] | None:
    if out is None:
        return None
    try:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        f = open(out, "w", newline="", encoding="utf-8")  # noqa: SIM115 - closed by run_sweep
    except OSError as exc:
        raise UsageError(f"cannot write the results to {out}: {exc.strerror}") from None
    writer = csv.writer(f)
    writer.writerow(CSV_FIELDS)
    f.flush()
    return f, writer


def _write_row(sink: tuple[IO[str], Any], record: RunRecord) -> None:
    values = {**csv_values(record.summary), "seed": record.seed, "world": record.world or ""}
    f, writer = sink
    writer.writerow([values[k] for k in CSV_FIELDS])
    f.flush()


def _order(record: RunRecord) -> tuple[str, int]:
    return (record.world or "", record.seed)
