"""The ``cplace`` command line."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

import cplace
from cplace.pipeline import METHODS
from cplace.progress import show_progress


class UsageError(ValueError):
    """A bad option or argument of the command line: the message names it and says what was
    expected. `main` prints it as one line and exits with status 2 (argparse's own errors)."""

    def __init__(self, argument: str, expected: str) -> None:
        super().__init__(f"{argument}: {expected}")


def _integer(minimum: int):
    """An argparse type: an integer of at least `minimum`."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {text!r}")
        return value

    return parse


def _number(text: str, allowed, expected: str) -> float:
    """`text` as a float that `allowed` accepts, else argparse's error saying `expected`."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not allowed(value):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def _positive(text: str) -> float:
    """An argparse type: a finite number above 0."""
    return _number(text, lambda v: 0.0 < v < float("inf"), "a number above 0")


def _finite(text: str) -> float:
    """An argparse type: a finite number."""
    return _number(text, lambda v: abs(v) < float("inf"), "a finite number")


def _existing_file(text: str) -> str:
    """An argparse type: a file that exists."""
    from pathlib import Path

    if not Path(text).is_file():
        raise argparse.ArgumentTypeError(f"no such file {text!r}")
    return text


def _mesh_file(text: str) -> str:
    """An argparse type: an existing mesh file of a format the object library reads."""
    from pathlib import Path

    from cplace.objects.library import MESH_SUFFIXES

    _existing_file(text)
    if Path(text).suffix.lower() not in MESH_SUFFIXES:
        raise argparse.ArgumentTypeError(
            f"expected a mesh file ({', '.join(sorted(MESH_SUFFIXES))}), got {text!r}"
        )
    return text


def _print_info() -> None:
    info = cplace.build_info()
    print(f"cplace {info['version']} (core built with:)")
    width = max(len(lib["name"]) for lib in info["libraries"])
    for lib in info["libraries"]:
        print(f"  {lib['name']:<{width}}  {lib['version']:<8}  {lib['purpose']}")


def _cmd_info(_args: argparse.Namespace) -> int:
    _print_info()
    return 0


def _world_config(args: argparse.Namespace):
    from cplace.config import from_dict, load_yaml, to_dict
    from cplace.sim import WorldConfig

    base = load_yaml(WorldConfig, args.config) if args.config else WorldConfig()
    data = to_dict(base)
    data["seed"] = args.seed
    data["scene"]["opening"] = args.opening
    data["object"].update(
        {
            "name": args.object,
            "mesh": args.object_mesh,
            "size": args.object_size,
            "mass": args.object_mass,
        }
    )
    _apply_task(data, args)
    sensor = getattr(args, "sensor", None)
    hide_the_handle = (
        getattr(args, "initial_yaw", None) is None
        and args.object in HIDDEN_HANDLE
        and args.object_mesh is None
    )
    _apply_sensor(data, sensor or ("front-48" if hide_the_handle else None))
    if getattr(args, "initial_yaw", None) is not None:
        data["scene"]["initial_yaw_deg"] = args.initial_yaw
    elif hide_the_handle:
        _hide_the_handle(data)
    if getattr(args, "resting_face", None) is not None:
        data["scene"]["resting_face_normal"] = _vector(args.resting_face, "--resting-face")
    elif getattr(args, "task", None) == "flip" and data["scene"]["resting_face_normal"] is None:
        data["scene"]["resting_face_normal"] = _flip_resting_face(from_dict(WorldConfig, data))
    if args.width is not None:
        data["camera"]["width"] = args.width
    if args.height is not None:
        data["camera"]["height"] = args.height
    return from_dict(WorldConfig, data)


# The mugs of the paper's demonstration: upright, the handle (+x of the mug's frame) turned away
# from the sensor, seen from the front-48 mount, from which none of the handle shows (from the
# overhead high-80 mount its top does, over the rim). The mug stands 7 cm nearer the robot than
# the pick region's centre: the side that sensor sees faces away from the robot, and there the
# left arm still reaches it. The mug without a handle stands the same way.
HIDDEN_HANDLE = ("mug", "mug_no_handle")
HIDDEN_HANDLE_XY = (0.40, 0.30)


def _hide_the_handle(world: dict) -> None:
    """The mug demonstration's scene (front-48 unless --sensor is given): the mug upright at
    HIDDEN_HANDLE_XY (or --config's initial_xy), yawed so that its handle faces away from the
    world configuration's sensor."""
    import math

    camera = world["camera"]["position"]
    scene = world["scene"]
    x, y = scene["initial_xy"] or HIDDEN_HANDLE_XY
    scene["initial_xy"] = [x, y]
    scene["resting_face_normal"] = [0.0, 0.0, -1.0]
    scene["initial_yaw_deg"] = math.degrees(math.atan2(y - camera[1], x - camera[0]))


def _vector(text: str, argument: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not any(values):
        raise UsageError(argument, f"expected three numbers X,Y,Z, not all 0, got {text!r}")
    return values


def _flip_resting_face(config) -> list[float]:
    """The face the flip demonstration starts on: the object on its side (its middle extent up).
    Lying on its largest face, a box is flipped only with the cup or a finger under it: the top
    face it must end on is the only pair of faces the hand spans (README, "Placement tasks")."""
    import numpy as np

    from cplace.sim.scene import object_from_config

    extents = np.asarray(object_from_config(config.object).extents)
    normal = np.zeros(3)
    normal[int(np.argsort(extents)[1])] = -1.0
    return normal.tolist()


# --task: the region and the turn of cplace.sim.TaskConfig ("flip": upside down on the table).
TASK_PRESETS = {
    "opening": {"region": "opening"},
    "table": {"region": "table"},
    "slot": {"region": "slot"},
    "flip": {"region": "table", "turn": "upside_down"},
}


def _apply_task(world: dict, args: argparse.Namespace) -> None:
    """--task-file (a TaskConfig YAML), then --task and --turn over a world configuration."""
    from cplace.config import load_yaml, to_dict
    from cplace.sim import TaskConfig

    if getattr(args, "task_file", None):
        world["task"] = to_dict(load_yaml(TaskConfig, args.task_file))
    if getattr(args, "task", None) is not None:
        world["task"] = {**to_dict(TaskConfig()), **TASK_PRESETS[args.task]}
    if getattr(args, "turn", None) is not None:
        world["task"]["turn"] = args.turn


def _apply_sensor(world: dict, sensor: str | None) -> None:
    """The named sensor mount (--sensor; None: the configuration's) over a world configuration's
    camera, as a mapping."""
    from cplace.sim import SENSOR_PRESETS

    if sensor is not None:
        world["camera"].update(
            {k: list(v) if isinstance(v, tuple) else v for k, v in SENSOR_PRESETS[sensor].items()}
        )


def _render_scene(args: argparse.Namespace) -> int:
    import numpy as np

    from cplace.sim import World, admitted_approach_directions
    from cplace.sim.picture import save_scene_picture

    config = _world_config(args)
    with World(config) as world:
        frame = world.capture(rgb=True)
        path = save_scene_picture(frame, world.task, args.out)
        # Facts about the scene. The object's shape is printed from the judge's side: the
        # pipeline would see only the frame, the table height and the task.
        shape = world.judge.object_shape
        a, b, c = shape.canonical_dimensions
        opening = world.opening
        valid = frame.depth > 0
        print(
            f"scene: {shape.name} ({a * 1000:.0f} x {b * 1000:.0f} x {c * 1000:.0f} mm, "
            f"{shape.mass * 1000:.0f} g), seed {config.seed}"
        )
        print(
            f"  resting face normal {np.round(world.initial_stable_pose.support_normal, 3)} "
            f"(probability {world.initial_stable_pose.probability:.2f}), centre at "
            f"{np.round(world.judge.object_pose()[:3, 3], 3)} m"
        )
        if opening is not None:
            length, width = opening.size
            directions = admitted_approach_directions((a, b, c), width, length)
            print(
                f"  opening ({config.scene.opening}): {width * 1000:.0f} x "
                f"{length * 1000:.0f} mm, {opening.depth * 1000:.0f} mm deep, centre "
                f"{np.round(opening.T_world_opening[:3, 3], 3)}; admits {len(directions)} of 6 "
                "approach directions"
            )
        else:
            sx, sy, height = world.task.region_size
            print(
                f"  task: {config.task.name}, {world.task.kind} region {sx * 1000:.0f} x "
                f"{sy * 1000:.0f} mm"
                + (f", walls {height * 1000:.0f} mm" if np.isfinite(height) else "")
                + f", centre {np.round(world.task.T_world_region[:3, 3], 3)}"
            )
        print(
            f"  camera {frame.intrinsics.width}x{frame.intrinsics.height}: "
            f"{valid.mean() * 100:.1f} % of pixels return depth "
            f"({frame.depth[valid].min():.3f}-{frame.depth[valid].max():.3f} m), target mask "
            f"{int(frame.target_mask.sum())} px, robot {int(frame.robot_mask.sum())} px"
        )
        print(f"  table height {world.table_height:.3f} m; picture: {path}")
    return 0


def _cmd_scene(args: argparse.Namespace) -> int:
    return _render_scene(args)


def _trial_config(args: argparse.Namespace, world: bool = True):
    """The TrialConfig of --trial-config (or the default) with --roadmap-nodes and, for a single
    trial (`world`), the scene arguments applied."""
    from cplace.bench import TrialConfig
    from cplace.config import from_dict, load_yaml, to_dict

    base = load_yaml(TrialConfig, args.trial_config) if args.trial_config else TrialConfig()
    data = to_dict(base)
    if world:
        data["world"] = to_dict(_world_config(args))
    else:
        _apply_sensor(data["world"], getattr(args, "sensor", None))
    slip_mm, slip_deg = getattr(args, "slip_mm", 0.0), getattr(args, "slip_deg", 0.0)
    if slip_mm or slip_deg:
        if not (0 <= slip_mm <= 50 and 0 <= slip_deg <= 45):
            raise UsageError("--slip-mm/--slip-deg", "expected 0 to 50 mm and 0 to 45 degrees")
        data["world"]["disturbance"].update(slip=slip_mm / 1000.0, turn_deg=slip_deg)
    if getattr(args, "no_adaptation", False):
        data["pipeline"]["execution"]["adapt"] = False
    if args.roadmap_nodes is not None:
        data["pipeline"]["planning"]["roadmap_nodes"] = args.roadmap_nodes
    return from_dict(TrialConfig, data)


def _cmd_demo(args: argparse.Namespace) -> int:
    from cplace.bench.demo import summary_lines, write_demo

    config = _trial_config(args)
    record, paths = write_demo(config, args.out, animate=not args.no_animation, rerun=args.rerun)
    for line in summary_lines(record):
        print(line)
    for name, path in paths.items():
        print(f"  {name:<16} {path}")
    return 0


def _names(text: str, every: list[str], allowed: list[str], argument: str) -> list[str]:
    """'all' (`every`) or a comma-separated list of names from `allowed`."""
    if text.strip() == "all":
        return every
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in allowed]
    if not names or unknown:
        raise UsageError(argument, f"expected 'all' or names from {allowed}, got {text!r}")
    return names


def _bench_objects(text: str) -> tuple[list[str], list]:
    """--objects of `cplace bench`: 'all', or a comma-separated list of built-in names, folders
    of meshes (their objects.json, or every mesh at its own scale) and mesh files (at their own
    scale, 0.3 kg). The names to run, and the user meshes among them."""
    from pathlib import Path

    from cplace.bench.runner import PAPER_OBJECTS
    from cplace.objects import BUILTIN_OBJECTS
    from cplace.objects.irregular import load_object_set, mesh_object
    from cplace.objects.library import MESH_SUFFIXES

    if text.strip() == "all":
        return list(PAPER_OBJECTS), []
    names, meshes = [], []
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        path = Path(item)
        try:
            if path.is_dir():
                found = load_object_set(path)
            elif path.suffix.lower() in MESH_SUFFIXES:
                found = [mesh_object(path)]
            elif item in BUILTIN_OBJECTS:
                names.append(item)
                continue
            else:
                raise ValueError(
                    f"expected 'all', names from {sorted(BUILTIN_OBJECTS)}, folders of meshes or "
                    f"mesh files; got {item!r}"
                )
        except ValueError as error:
            raise UsageError("--objects", str(error)) from None
        meshes += found
        names += [m.name for m in found]
    if not names:
        raise UsageError("--objects", "expected at least one object")
    return names, meshes


def _cmd_bench(args: argparse.Namespace) -> int:
    from cplace.bench import BenchSpec, run_bench

    objects, meshes = _bench_objects(args.objects)
    spec = BenchSpec(
        methods=tuple(dict.fromkeys(args.method or ["proposed"])),
        objects=tuple(objects),
        openings=("wide", "narrow") if args.openings == "both" else (args.openings,),
        trials=args.trials,
        seed=args.seed,
        base=_trial_config(args, world=False),
        record=args.record or args.rerun,
        meshes=tuple(meshes),
    )
    run = run_bench(
        spec,
        args.out,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        progress=None if not args.quiet else False,
        rerun=args.rerun,
    )
    print(
        f"cplace bench: ran {len(run.ran)} trials in {run.wall_time_s:.0f} s "
        f"({len(run.skipped)} already done, {len(run.failed)} failed); {run.out}/summary.md"
    )
    for key, error in run.failed.items():
        print(f"  failed: {key.name}: {error}")
    return 1 if run.failed else 0


def _resolutions(text: str) -> list[tuple[int, int]]:
    try:
        pairs = [tuple(int(v) for v in item.lower().split("x")) for item in text.split(",")]
    except ValueError:
        pairs = []
    if not pairs or any(len(p) != 2 or min(p) <= 0 for p in pairs):
        raise UsageError("--resolutions", f"expected e.g. 640x480,1280x720, got {text!r}")
    return pairs


def _numbers(text: str, argument: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        values = []
    if not values:
        raise UsageError(argument, f"expected comma-separated numbers, got {text!r}")
    return values


def _cmd_study(args: argparse.Namespace) -> int:
    from cplace.bench.runner import PAPER_OBJECTS
    from cplace.bench.study import StudySensor, first_view_study
    from cplace.config import to_dict
    from cplace.objects import BUILTIN_OBJECTS

    objects = _names(args.objects, list(PAPER_OBJECTS), sorted(BUILTIN_OBJECTS), "--objects")
    if args.seeds < 1:
        raise UsageError("--seeds", f"expected at least 1, got {args.seeds}")
    try:
        sensors = [
            StudySensor(e, w, h)
            for e in _numbers(args.elevations, "--elevations")
            for w, h in _resolutions(args.resolutions)
        ]
    except UsageError:
        raise
    except ValueError as error:
        raise UsageError("--elevations", str(error)) from None
    base = to_dict(_trial_config(args, world=False))
    paths = first_view_study(
        args.out,
        sensors,
        objects=objects,
        openings=("wide", "narrow") if args.openings == "both" else (args.openings,),
        seeds=range(args.seed, args.seed + args.seeds),
        base=base,
        workers=args.workers,
        progress=None if args.quiet else print,
    )
    print(paths["table"].read_text(encoding="utf-8"))
    for name, path in paths.items():
        print(f"  {name:<8} {path}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from cplace.bench.report import write_report

    try:
        paths = write_report(args.dir)
    except FileNotFoundError:
        raise UsageError(
            "dir", f"expected a folder written by `cplace bench`; {args.dir!r} has no trials.jsonl"
        ) from None
    print(paths["summary"].read_text(encoding="utf-8"))
    for name, path in paths.items():
        print(f"  {name:<10} {path}")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from cplace.bench.record import replay

    paths = replay(args.file, args.out, pictures=args.pictures)
    if args.rerun is not None:
        from cplace.bench.rerun_export import write_rerun

        paths["rerun"] = write_rerun(args.file, args.rerun)
    for name, path in paths.items():
        print(f"  {name:<10} {path}")
    return 0


def _add_task_set_arguments(parser: argparse.ArgumentParser, out: str) -> None:
    """The tasks (objects x openings x seeds) and the run's settings of `bench` and `study`."""
    parser.add_argument(
        "--objects",
        default="all",
        help="'all' (the paper's five) or NAME,NAME,... (default all); for bench also folders of "
        "meshes (with an objects.json, or each mesh at its own scale in metres) and mesh files",
    )
    parser.add_argument("--openings", default="both", choices=["wide", "narrow", "both"])
    parser.add_argument(
        "--seed", type=_integer(0), default=0, help="the first world seed (default 0)"
    )
    parser.add_argument(
        "--workers", type=_integer(1), default=2, help="worker processes (default 2)"
    )
    parser.add_argument("--out", default=out, help=f"folder (default {out})")
    parser.add_argument(
        "--trial-config", type=_existing_file, default=None,
        help="a TrialConfig YAML file (the base)",
    )  # fmt: skip
    parser.add_argument(
        "--roadmap-nodes", type=_integer(2), default=None,
        help="PRM* milestones per arm (default 5000)",
    )  # fmt: skip


def _add_sensor_argument(parser: argparse.ArgumentParser) -> None:
    from cplace.sim import SENSOR_PRESETS

    parser.add_argument(
        "--sensor",
        default=None,
        choices=list(SENSOR_PRESETS),
        help="the sensor's mount and resolution (default: the configuration's, high-80)",
    )


def _add_scene_arguments(
    parser: argparse.ArgumentParser, out: str, opening: str = "wide", out_help: str = "picture"
) -> None:
    from cplace.objects import BUILTIN_OBJECTS
    from cplace.sim.config import TASK_TURNS

    parser.add_argument(
        "--object",
        default="cracker_box",
        choices=sorted(BUILTIN_OBJECTS),
        help="built-in object (default: cracker_box)",
    )
    parser.add_argument(
        "--object-mesh", type=_mesh_file, default=None, help="a user mesh (OBJ, STL, PLY)"
    )
    parser.add_argument(
        "--object-size", type=_positive, default=None,
        help="largest extent of --object-mesh, metres",
    )  # fmt: skip
    parser.add_argument("--object-mass", type=_positive, default=None, help="object mass, kg")
    parser.add_argument(
        "--opening", default=opening, choices=["wide", "narrow"], help=f"default: {opening}"
    )
    parser.add_argument(
        "--task",
        default=None,
        choices=sorted(TASK_PRESETS),
        help="the placement task: 'opening' (the default: into the receptacle), 'table' (a "
        "region of the table top), 'slot' (between two walls on it), 'flip' (upside down on the "
        "table)",
    )
    parser.add_argument(
        "--turn",
        default=None,
        choices=sorted(TASK_TURNS),
        help="the object's orientation at the end, relative to its initial pose",
    )
    parser.add_argument(
        "--task-file", type=_existing_file, default=None, help="a TaskConfig YAML file"
    )
    parser.add_argument(
        "--resting-face",
        default=None,
        help="X,Y,Z: the object's initial resting face, by its outward normal in the object's "
        "frame (default: drawn from the seed; for --task flip, the object on its side)",
    )
    parser.add_argument(
        "--initial-yaw",
        type=_finite,
        default=None,
        help="the object's initial yaw, degrees (default: drawn from the seed; for the mugs in "
        "`demo`, the yaw that turns the handle away from the sensor)",
    )
    parser.add_argument("--seed", type=_integer(0), default=0, help="the world's seed (default 0)")
    _add_sensor_argument(parser)
    parser.add_argument(
        "--width", type=_integer(1), default=None, help="pixels (default: the sensor's)"
    )
    parser.add_argument(
        "--height", type=_integer(1), default=None, help="pixels (default: the sensor's)"
    )
    parser.add_argument(
        "--config", type=_existing_file, default=None, help="a WorldConfig YAML file"
    )
    parser.add_argument("--out", default=out, help=f"{out_help} (default: {out})")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cplace",
        description="Task-driven perception and manipulation for constrained placement of "
        "unknown objects.",
    )
    parser.add_argument("--version", action="version", version=f"cplace {cplace.__version__}")
    _add_debug_argument(parser, False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    # --debug before or after the command; a subcommand's default must not undo the main one's.
    common = argparse.ArgumentParser(add_help=False)
    _add_debug_argument(common, argparse.SUPPRESS)
    every = {"parents": [common]}
    sub.add_parser(
        "info", **every, help="print the version and the libraries the core was built with"
    )
    demo = sub.add_parser(
        "demo",
        **every,
        help="one trial of the proposed pipeline: outcome, times, record and pictures",
    )
    _add_scene_arguments(demo, "runs/demo", opening="narrow", out_help="folder to write")
    demo.add_argument(
        "--trial-config", type=_existing_file, default=None, help="a TrialConfig YAML file"
    )
    demo.add_argument(
        "--roadmap-nodes", type=_integer(2), default=None,
        help="PRM* milestones per arm (default 5000)",
    )  # fmt: skip
    demo.add_argument("--no-animation", action="store_true", help="skip execution.gif")
    demo.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    demo.add_argument(
        "--rerun", default=None, metavar="FILE.rrd",
        help="also a Rerun recording of the trial (open it with `rerun FILE.rrd`; needs "
        "cplace[viz]), and its HDF5 recording as OUT/trial.h5",
    )  # fmt: skip
    bench = sub.add_parser(
        "bench",
        **every,
        help="the benchmark: trials of the methods over objects x openings x seeds, in "
        "parallel, resumable; trials.jsonl, summary.md (Tables I-II), outcomes.png",
    )
    bench.add_argument(
        "--method",
        action="append",
        # The pipelines, and the oracle (cplace.bench.oracle: the ceiling, not a pipeline).
        choices=[*METHODS, "oracle"],
        help="a method to run (repeat for several; default: proposed; oracle: the truth given)",
    )
    _add_task_set_arguments(bench, "runs/bench")
    bench.add_argument(
        "--trials", type=_integer(1), default=12, help="seeds per object and opening"
    )
    bench.add_argument("--record", action="store_true", help="an HDF5 recording per trial")
    bench.add_argument(
        "--rerun", action="store_true",
        help="a Rerun recording per trial too, beside its HDF5 one (implies --record; needs "
        "cplace[viz])",
    )  # fmt: skip
    bench.add_argument("--backend", default="local", choices=["local", "ray"])
    bench.add_argument("--address", default=None, help="the Ray cluster's address")
    _add_sensor_argument(bench)
    bench.add_argument(
        "--slip-mm", type=float, default=0.0,
        help="an in-hand slip of this many mm along the cup's face at a random moment of the "
        "carry (default 0: none)",
    )  # fmt: skip
    bench.add_argument(
        "--slip-deg", type=float, default=0.0, help="... and a turn about the cup's axis, degrees"
    )
    bench.add_argument(
        "--no-adaptation", action="store_true",
        help="execute plans as made, whatever tracking sees (the ablation)",
    )  # fmt: skip
    bench.add_argument(
        "--quiet", action="store_true",
        help="no progress bar or lines on stderr (each trial's lines are in OUT/logs/)",
    )  # fmt: skip
    study = sub.add_parser(
        "study",
        **every,
        help="first-view: the share of tasks planned over S u U from the first view alone, "
        "against the sensor's elevation and resolution (first_view.jsonl, .md, .png)",
    )
    study.add_argument("kind", choices=["first-view"], help="the study to run")
    study.add_argument(
        "--elevations",
        default="48,60,70,80",
        help="sensor elevations, degrees (default 48,60,70,80)",
    )
    study.add_argument(
        "--resolutions", default="640x480,1280x720", help="WxH,... (default 640x480,1280x720)"
    )
    _add_task_set_arguments(study, "runs/study")
    study.add_argument("--seeds", type=_integer(1), default=2, help="seeds per object and opening")
    study.add_argument("--quiet", action="store_true", help="no line per task")
    report = sub.add_parser(
        "report", **every, help="re-render summary.md and outcomes.png of a bench"
    )
    report.add_argument("dir", help="a folder written by `cplace bench`")
    replay = sub.add_parser(
        "replay", **every, help="pictures and a tracked-versus-true pose plot of a recorded trial"
    )
    replay.add_argument(
        "file", type=_existing_file, help="an HDF5 recording (cplace bench --record)"
    )
    replay.add_argument("--out", default="runs/replay", help="folder (default runs/replay)")
    replay.add_argument("--pictures", type=_integer(1), default=12, help="frames on the sheet")
    replay.add_argument(
        "--rerun", default=None, metavar="FILE.rrd",
        help="also the recording as a Rerun recording (needs cplace[viz])",
    )  # fmt: skip
    _add_scene_arguments(
        sub.add_parser(
            "scene",
            **every,
            help="render a scene: RGB and depth side by side, the opening outlined",
        ),
        "scene.png",
        out_help="picture to write",
    )
    return parser


_COMMANDS = {
    "info": _cmd_info,
    "demo": _cmd_demo,
    "scene": _cmd_scene,
    "bench": _cmd_bench,
    "study": _cmd_study,
    "report": _cmd_report,
    "replay": _cmd_replay,
}


def _add_debug_argument(parser: argparse.ArgumentParser, default) -> None:
    parser.add_argument(
        "--debug", action="store_true", default=default,
        help="on an error, the Python traceback rather than one line",
    )  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """The command line. A bad option or argument, or input the library refuses (its ValueError,
    a missing file), ends in one line naming it and exit status 2, as argparse's own errors do;
    with --debug, in the traceback. Ctrl-C ends with status 130."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        if getattr(args, "quiet", False):
            return _COMMANDS[args.command](args)
        with show_progress():
            return _COMMANDS[args.command](args)
    except (ValueError, OSError) as error:
        if args.debug:
            raise
        parser.exit(2, f"cplace {args.command}: error: {error}\n")
    except KeyboardInterrupt:
        if args.debug:
            raise
        parser.exit(130, f"cplace {args.command}: interrupted\n")
    except BrokenPipeError:  # `cplace info | head`: the reader left; so does cplace, quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
