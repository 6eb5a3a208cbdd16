"""`cplace bench`: many trials, in parallel, resumable, into one folder.

A benchmark is methods x objects x openings x seeds (`--trials N --seed S` gives the world seeds
S .. S+N-1 for every object and opening). Every finished trial is one line of `DIR/trials.jsonl`
(the `TrialRecord` schema), written as soon as it finishes; a run that is interrupted continues
where it stopped, because trials already in the file are not run again. `DIR/bench.json` keeps
the base trial configuration, so a resumed or extended run cannot silently mix configurations;
`DIR/environment.json` lists the environment of each run that added trials (`environment()`:
the core's build, the Python packages, the roadmap files), since the same configuration can give
other trials elsewhere.

Trials run in worker processes on this machine (the default), or on a Ray cluster
(`backend="ray"`). Either way a worker runs `run_trial` on one configuration and sends back the
record; only the parent writes `trials.jsonl`. Recordings (`record=True`) are written by the
worker at `DIR/records/...`: on a cluster, give `DIR` on a file system all machines share.

The roadmaps the trials share are built (or loaded) once, in the parent, before any worker
starts. Local workers load them from the cache; on Ray the parent puts the cached files into the
cluster's object store, which carries them to each node once, and a worker writes them into its
node's cache when it lacks them (`_run_shipped`): a node needs no roadmap of its own.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from ..config import from_dict, to_dict
from ..objects import BUILTIN_OBJECTS
from ..objects.irregular import MeshObject
from ..progress import show_progress
from .trial import METHODS, TrialConfig, run_trial

OPENINGS = ("wide", "narrow")
BACKENDS = ("local", "ray")
TRIALS_FILE = "trials.jsonl"
BENCH_FILE = "bench.json"
ENVIRONMENT_FILE = "environment.json"
RECORDS_DIR = "records"
LOGS_DIR = "logs"  # a progress log per trial (cplace.progress)
# The objects of the paper's benchmark (Sec. VI), in its table's order.
PAPER_OBJECTS = ("chips_can", "cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser")


@dataclass(frozen=True, order=True)
class TrialKey:
    """Which trial: the method, the object, the opening class and the world seed."""

    method: str
    object: str
    opening: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.method}-{self.object}-{self.opening}-{self.seed}"

    @classmethod
    def of_record(cls, record: dict) -> TrialKey:
        return cls(record["method"], record["object"], record["opening"], int(record["seed"]))


@dataclass(frozen=True)
class BenchSpec:
    """What to run: every method x object x opening, `trials` seeds from `seed` on each.

    `objects` names built-in objects and the objects of `meshes` (user meshes, e.g. a folder's
    `cplace.objects.load_object_set`)."""

    methods: tuple[str, ...] = ("proposed",)
    objects: tuple[str, ...] = PAPER_OBJECTS
    openings: tuple[str, ...] = OPENINGS
    trials: int = 12
    seed: int = 0
    base: TrialConfig = field(default_factory=TrialConfig)  # method/object/opening/seed replaced
    record: bool = False  # one HDF5 recording per trial under DIR/records (see record.py)
    meshes: tuple[MeshObject, ...] = ()

    def __post_init__(self) -> None:
        _check_names("methods", self.methods, METHODS)
        for mesh in self.meshes:
            if not isinstance(mesh, MeshObject):
                raise TypeError(f"meshes: expected MeshObject items, got {type(mesh).__name__}")
            if mesh.name in BUILTIN_OBJECTS:
                raise ValueError(f"meshes: {mesh.name!r} is the name of a built-in object")
        names = [m.name for m in self.meshes]
        if len(set(names)) != len(names):
            raise ValueError(f"meshes: names repeat in {names}")
        _check_names("objects", self.objects, sorted(BUILTIN_OBJECTS) + names)
        _check_names("openings", self.openings, OPENINGS)
        if not isinstance(self.trials, int) or isinstance(self.trials, bool) or self.trials < 1:
            raise ValueError(f"trials: expected an integer >= 1, got {self.trials!r}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {self.seed!r}")
        if not isinstance(self.base, TrialConfig):
            raise TypeError(f"base: expected a TrialConfig, got {type(self.base).__name__}")
        scene = self.base.world.scene
        if self.base.world.object.mesh is not None or scene.opening_size is not None:
            raise ValueError(
                "base: the benchmark runs built-in objects in the opening classes; its world "
                "sets an object mesh or an opening size"
            )

    def keys(self) -> list[TrialKey]:
        return [
            TrialKey(method, name, opening, seed)
            for method in self.methods
            for opening in self.openings
            for name in self.objects
            for seed in range(self.seed, self.seed + self.trials)
        ]

    def config(self, key: TrialKey) -> dict:
        """The trial configuration of `key` (a mapping for `run_trial`)."""
        data = to_dict(self.base)
        data["method"] = key.method
        data["world"]["seed"] = key.seed
        data["world"]["object"]["name"] = key.object
        mesh = next((m for m in self.meshes if m.name == key.object), None)
        if mesh is not None:
            data["world"]["object"].update(mesh=str(mesh.mesh), size=mesh.size, mass=mesh.mass)
        data["world"]["scene"]["opening"] = key.opening
        if self.record:
            data["world"]["camera"]["stream_rgb"] = True  # the recording keeps RGB-D frames
        return data

    def base_dict(self) -> dict:
        """What must agree between runs that share a folder: everything but the trial keys and
        where the roadmaps are cached (another machine resumes with its own cache)."""
        base = to_dict(self.base)
        base["pipeline"]["planning"].pop("cache_dir", None)
        out = {"base": base, "record": self.record}
        if self.meshes:  # (absent without: a folder of built-in objects reads as before)
            out["meshes"] = [
                {"name": m.name, "mesh": str(m.mesh), "size": m.size, "mass": m.mass}
                for m in self.meshes
            ]
        return out


def _check_names(argument: str, values: Sequence[str], allowed: Sequence[str]) -> None:
    if isinstance(values, str) or not values:
        raise ValueError(f"{argument}: expected a non-empty sequence of names, got {values!r}")
    unknown = [v for v in values if v not in allowed]
    if unknown:
        raise ValueError(f"{argument}: unknown {unknown}; expected names from {list(allowed)}")
    if len(set(values)) != len(values):
        raise ValueError(f"{argument}: names repeat in {list(values)}")


# ------------------------------------------------------------------------------ the folder
def read_records(path: str | Path) -> list[dict]:
    """The trial records of a `trials.jsonl` (or of the folder holding one). A last line cut
    short by an interruption is skipped; a malformed line elsewhere is an error."""
    path = Path(path)
    if path.is_dir():
        path = path / TRIALS_FILE
    if not path.is_file():
        raise FileNotFoundError(f"path: no trial records at {path}")
    lines = path.read_text(encoding="utf-8").splitlines()
    records = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError as error:
            if number == len(lines):
                break  # the write in progress when the run was interrupted
            raise ValueError(f"path: {path} line {number} is not a trial record: {error}") from None
    return records


def _prepare_folder(out: Path, spec: BenchSpec) -> dict[TrialKey, dict]:
    """Creates or reopens `out`; returns the records already there, by key."""
    out.mkdir(parents=True, exist_ok=True)
    bench_file = out / BENCH_FILE
    mine = spec.base_dict()
    if bench_file.exists():
        theirs = json.loads(bench_file.read_text(encoding="utf-8"))
        if theirs != json.loads(json.dumps(mine, default=float)):
            raise ValueError(
                f"out: {out} holds trials of a different configuration ({bench_file}); "
                "resume with the same configuration or choose another folder"
            )
    else:
        bench_file.write_text(json.dumps(mine, indent=2, default=float) + "\n")
    trials = out / TRIALS_FILE
    if not trials.exists():
        return {}
    records = read_records(trials)
    text = trials.read_text(encoding="utf-8")
    lines = [line for line in text.splitlines() if line.strip()]
    if len(lines) != len(records) or (text and not text.endswith("\n")):
        # Rewrite without a line cut short, so that new records start on a line of their own.
        trials.write_text("".join(json.dumps(r, default=float) + "\n" for r in records))
    return {TrialKey.of_record(r): r for r in records}


# ------------------------------------------------------------------------------ the workers
def run_one(
    config: dict, record_path: str | None = None, log_path: str | None = None, rerun: bool = False
) -> dict:
    """A worker's job: one trial from its configuration; the record as a JSON-ready dict. With
    `record_path`, its HDF5 recording there (and with `rerun` a Rerun one beside it, .rrd); with
    `log_path`, the trial's progress lines (`cplace.progress`) go to that file, and only there."""
    observer = None
    if record_path is not None:
        from .record import TrialRecorder

        observer = TrialRecorder(record_path)
    if log_path is None:
        record, result = run_trial(config, observer)
    else:
        with show_progress(path=log_path, exclusive=True):
            record, result = run_trial(config, observer)
    if observer is not None:
        observer.write(record, result)
        if rerun:
            from .rerun_export import write_rerun

            write_rerun(observer.path, observer.path.with_suffix(".rrd"))
    return json.loads(json.dumps(record.as_dict(), default=float))


def environment(roadmaps: Iterable[Path] = ()) -> dict:
    """What a run's records depend on besides its configuration: the Python, the core's build
    (its version and libraries) and the Python packages the simulation and the pipeline compute
    with, and the roadmap files the trials shared (their names carry the digest of their
    settings; their sizes tell two builds apart). The same configuration in two environments can
    give different trials: the simulation is chaotic in the last bit."""
    from importlib import metadata

    from .. import build_info

    packages = {}
    for name in ("numpy", "scipy", "pybullet", "trimesh", "pybind11"):
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            packages[name] = None
    return {
        "python": sys.version.split()[0],
        "cplace": build_info(),
        "packages": packages,
        "roadmaps": {Path(f).name: Path(f).stat().st_size for f in roadmaps},
    }


def _record_environment(out: Path, current: dict) -> None:
    """Appends `current` to DIR/environment.json (a list, one entry per run that added trials)
    unless it is the last one there."""
    path = out / ENVIRONMENT_FILE
    runs = json.loads(path.read_text(encoding="utf-8")) if path.exists() else []
    if not runs or runs[-1] != current:
        runs.append(current)
        path.write_text(json.dumps(runs, indent=2) + "\n", encoding="utf-8")


def warm_roadmaps(spec: BenchSpec) -> float:
    """Builds (or loads) the roadmaps the trials share, once, before workers start: otherwise
    every worker would build the same ones at the same time. Returns the seconds it took."""
    return _warm(spec)[0]


def _warm(spec: BenchSpec) -> tuple[float, list[Path]]:
    """warm_roadmaps, and the roadmaps' files in the cache (none without a cache folder)."""
    from .. import _core
    from ..pipeline import ProposedPipeline
    from ..sim import SimulatedRobot, World

    start = time.perf_counter()
    config = from_dict(TrialConfig, spec.config(spec.keys()[0]))
    with World(config.world) as world:
        robot = SimulatedRobot(world)
        planner = ProposedPipeline(config.pipeline).planner(
            robot, _core.RobotModel.from_urdf(robot.urdf_path())
        )
    files = [planner.roadmap_cache_file(arm) for arm in ("left", "right")]
    return time.perf_counter() - start, [Path(f) for f in files if f and Path(f).is_file()]


def _run_shipped(roadmaps: dict[str, bytes], parent_cache: str, config: dict, *job) -> dict:
    """A Ray worker's job: the parent's roadmap files (name: bytes) written into this node's
    roadmap cache where it lacks them, then `run_one`. The parent's default cache folder
    (`parent_cache`) stands for this node's own default (its $CPLACE_CACHE or home); a folder
    the configuration names is used as named."""
    from ..pipeline.config import default_roadmap_cache

    planning = config["pipeline"]["planning"]
    if planning.get("cache_dir") == parent_cache:
        planning["cache_dir"] = str(default_roadmap_cache())
    if planning.get("cache_dir") and roadmaps:
        folder = Path(planning["cache_dir"])
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in roadmaps.items():
            target = folder / name
            if not target.is_file():  # (a scratch file of its own: workers of a node race)
                scratch = folder / f"{name}.{os.getpid()}.shipped.tmp"
                scratch.write_bytes(data)
                os.replace(scratch, target)
    return run_one(config, *job)


def _local_jobs(jobs: list[tuple], workers: int) -> Iterator:
    """(key, record or exception) as trials finish, in `workers` processes (inline for 1)."""
    if workers == 1:
        for key, *job in jobs:
            try:
                yield key, run_one(*job)
            except Exception as error:
                yield key, error
        return
    # "spawn": a fresh interpreter per worker, nothing of the parent's simulator state inherited.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        pending = {pool.submit(run_one, *job): key for key, *job in jobs}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                key = pending.pop(future)
                error = future.exception()
                yield key, error if error is not None else future.result()
    finally:
        # Interrupted: trials not started are dropped (a resume runs them), running ones end.
        pool.shutdown(wait=True, cancel_futures=True)


def _ray_jobs(jobs: list[tuple], address: str | None, roadmaps: Sequence[Path] = ()) -> Iterator:
    """(key, record or exception) as trials finish on a Ray cluster at `address`, with the
    `roadmaps` files shipped to the workers through the object store (_run_shipped)."""
    try:
        import ray
    except ImportError:
        raise RuntimeError(
            "backend: 'ray' needs the ray package (pip install 'cplace[ray]')"
        ) from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, log_to_driver=False, include_dashboard=False)
    try:
        from ..pipeline.config import default_roadmap_cache

        remote = ray.remote(num_cpus=1, max_retries=0)(_run_shipped)
        shipped = ray.put({path.name: path.read_bytes() for path in roadmaps})
        parent_cache = str(default_roadmap_cache())
        pending = {remote.remote(shipped, parent_cache, *job): key for key, *job in jobs}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                key = pending.pop(ref)
                try:
                    yield key, ray.get(ref)
                except Exception as error:
                    yield key, error
    finally:
        if started_here:
            ray.shutdown()


# ------------------------------------------------------------------------------ the run
@dataclass
class BenchRun:
    """What a call of `run_bench` did."""

    out: Path
    records: list[dict]  # every record in the folder, this run's and earlier ones
    ran: list[TrialKey]  # the trials this call ran
    skipped: list[TrialKey]  # already in the folder
    failed: dict[TrialKey, str]  # trials that raised (not written: a resume runs them again)
    wall_time_s: float
    roadmap_seconds: float = 0.0


def run_bench(
    spec: BenchSpec,
    out: str | Path,
    workers: int = 2,
    backend: str = "local",
    address: str | None = None,
    progress: bool | None = None,
    on_record: Callable[[dict], None] | None = None,
    rerun: bool = False,
) -> BenchRun:
    """Runs the trials of `spec` that `out` does not hold yet; writes each record to
    `out/trials.jsonl` as it finishes, then `summary.md` and `outcomes.png` (see report.py).
    Each trial's progress lines go to `out/logs/<trial>.log`.

    workers: processes on this machine (backend "local"); ignored by Ray, which uses its cluster.
    progress: a progress bar on stderr (default: when stderr is a terminal).
    rerun: a Rerun recording (.rrd) beside each trial's HDF5 one (needs spec.record).
    """
    if not isinstance(spec, BenchSpec):
        raise TypeError(f"spec: expected a BenchSpec, got {type(spec).__name__}")
    if rerun and not spec.record:
        raise ValueError("rerun: a Rerun recording is made from the HDF5 one; set spec.record")
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {list(BACKENDS)}, got {backend!r}")
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ValueError(f"workers: expected an integer >= 1, got {workers!r}")
    if address is not None and backend != "ray":
        raise ValueError("address: only the 'ray' backend connects to an address")
    start = time.perf_counter()
    out = Path(out)
    done = _prepare_folder(out, spec)
    keys = spec.keys()
    todo = [k for k in keys if k not in done]
    skipped = [k for k in keys if k in done]
    records_dir = out / RECORDS_DIR
    if spec.record:
        records_dir.mkdir(exist_ok=True)
    jobs = [
        (
            k,
            spec.config(k),
            str(records_dir / f"{k.name}.h5") if spec.record else None,
            str(out / LOGS_DIR / f"{k.name}.log"),
            rerun,
        )
        for k in todo
    ]
    roadmap_seconds, roadmaps = _warm(spec) if todo else (0.0, [])
    if todo:
        _record_environment(out, environment(roadmaps))
    if backend == "ray":
        results = _ray_jobs(jobs, address, roadmaps)
    else:
        results = _local_jobs(jobs, workers)
    failed: dict[TrialKey, str] = {}
    ran: list[TrialKey] = []
    bar = _progress_bar(len(todo), progress)
    try:
        with open(out / TRIALS_FILE, "a", encoding="utf-8") as trials:
            for key, result in results:
                if isinstance(result, BaseException):
                    failed[key] = f"{type(result).__name__}: {result}"
                    _bar_note(bar, f"{key.name} failed: {failed[key]}")
                else:
                    trials.write(json.dumps(result, default=float) + "\n")
                    trials.flush()
                    os.fsync(trials.fileno())
                    done[key] = result
                    ran.append(key)
                    if on_record is not None:
                        on_record(result)
                _bar_step(bar, done, ran)
    finally:
        if bar is not None:
            bar.close()
    records = list(done.values())  # the file's order: earlier records, then this run's
    if records:
        from .report import write_report

        write_report(out, records)
    return BenchRun(
        out, records, ran, skipped, failed, time.perf_counter() - start, roadmap_seconds
    )


def _progress_bar(total: int, progress: bool | None):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress or total == 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", dynamic_ncols=True, file=sys.stderr)


def _bar_step(bar, done: dict[TrialKey, dict], ran: Iterable[TrialKey]) -> None:
    if bar is None:
        return
    mine = [done[k] for k in ran]
    ok = sum(r["outcome"] in ("success", "marginal_success") for r in mine)
    bar.set_postfix_str(f"S+MS {ok}/{len(mine)}", refresh=False)
    bar.update(1)


def _bar_note(bar, text: str) -> None:
    if bar is None:
        print(text, file=sys.stderr)
    else:
        bar.write(text, file=sys.stderr)
