"""The ``millipede`` command line: run a scenario, view it in a browser, describe the install.

millipede run [SCENARIO] [--seconds S] [--out DIR] [--video FILE] [--set NAME=VALUE ...]
millipede view [SCENARIO] [--port P] [--host H] [--recording FILE]
millipede info [SCENARIO]
"""

from __future__ import annotations

import argparse
import copy
import difflib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

import millipede as mp
from millipede import spec as specs
from millipede._checks import FileFormatError, clip, cut

DESCRIPTION = "An artificial millipede: run scenarios, view them in a browser, describe the install."


class UserError(Exception):
    """A mistake in the command line or its inputs: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a bad argument is a UserError (one line, exit status 2, from main)
    rather than the usage text and SystemExit."""

    def error(self, message: str):
        raise UserError(f"{message} (see {self.prog} --help)")


# ---------------------------------------------------------------------------------------
# scenarios


def scenario_dirs() -> list[Path]:
    """Where shipped scenarios are looked up by name: the package's scenarios/ (a wheel) and
    the source tree's examples/scenarios/."""
    here = Path(__file__).resolve().parent
    return [d for d in (here / "scenarios", here.parent.parent / "examples" / "scenarios") if d.is_dir()]


def shipped_scenarios() -> dict[str, Path]:
    """Shipped scenario names -> files."""
    out: dict[str, Path] = {}
    for d in reversed(scenario_dirs()):
        for p in sorted(d.glob("*.toml")):
            out[p.stem] = p
    return dict(sorted(out.items()))


def resolve_scenario(name: str) -> Path:
    """A scenario file from a path or a shipped name; UserError naming it otherwise."""
    p = Path(name)
    if p.suffix.lower() in (".toml", ".json") or os.sep in name:
        if not p.is_file():
            raise UserError(f"SCENARIO {name!r}: no such file")
        return p
    shipped = shipped_scenarios()
    if name in shipped:
        return shipped[name]
    raise UserError(
        f"SCENARIO {name!r}: not a file and not a shipped scenario (shipped: {', '.join(shipped) or 'none'})"
    )


def _parse_value(text: str, default, key: str):
    if isinstance(default, bool):
        low = text.strip().lower()
        if low in ("1", "true", "yes", "on"):
            return True
        if low in ("0", "false", "no", "off"):
            return False
        raise UserError(f"--set {key}={text}: expected true or false")
    if isinstance(default, int):
        try:
            return int(text)
        except ValueError:
            raise UserError(f"--set {key}={text}: expected an integer") from None
    if isinstance(default, float):
        try:
            return float(text)
        except ValueError:
            raise UserError(f"--set {key}={text}: expected a number") from None
    return text


def apply_settings(spec: dict, settings: list[str], source: str | None = None) -> dict:
    """Applies ``NAME=VALUE`` settings to a spec: NAME is a WorldParams field (``dt``, or
    ``world.dt``) or a MillipedeParams field (``segments``, or ``millipede.segments`` for every
    millipede, ``millipede[1].segments`` for one). ``source`` (the file) names where a table
    the settings go into is not one (ScenarioError)."""
    world_fields = mp.WorldParams().to_dict()
    creature_fields = mp.MillipedeParams().to_dict()
    if not settings:
        return spec
    where = f"{source}: " if source else ""
    if not isinstance(spec, dict):
        raise specs.ScenarioError(f"{where}expected a table (dict) at the top, got {type(spec).__name__}")
    if not isinstance(spec.get("world", {}), dict):
        raise specs.ScenarioError(f"{where}world: expected a table, got {type(spec['world']).__name__}")
    creatures = spec.get("millipedes", [])
    if not isinstance(creatures, list):
        raise specs.ScenarioError(f"{where}millipedes: expected a list of tables, got {type(creatures).__name__}")
    for i, c in enumerate(creatures):
        if not isinstance(c, dict) or not isinstance(c.get("params", {}), dict):
            raise specs.ScenarioError(f"{where}millipedes[{i}]: expected a table with a params table")
    spec = copy.deepcopy(spec)
    if settings and "state" in spec:
        raise UserError("--set: this scenario carries a saved state; its parameters cannot be changed")
    for item in settings:
        if "=" not in item:
            raise UserError(f"--set {item!r}: expected NAME=VALUE (e.g. --set dt=0.001)")
        key, text = item.split("=", 1)
        key = key.strip()
        scope, _, name = key.rpartition(".")
        which = None
        if scope.startswith("millipede["):
            try:
                which = int(scope[len("millipede[") :].rstrip("]"))
            except ValueError:
                raise UserError(f"--set {key}: expected millipede[INDEX].NAME") from None
            scope = "millipede"
        if scope in ("", "world") and name in world_fields and (scope == "world" or name not in creature_fields):
            spec.setdefault("world", {})[name] = _parse_value(text, world_fields[name], key)
        elif scope in ("", "millipede", "millipedes") and name in creature_fields:
            value = _parse_value(text, creature_fields[name], key)
            creatures = spec.get("millipedes", [])
            if which is not None and not 0 <= which < len(creatures):
                raise UserError(f"--set {key}: the scenario has {len(creatures)} millipede(s)")
            for i, c in enumerate(creatures):
                if which is None or i == which:
                    c.setdefault("params", {})[name] = value
        elif scope in ("", "millipede", "millipedes") and name in PLACEMENT_KEYS:
            value = _parse_placement(name, text, key)
            creatures = spec.get("millipedes", [])
            if which is not None and not 0 <= which < len(creatures):
                raise UserError(f"--set {key}: the scenario has {len(creatures)} millipede(s)")
            for i, c in enumerate(creatures):
                if which is None or i == which:
                    c[name] = value
        else:
            close = difflib.get_close_matches(
                name, list(world_fields) + list(creature_fields) + list(PLACEMENT_KEYS), n=3
            )
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise UserError(
                f"--set {key}: not a WorldParams or MillipedeParams field{hint} nor a placement key "
                f"({', '.join(PLACEMENT_KEYS)})"
            )
    return spec


#: The keys of a millipede's placement --set takes (brain=false, heading=1.57, position=0.1,0.2).
PLACEMENT_KEYS = ("brain", "random_legs", "heading", "height", "position")


def _parse_placement(name: str, text: str, key: str):
    if name in ("brain", "random_legs"):
        return _parse_value(text, True, key)
    if name == "position":
        parts = text.split(",")
        try:
            xy = [float(v) for v in parts]
        except ValueError:
            xy = []
        if len(xy) != 2 or not all(math.isfinite(v) for v in xy):
            raise UserError(f"--set {key}={text}: expected two finite numbers x,y [m] (e.g. position=0.1,0.2)")
        return xy
    try:
        v = float(text)
    except ValueError:
        raise UserError(f"--set {key}={text}: expected a number") from None
    if not math.isfinite(v):
        raise UserError(f"--set {key}={text}: expected a finite number")
    return v


# ---------------------------------------------------------------------------------------
# summaries


def _round(x, digits: int = 5):
    """Floats to ``digits`` significant digits, recursively (ints, bools, strings as they are)."""
    if isinstance(x, bool) or x is None or isinstance(x, (int, str)):
        return x
    if isinstance(x, float):
        if not math.isfinite(x):
            return None
        return float(f"{x:.{digits}g}")
    if isinstance(x, dict):
        return {k: _round(v, digits) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_round(v, digits) for v in x]
    if isinstance(x, np.generic):
        return _round(x.item(), digits)
    return x


def millipede_summary(rec: mp.Recording, k: int, world: mp.World) -> dict:
    """What one millipede did: distance, speed, food, modes, touches, energy, and the gait
    figures if it has legs (millipede.analysis.summary) or the drop figures if not."""
    from millipede import analysis

    t = rec.tracks[k]
    m = world.millipedes[t.millipede]
    p = m.params
    head = t.positions[:, 0, :2]
    path = float(np.linalg.norm(np.diff(head, axis=0), axis=1).sum()) if t.samples > 1 else 0.0
    out: dict = {
        "millipede": t.millipede,
        "segments": m.segments,
        "legs": p.legs,
        "brain": m.has_brain,
        "head_path_m": path,
        "head_displacement_m": float(np.linalg.norm(head[-1] - head[0])),
        "food_eaten": len(rec.eaten(t.millipede)),
        "obstacle_hits": int(m.obstacle_hits),
        "energy_start_J": float(t.energies[0].sum()),
        "energy_end_J": float(t.energies[-1].sum()),
    }
    if m.has_brain:
        out["time_fraction_per_mode"] = t.mode_fractions()
        out["antenna_touch_fraction"] = float(t.antenna_touch.any(axis=1).mean())
    if p.legs:
        if rec.duration > 0:
            h = analysis.GaitHistory.from_recording(t)
            out.update(
                {
                    f"gait_{k2}" if k2 in ("segments", "duration_s") else k2: v
                    for k2, v in analysis.summary(h).items()
                    if k2 not in ("segments", "duration_s")
                }
            )
    else:
        radius = p.body_width / 2
        out["final_head_height_m"] = float(t.positions[-1, 0, 2])
        out["resting_height_m"] = radius - p.segment_mass * world.params.gravity / world.params.ground_stiffness
        out["max_penetration_m"] = float((radius - t.positions[..., 2]).max())
        out["final_max_speed_m_s"] = float(np.abs(t.velocities[-1]).max())
    return out


def run_summary(
    name: str, description: str, rec: mp.Recording, world: mp.World, wall: float, steps: int | None = None
) -> dict:
    """The summary of a run: the same keys for every scenario (plus each millipede's own).
    ``simulated_s`` and ``steps`` are the run's (a scenario with a saved state starts at
    ``start_s`` > 0)."""
    wp = world.params
    start = float(rec.tracks[0].times[0]) if rec.tracks and rec.tracks[0].samples else 0.0
    summary = {
        "scenario": name,
        "description": description,
        "version": mp.__version__,
        "integrator": wp.integrator,
        "backend": wp.backend,
        "dt_s": wp.dt,
        "seed": wp.seed,
        "start_s": start,
        "simulated_s": world.time - start,
        "steps": world.step_count if steps is None else steps,
        "wall_s": wall,
        "millipedes": len(world.millipedes),
        "obstacles": len(world.obstacles),
        "food_total": rec.food_total,
        "food_eaten": len(rec.eaten()),
        "eaten_at_s": [e["time"] for e in rec.eaten()],
        "samples": rec.tracks[0].samples,
    }
    per = [millipede_summary(rec, k, world) for k in range(len(rec.tracks))]
    if per:
        first = dict(per[0])
        first.pop("millipede")
        summary.update({k: v for k, v in first.items() if k not in ("food_eaten",)})
    if len(per) > 1:
        summary["per_millipede"] = per
    return _round(summary)


def _write_summary(out: Path, summary: dict) -> list[str]:
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    lines = [f"{k:34s} {v}" for k, v in summary.items() if k != "per_millipede"]
    (out / "summary.txt").write_text("\n".join(lines) + "\n")
    return lines


# ---------------------------------------------------------------------------------------
# run


def _check_out(out: Path) -> None:
    if "\0" in str(out):
        raise UserError(f"--out {cut(str(out))}: a path without NUL bytes expected")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".millipede-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise UserError(f"--out {str(out)!r}: cannot write there ({e.strerror or e})") from None


def _figures(rec: mp.Recording, world: mp.World, out: Path, name: str, summary: dict) -> list[str]:
    from millipede import analysis, plots

    written = [plots.top_view(rec, str(out / "top_view.png"), title=_title(name, summary, world))]
    p = world.millipedes[0].params
    if p.legs and rec.duration > 0:
        h = analysis.GaitHistory.from_recording(rec.tracks[0])
        rl, rr = summary.get("R_left"), summary.get("R_right")
        r_text = f"R (left / right) = {_fmt(rl)} / {_fmt(rr)}"
        conv = summary.get("convergence_cycles")
        conv_text = f"converged in {conv:g} cycles" if conv is not None else "not converged"
        written.append(
            plots.gait_figure(
                h,
                str(out / "gait.png"),
                title=f"{name}: {p.segments} segments; {r_text}, "
                f"{summary.get('direction_left')} wave (left), {conv_text}",
            )
        )
    if not p.legs:
        written.append(
            plots.drop_figure(
                rec.tracks[0],
                str(out / "drop.png"),
                title=f"{name}: a {p.segments}-node body on the ground "
                f"({world.params.integrator}, dt = {world.params.dt:g} s)",
                body_width=p.body_width,
            )
        )
    return written


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.2f}"


def _title(name: str, summary: dict, world: mp.World) -> str:
    parts = [f"millipede {mp.__version__}: {name}, seed {summary['seed']}, {summary['simulated_s']:g} s"]
    if summary["food_total"]:
        parts.append(f"{summary['food_eaten']} of {summary['food_total']} food eaten")
    return "; ".join(parts)


def _run(args: argparse.Namespace) -> int:
    path = resolve_scenario(args.scenario)
    name = path.stem
    try:
        raw = specs.read_spec(path)
    except FileNotFoundError as e:
        raise UserError(str(e)) from None
    settings = list(args.set or [])
    for flag, field in (("integrator", "integrator"), ("dt", "dt"), ("seed", "seed")):
        value = getattr(args, flag)
        if value is not None:
            settings.append(f"world.{field}={value}")
    spec = apply_settings(raw, settings, source=str(path))
    # the file's own run table first: a bad run.seconds is the file's key, not --seconds
    reader = specs._Reader(str(path))
    reader.table(spec, "", specs._TOP)
    run_table = dict(reader.run(spec["run"])) if "run" in spec else {}
    if args.seconds is not None:
        seconds = args.seconds
        if not math.isfinite(seconds) or seconds < 0:
            raise UserError(f"--seconds {seconds:g}: expected a finite number of simulated seconds >= 0")
    else:
        seconds = float(run_table.get("seconds", 20.0))
    if args.video is not None and "\0" in args.video:
        raise UserError(f"--video {cut(args.video)}: a path without NUL bytes expected")
    if args.video is not None:  # the name, the extension and the renderer before the run
        from millipede.plots.video import video_path

        if not args.video.strip():
            raise UserError("--video '': a file name expected (FILE.mp4 or FILE.gif)")
        try:
            video_path(Path(args.video))  # (refuses a name it cannot write)
        except ValueError:
            raise UserError(f"--video {cut(args.video)}: a video must end in .mp4 or .gif (or .m4v, .mov)") from None
        if args.video_view == "3d":
            try:
                import vtk  # noqa: F401
            except ImportError:
                raise UserError("--video: the 3D view needs VTK (pip install vtk); or use --video-view top") from None
    out = Path(args.out)
    _check_out(out)
    if not args.no_plots or args.video:
        from millipede.plots import require_matplotlib

        try:
            require_matplotlib()
        except ModuleNotFoundError as e:
            raise UserError(f"{e} (or run with --no-plots and without --video)") from None
    try:
        world = specs.from_spec(spec, source=str(path))
    except specs.ScenarioError as e:
        raise _blame_settings(e, raw, settings, path) from None
    if not world.millipedes:
        raise UserError(f"SCENARIO {str(path)!r}: no millipedes to run (add a [[millipedes]] table)")
    dt = world.params.dt
    every = args.every if args.every is not None else max(1, int(round(0.01 / dt)))
    if every < 1:
        raise UserError(f"--every {every}: expected an integer >= 1")
    progress = not args.quiet  # the bar appears once the run has taken a second
    start, first_step = time.perf_counter(), world.step_count
    rec = mp.record(world, seconds, every=every, progress=progress)
    wall = time.perf_counter() - start
    summary = run_summary(
        name, str(run_table.get("description", "")), rec, world, wall, steps=world.step_count - first_step
    )
    lines = _write_summary(out, summary)
    written = [str(out / "summary.json"), str(out / "summary.txt")]
    written.append(str(rec.save(out / "recording.npz")))
    if not args.no_plots:
        written += _figures(rec, world, out, name, summary)
    if args.video:
        from millipede import plots

        video = Path(args.video)
        if not video.is_absolute() and video.parent == Path("."):
            video = out / video
        target, how = plots.video_path(video)
        if how == "pillow" and video.suffix.lower() != ".gif":
            print(f"millipede: ffmpeg not found: writing a GIF instead, {target}", file=sys.stderr)
        if args.video_view == "3d":
            from millipede import render

            written.append(str(render.write_video(rec, target)))
        else:
            written.append(str(plots.write_video(rec, target, title=f"millipede {mp.__version__}: {name}")))
    if not args.quiet:
        print("\n".join(lines))
        print("wrote " + ", ".join(written))
    return 0


def _blame_settings(error, raw: dict, settings: list[str], path) -> Exception:
    """The error of a world that does not build: if the file alone builds, a --set made it
    wrong, and the UserError names that --set (the one whose field the error names)."""
    if not settings:
        return error
    try:
        specs.from_spec(raw, source=str(path))
    except specs.ScenarioError:
        return error  # the file itself is wrong
    except Exception:  # noqa: BLE001 - anything else: the original error stands
        return error
    message = str(error)
    prefix = f"{path}: "
    if message.startswith(prefix):
        message = message[len(prefix) :]
    named = [s for s in settings if s.split("=", 1)[0].rpartition(".")[2].strip() in message]
    culprit = named[-1] if named else " ".join(settings)
    return UserError(f"--set {culprit}: {message}")


# ---------------------------------------------------------------------------------------
# view, info


def _view(args: argparse.Namespace) -> int:
    world = None
    if args.scenario is not None or args.recording is None:
        path = resolve_scenario(args.scenario or "walk")
        world = specs.from_spec(
            apply_settings(specs.read_spec(path), list(args.set or []), source=str(path)), source=str(path)
        )
    recording = None
    if args.recording:
        try:
            recording = mp.Recording.load(args.recording)
        except FileFormatError:
            raise  # it names the file
        except (FileNotFoundError, TypeError, ValueError) as e:
            raise UserError(f"--recording {cut(args.recording)}: {e}") from None
    if not 0 <= args.port < 65536:
        raise UserError(f"--port {args.port}: expected 0 (any free port) .. 65535")
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise UserError(f"--speed {args.speed:g}: expected a real-time factor > 0")
    import importlib

    try:
        viewer = importlib.import_module("millipede.viewer")
    except ModuleNotFoundError as e:
        if e.name == "millipede.viewer":
            raise UserError("this millipede has no browser viewer (no module millipede.viewer)") from None
        raise UserError(f"the browser viewer needs {e.name or 'viser'}: pip install 'millipede[viewer]'") from None
    try:
        viewer.serve(world, port=args.port, host=args.host, recording=recording, speed=args.speed, paused=args.paused)
    except ModuleNotFoundError as e:
        raise UserError(f"the browser viewer needs {e.name or 'viser'}: pip install 'millipede[viewer]'") from None
    except ImportError as e:
        raise UserError(str(e)) from None
    return 0


def _extras() -> dict[str, bool]:
    import importlib.util

    return {
        name: importlib.util.find_spec(module) is not None
        for name, module in (
            ("plot (matplotlib)", "matplotlib"),
            ("viewer (viser)", "viser"),
            ("rl (gymnasium)", "gymnasium"),
            ("progress (tqdm)", "tqdm"),
            ("hdf5 (h5py)", "h5py"),
        )
    }


def _info(args: argparse.Namespace) -> int:
    if args.scenario:
        path = resolve_scenario(args.scenario)
        spec = specs.read_spec(path)
        world = specs.from_spec(spec, source=str(path))
        run = spec.get("run", {})
        print(f"scenario      {path}")
        if run.get("description"):
            print(f"description   {run['description']}")
        print(
            f"seconds       {run.get('seconds', 20.0) if isinstance(run, dict) else 20.0} (default of `millipede run`)"
        )
        wp = world.params
        print(f"world         dt {wp.dt:g} s, {wp.integrator}, {wp.backend}, seed {wp.seed}")
        print(f"terrain       {'height field' if world.height_field is not None else 'flat'}")
        print(f"obstacles     {len(world.obstacles)}")
        print(f"food          {len(world.food)}")
        for m in world.millipedes:
            pl = m.placement
            print(
                f"millipede {m.index}   {m.segments} segments, legs {m.params.legs}, brain {m.has_brain}, "
                f"at ({pl['position'][0]:g}, {pl['position'][1]:g}) m heading {pl['heading']:g} rad, "
                f"random legs {pl['random_legs']}"
            )
        return 0
    print(f"millipede     {mp.__version__}")
    print(f"python        {sys.version.split()[0]} ({sys.executable})")
    print(f"package       {Path(mp.__file__).parent}")
    backends = mp.backends() if hasattr(mp, "backends") else ["native"]
    print(f"backends      {', '.join(backends)}")
    try:
        print(f"cmake config  {mp.cmake_dir()}")
    except FileNotFoundError:
        print("cmake config  not installed (a source checkout)")
    for name, ok in _extras().items():
        print(f"extra         {name}: {'installed' if ok else 'missing'}")
    print("scenarios     " + ", ".join(shipped_scenarios()))
    return 0


# ---------------------------------------------------------------------------------------
# the parser


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {cut(text)}") from None
    return v


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {cut(text)}") from None


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="millipede",
        description=DESCRIPTION,
        epilog="Shipped scenarios: " + ", ".join(shipped_scenarios()) + ". `millipede COMMAND --help` for more.",
    )
    parser.add_argument("--version", action="version", version=f"millipede {mp.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    scenario_help = (
        "a scenario: a .toml or .json file, or the name of a shipped one ("
        + ", ".join(shipped_scenarios())
        + "); default: walk"
    )

    run = sub.add_parser(
        "run",
        help="run a scenario; write a summary, the recording, figures and optionally a video",
        description="Runs a scenario for some simulated seconds and writes into --out: summary.json and "
        "summary.txt (what happened), recording.npz (every millipede's channels and the scenario; "
        "millipede.Recording.load reads it), top_view.png, gait.png (legged creatures) or drop.png "
        "(legless), and with --video a video from above.",
    )
    run.add_argument("scenario", nargs="?", default="walk", metavar="SCENARIO", help=scenario_help)
    run.add_argument(
        "--seconds",
        type=_number,
        default=None,
        help="simulated seconds to run (>= 0; default: the scenario's run.seconds, else 20)",
    )
    run.add_argument("--out", default="results", help="output folder (default: results)")
    run.add_argument(
        "--video",
        default=None,
        metavar="FILE",
        help="also write a video (see --video-view): FILE.mp4 (needs ffmpeg; without it a .gif is "
        "written instead) or FILE.gif; a bare file name goes into --out",
    )
    run.add_argument(
        "--video-view",
        default="3d",
        choices=["3d", "top"],
        help="the video's view: 3d (default; millipede.render, 640x480 at 30 fps, a camera "
        "following the creature; needs VTK) or top (the old matplotlib view from above)",
    )
    run.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="change a parameter: any WorldParams field (dt=0.001, world.seed=3) or "
        "MillipedeParams field for every millipede (segments=30) or one "
        "(millipede[0].push_speed=1.2), or a placement key (brain=false, random_legs=true, "
        "heading=1.57, height=0.02, position=0.1,0.2); repeatable",
    )
    run.add_argument(
        "--integrator",
        default=None,
        choices=["implicit", "bdf2", "implicit_scalar", "explicit"],
        help="time integrator (default: the scenario's, else implicit): implicit = backward "
        "Euler with the full spring Jacobian; bdf2 = second-order BDF with the spring and "
        "bending Jacobians; implicit_scalar = the source paper's scheme; "
        "explicit = symplectic Euler (needs a small dt)",
    )
    run.add_argument("--dt", type=_number, default=None, help="time step [s] (default: the scenario's, else 2e-3)")
    run.add_argument(
        "--seed",
        type=_positive_int,
        default=None,
        help="seed of the world's random stream (default: the scenario's, else 0)",
    )
    run.add_argument(
        "--every",
        type=_positive_int,
        default=None,
        help="record every N steps (default: every 10 ms of simulated time)",
    )
    run.add_argument("--no-plots", action="store_true", help="write no figures (no matplotlib needed)")
    run.add_argument(
        "--quiet",
        action="store_true",
        help="print nothing but errors: no progress bar (otherwise shown once a run takes more "
        "than a second), no summary, no list of the files written",
    )
    run.set_defaults(func=_run)

    view = sub.add_parser(
        "view",
        help="serve a live 3D view of a scenario (or play a recording) in the browser",
        description="Serves a live 3D view of a scenario in the browser (viser; pip install "
        "'millipede[viewer]'): body, legs, antennas, obstacles, food and brain mode, with pause, "
        "speed and step. With --recording it plays a saved recording instead.",
    )
    view.add_argument(
        "scenario",
        nargs="?",
        default=None,
        metavar="SCENARIO",
        help=scenario_help.replace("default: walk", "default: walk, or the recording's world"),
    )
    view.add_argument(
        "--port",
        type=_positive_int,
        default=8080,
        help="port (default 8080; 0: any free port; a taken port: the next free one)",
    )
    view.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    view.add_argument("--recording", default=None, metavar="FILE", help="play this recording (.npz or .h5)")
    view.add_argument("--speed", type=_number, default=1.0, help="real-time factor (default 1.0)")
    view.add_argument("--paused", action="store_true", help="start with time stopped (step or play from the page)")
    view.add_argument("--set", action="append", metavar="NAME=VALUE", help="change a parameter, as for run")
    view.set_defaults(func=_view)

    info = sub.add_parser(
        "info",
        help="print the version, the build, the installed extras and the shipped scenarios",
        description="Without SCENARIO: the version, backends, CMake package, installed extras and "
        "shipped scenarios. With SCENARIO: what it holds.",
    )
    info.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO", help="a scenario to describe")
    info.set_defaults(func=_info)

    ver = sub.add_parser("version", help="print the version")
    ver.set_defaults(func=lambda a: print(mp.__version__) or 0)

    try:
        from millipede.sweep import add_sweep_command
    except ImportError:
        add_sweep_command = None
    if add_sweep_command is not None:
        add_sweep_command(sub)
    return parser


def _fail(message: str, status: int = 2) -> int:
    print(f"millipede: error: {clip(message, 600)}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    """The ``millipede`` command: returns the exit status. Bad input (an argument, a file or
    one of its keys) is one line on stderr naming it and status 2, never a traceback; an
    unexpected failure is one line and status 1 (``MILLIPEDE_TRACEBACK=1`` shows it)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return args.func(args)
    except UserError as e:
        return _fail(str(e))
    except (ValueError, TypeError, mp.SimulationError, FileNotFoundError, ModuleNotFoundError) as e:
        return _fail(str(e))  # the library's refusals name the field or the file
    except OSError as e:
        return _fail(str(e) if e.filename is None or str(e.filename) in str(e) else f"{e.filename}: {e.strerror or e}")
    except RecursionError:
        return _fail("an input nested too deeply to read")
    except MemoryError:
        return _fail("not enough memory for this (fewer segments, seconds or a larger --every?)")
    except KeyboardInterrupt:
        print("millipede: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - a bug, not bad input: still one line
        if os.environ.get("MILLIPEDE_TRACEBACK") == "1":
            raise
        return _fail(f"internal error: {type(e).__name__}: {e} (MILLIPEDE_TRACEBACK=1 shows where)", status=1)


if __name__ == "__main__":
    sys.exit(main())
