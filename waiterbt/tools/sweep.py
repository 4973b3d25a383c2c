"""Sweeps: one mission over many (seed, world) pairs, run in parallel and aggregated.

:func:`plan_sweep` checks everything before any run starts -- the mission, every world, the
robot, and every seed's sampled world (a randomised world is drawn from each seed) -- and
returns one :class:`RunJob` per run. :func:`run_sweep` hands the jobs to worker processes,
locally through :class:`concurrent.futures.ProcessPoolExecutor` or, with a scheduler address,
to a Dask distributed cluster, streams each finished run to the results CSV, and aggregates
(:mod:`waiterbt.tools.stats`).

Every job is run by :func:`run_job` exactly as ``waiterbt run MISSION --seed S [--world W]
[--duration D]`` runs it: the same :func:`~waiterbt.runtime.runner.run_mission` with the same
options, so each row's summary equals that command's (``wall_time_s`` aside). Workers read
the mission, world and robot files at the client's (absolute) paths; each job carries the
files' SHA-256 digests and a worker whose copy differs refuses the job.

A sweep succeeds (:attr:`SweepResult.exit_code` 0) only when every run does: a run that
collided, spilled, was held, failed, faulted or ended in any other status but ``success`` or
``completed`` (the statuses ``waiterbt run`` exits 0 with, ``docs/outcomes.md``) makes it 1.
"""

from __future__ import annotations

import csv
import hashlib
import multiprocessing
import os
import shlex
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from waiterbt.bt.registry import Registry
from waiterbt.core.errors import Diagnostics, UsageError, WaiterbtError
from waiterbt.core.shipped import resolve_option
from waiterbt.runtime.outcome import EXIT_CODES
from waiterbt.runtime.summary import csv_columns, csv_values
from waiterbt.tools.stats import aggregate

#: the results CSV: one row per run, in the order runs finish ("world" empty: the mission's);
#: the columns come from the summary's fields (waiterbt.runtime.summary.FIELDS)
CSV_FIELDS = csv_columns()


@dataclass(frozen=True)
class RunJob:
    """One run, as sent to a worker: absolute paths and numbers only (picklable)."""

    seed: int
    mission: str
    world: str | None  # None: the mission's own world
    duration_s: float | None
    digests: tuple[tuple[str, str], ...] = ()  # (absolute path, SHA-256) the worker must see
    world_given: str | None = None  # the world as the user wrote it, for the results
    #: the node types the mission is checked against; None: the worker's default registry
    #: (built-ins and the plug-ins installed where it runs -- the client's, on this machine)
    registry: Registry | None = None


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
    mission_file: str,
    seeds: Sequence[int],
    worlds: Sequence[str] = (),
    duration_s: float | None = None,
    registry: Registry | None = None,
) -> SweepPlan:
    """Check every file and every seed's world; raise InvalidFile/UsageError before any run.

    ``registry`` (default: built-ins and installed plug-ins) is the one the mission is checked
    against here and, pickled into every job, by each worker.
    """
    from waiterbt.mission import load_mission
    from waiterbt.robot.profile import load_robot
    from waiterbt.world.model import check_start, load_world
    from waiterbt.world.randomise import sample_world

    if duration_s is not None and duration_s <= 0:
        raise UsageError("--duration must be positive")
    if not seeds:
        raise UsageError("--seeds selects no seed")
    mission = load_mission(mission_file, registry)
    robot = load_robot(mission.robot_path)
    chosen: list[str | None] = list(worlds) or [None]
    files = [Path(mission_file)] + ([mission.robot_path] if mission.robot_path else [])
    runs: list[tuple[int, str | None, str | None]] = []  # (seed, world path, world given)
    for given in chosen:
        # a name is a shipped world; a path is relative to the working directory
        path = (
            resolve_option("world", given, "--world") if given is not None else mission.world_path
        )
        if path is None:
            world_arg = None
        else:
            files.append(path)
            base = load_world(path)
            diags = Diagnostics()
            for seed in seeds if base.randomised else seeds[:1]:
                check_start(sample_world(base, seed), robot.radius_m, diags)
                diags.raise_if_errors()
            world_arg = str(path.resolve()) if given is not None else None
        runs += [(seed, world_arg, given) for seed in seeds]
    digests = tuple((str(p.resolve()), _digest(p)) for p in files)
    mission_abs = str(Path(mission_file).resolve())
    jobs = [
        RunJob(seed, mission_abs, w, duration_s, digests, given, registry)
        for seed, w, given in runs
    ]
    return SweepPlan(mission_file, mission.name, list(seeds), chosen, duration_s, jobs)


def _digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# --- one run, in a worker ---------------------------------------------------------------------
def run_job(job: RunJob) -> dict[str, Any]:
    """Run one job exactly as ``waiterbt run`` would; returns ``{"summary"}`` or ``{"error"}``.

    A file problem on the worker (missing, different from the client's) comes back as an
    error text rather than an exception, so it crosses process and network boundaries intact.
    """
    from waiterbt.runtime.runner import RunOptions, run_mission

    try:
        for path, digest in job.digests:
            if not Path(path).is_file():
                raise UsageError(f"{path}: no such file on worker {os.uname().nodename}")
            if _digest(Path(path)) != digest:
                raise UsageError(
                    f"{path} on worker {os.uname().nodename} differs from the client's"
                )
        mission, world = _loaded(job)
        options = RunOptions(seed=job.seed, duration_s=job.duration_s, world=world)
        return {"summary": run_mission(mission, options).summary}
    except WaiterbtError as exc:
        return {"error": str(exc), "exit_code": exc.exit_code}


#: in a worker process: the files of the last sweep's jobs, loaded and checked once, keyed
#: by the mission, the world and the files' digests (a job whose files differ loads anew)
_LOADED: dict[tuple[Any, ...], tuple[Any, Any]] = {}


def _loaded(job: RunJob) -> tuple[Any, Any]:
    """The job's mission and its world as ``waiterbt run`` would build them for the seed.

    Loading and checking the mission (its ``navigate`` places plan paths) and loading the
    world took about a third of a short run's set-up; a sweep runs one mission on a few
    worlds many times, so each worker does it once per (mission, world, digests) and draws
    each seed's world from the loaded one, as the runner would (``sample_world``). A job
    with a registry of its own is loaded afresh each time.
    """
    from waiterbt.core.shipped import resolve_option
    from waiterbt.mission import load_mission
    from waiterbt.world.model import load_world
    from waiterbt.world.randomise import sample_world

    key = (job.mission, job.world, job.digests)
    cached = _LOADED.get(key) if job.registry is None else None
    if cached is None:
        mission = load_mission(job.mission, job.registry)
        path = resolve_option("world", job.world, "world") if job.world else mission.world_path
        cached = (mission, load_world(path) if path else None)
        if job.registry is None:
            _LOADED.clear()  # one sweep at a time: keep only the latest
            _LOADED[key] = cached
    mission, base = cached
    return mission, (sample_world(base, job.seed) if base is not None else None)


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
