"""The ``drake-coop`` command line: ``list`` the scenarios, ``run`` one.

Examples::

    drake-coop list
    drake-coop run hold_posture --out out/hold --duration 1.0
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import traceback

import numpy as np

from drake_coop.errors import DrakeCoopError


def _table(rows):
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list) and v and all(isinstance(x, float) for x in v):
        return "[" + ", ".join(f"{x:.3g}" for x in v) + "]"
    return str(v)


def cmd_list(args) -> int:
    """``drake-coop list``: prints the shipped scenarios (``--check`` also loads and validates
    each); returns the exit code."""
    if args.check:
        from drake_coop.scenario import list_scenarios

        print(_table(list_scenarios()))
        return 0
    # names and descriptions only, without importing Drake (starts in ~0.1 s)
    import yaml

    from drake_coop._yaml_guard import read_yaml_file
    from drake_coop.errors import ConfigError
    from drake_coop.resources import diagrams_dir

    rows = []
    for path in sorted(diagrams_dir().glob("*.yaml")):
        try:
            data = yaml.safe_load(read_yaml_file(path)) or {}
            description = (
                str(data.get("description", "")) if isinstance(data, dict) else "(not a mapping)"
            )
        except ConfigError as err:
            description = f"(invalid: {_one_line(err)})"
        except yaml.YAMLError as err:
            description = f"(not valid YAML: {str(err).splitlines()[0]})"
        rows.append((path.stem, description))
    print(_table(rows))
    return 0


def cmd_show(args) -> int:
    """Prints a world's arms, joints, limits, contacts, object and start-pose grasp residuals, and
    writes a Meshcat snapshot of its start pose (``show.html``)."""
    from drake_coop.show import load_for_show, show

    if args.meshcat_port is not None:
        from drake_coop.viz import check_meshcat_port

        check_meshcat_port(args.meshcat_port)
    scenario = load_for_show(args.file)
    out = _out(args, f"{_safe(scenario.name)}_show")
    rows, html = show(scenario, out, meshcat_port=args.meshcat_port)
    print(f"world of {scenario.name}:")
    print(_table(rows))
    print(f"start pose snapshot: {html}")
    return 0


def _safe(name) -> str:
    from drake_coop.runner.output import safe_name

    return safe_name(name)


def _out(args, default: str) -> pathlib.Path:
    """``--out``, or ``out/<default>`` (``default`` made of sanitized names)."""
    return pathlib.Path(args.out) if args.out else pathlib.Path("out") / default


def cmd_run(args) -> int:
    """``drake-coop run``: runs a scenario and writes metrics.json, signals.npz, plots and
    replay.html; returns the exit code (3 on a safety stop, 4 on divergence)."""
    from drake_coop.errors import Interrupted, SafetyStop, exit_code
    from drake_coop.runner import run
    from drake_coop.runner.report import with_duration
    from drake_coop.runner.simulate import check_duration
    from drake_coop.scenario import load_scenario

    if args.duration is not None:
        check_duration(args.duration)
    # the override is range-checked like the file's own duration, before the world is built
    scenario = with_duration(load_scenario(args.scenario), args.duration)
    out = _out(args, _safe(scenario.name))
    from drake_coop.runner.build import preflight
    from drake_coop.runner.output import check_output

    check_output(out)
    if args.meshcat_port is not None:
        from drake_coop.viz import check_meshcat_port

        check_meshcat_port(args.meshcat_port)
    world = preflight(scenario)
    print(f"running {scenario.name}: {scenario.description}", flush=True)
    for note in world.notes:
        print(f"  world: {note}", flush=True)
    if args.lcm is not None:  # both sides in this process over LCM, in lockstep
        from drake_coop.runner.lcm_session import memq_run

        result = memq_run(scenario, out, url=args.lcm, record=args.record)
        if result.get("status") != "completed":
            return _lcm_exit(result, out, "run")
        _print_result(result, out, meshcat=False)
        return 0
    try:
        result = run(
            scenario,
            out,
            meshcat=not args.no_meshcat,
            meshcat_port=args.meshcat_port,
        )
    except Interrupted as err:
        if err.result:
            _print_result(err.result, out, meshcat=False)
        print(f"drake-coop: {err}", file=sys.stderr)
        if err.result:
            status = err.result.get("status")
            print(f"metrics.json in {out}/ records it (status '{status}')", file=sys.stderr)
        else:
            print(f"nothing was written to {out}/", file=sys.stderr)
        return exit_code(err)
    except SafetyStop as err:
        if err.result:
            _print_result(err.result, out, meshcat=False)
        print(f"drake-coop: {err.status.replace('_', ' ')}: {err}", file=sys.stderr)
        print(f"metrics.json in {out}/ records the stop (status '{err.status}')", file=sys.stderr)
        return exit_code(err)
    _print_result(result, out, meshcat=not args.no_meshcat)
    return 0


def _lcm_exit(result, out, side: str) -> int:
    """Prints a side's result and returns its exit code (0, 3 a stop, 4 diverged)."""
    from drake_coop.errors import EXIT_CODES

    status = result.get("status", "failed")
    print(f"{side}: {status}; metrics.json in {out}/")
    stop = result.get("stop")
    if stop:
        print(f"drake-coop: {status.replace('_', ' ')}: {stop.get('message', '')}", file=sys.stderr)
    if status == "interrupted":
        return 143 if (stop or {}).get("signal") == "SIGTERM" else 130
    return EXIT_CODES.get(status, 1)


def cmd_robot(args) -> int:
    """``drake-coop robot``: the scenario's world as a simulated robot on LCM, in Drake's
    hardware-sim style (status and force/torque published, torque commands read, the
    command watchdog); writes its run folder (default out/<name>_robot)."""
    from drake_coop.runner.lcm_session import robot_session
    from drake_coop.runner.output import check_output
    from drake_coop.runner.simulate import check_duration
    from drake_coop.scenario import load_scenario

    if args.duration is not None:
        check_duration(args.duration)
    scenario = load_scenario(args.scenario)
    out = _out(args, f"{_safe(scenario.name)}_robot")
    check_output(out)
    pace = "real time" if args.realtime_rate == 1.0 else f"{args.realtime_rate:g} x real time"
    print(f"robot {scenario.name} on {args.lcm}: waiting for commands", flush=True)
    result = robot_session(
        scenario,
        args.lcm,
        out,
        duration=args.duration,
        command_expire=args.command_expire,
        on_start=lambda: print(f"robot: first commands came; running at {pace}", flush=True),
        record=args.record,
        realtime_rate=args.realtime_rate,
    )
    return _lcm_exit(result, out, "robot")


#: A controller replayed from its own recording gives the logged commands within this [N·m].
REPLAY_TOL_NM = 1e-12


def cmd_replay(args) -> int:
    """``drake-coop replay``: feeds a recorded session's status messages to the scenario's
    controller offline and compares its torques with the logged commands (exit 0 when they
    agree within :data:`REPLAY_TOL_NM`, else 1), and shows the session in Meshcat (the arms,
    the object where the hands hold it, the force arrows) as out/<name>_replay/replay.html."""
    from drake_coop.runner.lcm_record import replay_controller, view_log
    from drake_coop.scenario import load_scenario

    if args.meshcat_port is not None:
        from drake_coop.viz import check_meshcat_port

        check_meshcat_port(args.meshcat_port)
    scenario = load_scenario(args.scenario)
    out = None
    if not args.no_meshcat:
        from drake_coop.runner.output import check_output

        out = _out(args, f"{_safe(scenario.name)}_replay")
        check_output(out)  # before any work: a folder of the user's files is refused
    result = replay_controller(scenario, args.log)
    worst = result["max_abs_torque_difference_Nm"]
    print(
        f"replayed {result['ticks']} ticks, {result['commands_compared']} commands compared: "
        f"largest torque difference {worst:.3g} N·m"
    )
    if out is not None:
        view = view_log(scenario, args.log, out, meshcat_port=args.meshcat_port)
        print(f"session view ({view['frames']} frames, {view['duration_s']:.2f} s): {view['html']}")
    if worst > REPLAY_TOL_NM:
        print(
            f"drake-coop: the controller does not reproduce the log: {worst:.3g} N·m > "
            f"{REPLAY_TOL_NM:g} N·m",
            file=sys.stderr,
        )
        return 1
    return 0


def cmd_control(args) -> int:
    """``drake-coop control``: the scenario's controller on LCM, one tick per status;
    writes metrics.json (default out/<name>_control)."""
    from drake_coop.runner.lcm_session import control_session
    from drake_coop.runner.output import check_output
    from drake_coop.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    arm = f"_{_safe(args.arm)}" if args.arm else ""
    out = _out(args, f"{_safe(scenario.name)}{arm}_control")
    check_output(out)
    who = f" (arm {args.arm})" if args.arm else ""
    print(f"control {scenario.name}{who} on {args.lcm}: waiting for status", flush=True)
    result = control_session(
        scenario,
        args.lcm,
        out,
        duration=args.duration,
        status_timeout=args.status_timeout,
        arm=args.arm,
    )
    return _lcm_exit(result, out, "control")


def cmd_live(args) -> int:
    """Runs a scenario live in Meshcat (:mod:`drake_coop.runner.live`) until Stop, Ctrl-C or
    ``--duration``, then keeps the session in ``--out`` (default out/<name>_live) as a run's."""
    from drake_coop.errors import exit_code
    from drake_coop.runner.build import preflight
    from drake_coop.runner.live import BUTTONS, LiveSession, check_realtime_rate
    from drake_coop.runner.output import check_output
    from drake_coop.runner.simulate import check_duration
    from drake_coop.scenario import load_scenario
    from drake_coop.viz import check_meshcat_port, start_meshcat

    check_realtime_rate(args.realtime_rate)
    if args.duration is not None:
        check_duration(args.duration)
    if args.meshcat_port is not None:
        check_meshcat_port(args.meshcat_port)
    scenario = load_scenario(args.scenario)
    out = _out(args, f"{_safe(scenario.name)}_live")
    check_output(out)
    world = preflight(scenario)
    mc = start_meshcat(args.meshcat_port)
    print(f"live {scenario.name}: {scenario.description}", flush=True)
    for note in world.notes:
        print(f"  world: {note}", flush=True)
    session = LiveSession(scenario, mc, realtime_rate=args.realtime_rate, progress=True)
    keys = ", ".join(f"{label} [{key}]" for label, key in BUTTONS.values())
    print(f"open {mc.web_url()} (controls: {keys}); Ctrl-C also ends the session", flush=True)
    try:
        session.run(args.duration)
    finally:
        result = session.close(out)  # the session is kept, whatever ended it
    print(_table([(k, _fmt(result[k])) for k in _LIVE_SHOWN if k in result]))
    print(f"session kept in {out}/ (replay.html, signals.npz, metrics.json)")
    if session.frozen is not None:
        print(f"drake-coop: the session ended stopped: {session.frozen}", file=sys.stderr)
        return exit_code(session.frozen)
    return 0


_LIVE_SHOWN = (
    "status",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
    "object_position_error_final_m",
    "interaction_force_final_N",
)


_NOT_SHOWN = (
    "files",
    "scenario",
    "contact_forces_final_N",
    "fast_path",
    "guard",
    "faults_detected",
    "stop",
    "metrics_notes",
    "effort_limits_Nm",
    "torque_max_abs_Nm",
    "torque_saturation_fraction",
    "criteria",
)


def _print_result(result, out, *, meshcat: bool) -> None:
    fp = result.get("fast_path") or {}
    if fp.get("compiled_kernels"):
        print(
            f"compiled {fp['compiled_kernels']} fast-path kernels in "
            f"{fp['compile_or_load_s']:.1f} s "
            f"(first run after install; cached in {fp['cache_path']})",
            flush=True,
        )
    keys = [k for k in result if k not in _NOT_SHOWN]
    print(_table([(k, _fmt(result[k])) for k in keys]))
    for f in result.get("faults_detected") or []:
        print(f"  fault detected: {f['kind']} on {f['signal']} at t = {f['time_s']:.3f} s")
    for key, row in (result.get("criteria") or {}).items():
        bound = " and ".join(
            f"{op} {row[k]:g}"
            for k, op in (("at_least", ">="), ("at_most", "<="))
            if row[k] is not None
        )
        verdict = "met" if row["passed"] else f"NOT MET ({row['reason']})"
        print(f"  criterion {key} {bound}: {verdict}")
    print(
        f"outputs in {out}/: "
        + ", ".join(pathlib.Path(f).name for f in result.get("files", []))
        + ", metrics.json, signals.npz"
    )
    if meshcat:
        print(f"replay: open {(out / 'replay.html').resolve()} in a browser")


def cmd_analyze(args) -> int:
    """``drake-coop analyze``: linearizes the scenario's closed loop at its equilibrium and prints
    the damping report (every mode's ω, ζ and dominant states); returns the exit code."""
    import json

    from drake_coop.analysis.analyze import analyze
    from drake_coop.scenario import load_scenario

    if args.settle is not None:
        from drake_coop.errors import check_finite

        check_finite("--settle", args.settle, unit="s")
    scenario = load_scenario(args.scenario)
    out = _out(args, f"{_safe(scenario.name)}_analysis")
    from drake_coop.analysis.analyze import is_discrete_world

    how = (
        "settle, linearize the sampled loop's period map (finite differences)"
        if is_discrete_world(scenario)
        else "settle, refine the equilibrium, linearize (autodiff + finite differences)"
    )
    print(f"analyzing {scenario.name}: {how}", flush=True)
    result = analyze(scenario, settle_time=args.settle, out_dir=out)
    rows = [
        ("verdict", result["verdict"]),
        ("method", result["method"]),
        ("autodiff_vs_fd_max_rel_diff", _fmt(result["autodiff_vs_fd_max_rel_diff"])),
        ("equilibrium_residual", _fmt(result["equilibrium_residual"])),
        ("max_real_part", _fmt(result["max_real_part"])),
        ("states", str(result["num_states"])),
        ("structural zeros", str(len(result["structural_zeros"]))),
        ("min damping ratio", _fmt(result.get("min_damping_ratio"))),
    ]
    for warning in result.get("warnings", []):
        rows.append(("WARNING", warning))
    if "structural_zeros_expected" in result:
        e = result["structural_zeros_expected"]
        detail = (
            f" = dim null(Ĵ) {e['null_space_dimension']} − stiffened {e['stiffened_directions']}"
            if "null_space_dimension" in e
            else ""
        )
        rows.append(("expected structural zeros", f"{e['count']}{detail}: {e['reason']}"))
    for name, cond in result.get("szewczyk_conditions", {}).items():
        rows.append((name, f"{'ok' if cond['ok'] else 'VIOLATED'} (margin {cond['margin']:.3g})"))
    if "sampled" in result:
        smp = result["sampled"]
        rows.append(
            (
                "sampled loop",
                smp["verdict"] + f" (spectral radius {smp['spectral_radius']:.6f}; plant: "
                f"{smp['plant_integration']}"
                + (
                    ""
                    if smp["refinement_converged"]
                    else f"; NOT converged: twice finer gives {smp['spectral_radius_finer']:.6f}"
                )
                + ")",
            )
        )
        if not smp["settled"]:
            rows.append(
                (
                    "sampled loop linearized at",
                    f"t = {smp['linearized_at_s']:.3f} s, not a periodic steady "
                    f"state (residual {smp['periodic_residual']:.3g}): settling diverged at "
                    f"t = {smp['settle_diverged_at_s']:.3f} s ({smp['settle_divergence']})",
                )
            )
        rows.append(("with the scenario's integrator", _integrator_check(smp)))
    print(_table(rows))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=2, default=float))
    print(f"pole plot and analysis.json in {out}/")
    return 0


def _integrator_check(smp) -> str:
    """One line comparing the sampled loop's period map with the scenario's own integration."""
    if smp["scenario_integrator_failed"]:
        return f"FAILS over one period ({smp['scenario_integrator_failed']})"
    rho = f"spectral radius {smp['scenario_integrator']['spectral_radius']:.6f}: "
    if smp["integrator_converged"]:
        return rho + "agrees (converged)"
    if smp["integrator_verdicts_agree"]:
        return (
            rho
            + "same verdict, but the spectral radius or abscissa differs (the scenario's step is "
            "coarse)"
        )
    if smp["stable_excluding_neutral"]:
        return (
            rho + "UNSTABLE only with the scenario's step: that growth is numerical, not the "
            "controller's"
        )
    return rho + "STABLE only with the scenario's step: it hides the loop's instability"


def cmd_osim(args) -> int:
    """``drake-coop osim``: Jain's closed-chain operational-space inertia and compliance of the
    scenario's plant; returns the exit code."""
    import json

    from drake_coop.analysis.osim import osim_for_scenario
    from drake_coop.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    r = osim_for_scenario(scenario)
    d = r.as_dict()
    rows = [
        ("end-effector rows", str(r.n_e)),
        ("rank Γ_e (tree)", str(np.linalg.matrix_rank(r.Gamma_e))),
        ("rank Γ (closed chain)", str(d["rank_Gamma"])),
        ("Lemma 6 vs Lemma 2", f"max rel diff {r.lemma6_vs_lemma2_rel_diff:.3g}"),
        (
            "Lemma 3 Γ_e ⪰ Γ ⪰ 0",
            f"{r.lemma3_holds} (min eig {r.min_eig_gamma_e_minus_gamma:.3g}, "
            f"{r.min_eig_gamma:.3g})",
        ),
        ("Lemma 4 rank [J_e; G_c]", f"{r.rank} of {r.rank_needed}"),
        ("squeeze forces", f"{d['squeeze_dimension']} directions"),
        ("OSIM Γ⁻¹", "exists" if r.osim_exists else f"does not exist: {r.osim_reason}"),
    ]
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop.plant.shorthands import add_world

    if add_world(DiagramBuilder(), scenario).frictional_contacts:
        from drake_coop.analysis.osim import pairwise_squeeze_residual

        res = pairwise_squeeze_residual(scenario, r)
        rows.append(
            (
                "finger squeeze directions",
                "the pairwise squeezes along u_12, u_23, u_13 (Abdallah Sec. V) lie in them: "
                f"residual {res:.2g}",
            )
        )
    print(f"operational-space compliance of {scenario.name} at its initial configuration (Jain)")
    print(_table(rows))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(d, indent=2))
    return 0


def cmd_sweep(args) -> int:
    """``drake-coop sweep``: runs a sweep or Monte Carlo spec on Dask workers (journalled,
    resumable); returns the exit code."""
    from drake_coop.errors import Interrupted, exit_code
    from drake_coop.sweep import load_sweep, run_sweep
    from drake_coop.sweep.engine import check_workers
    from drake_coop.sweep.report import write_report

    # a bad spec (or too many points) is refused here, before any worker starts
    spec = load_sweep(args.spec, max_points=args.max_points)
    out = _out(args, f"sweeps/{_safe(pathlib.Path(spec.path).stem)}")
    if not args.scheduler:
        check_workers(args.workers, spec.num_points)
    where = (
        f"the cluster at {args.scheduler}"
        if args.scheduler
        else (f"a local cluster of {args.workers or 'all'} worker processes")
    )
    print(f"sweep {spec.path}: {spec.num_points} points of {spec.scenario.name} on {where}")
    try:
        df = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler)
    except Interrupted as err:
        from drake_coop.sweep.engine import read_journal

        n = len(read_journal(out))
        print(
            f"drake-coop: sweep {err}: {n} of {spec.num_points} points are in "
            f"{out / 'rows.jsonl'} (results.parquet has them); rerun the same command to resume",
            file=sys.stderr,
        )
        return exit_code(err)
    files = write_report(spec, df, out)
    counts = df["status"].value_counts().to_dict()
    print(
        "points: "
        + ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        + f"; results {out / 'results.parquet'}, "
        + ", ".join(str(f.name) for f in files)
    )
    return 0


def cmd_compare(args) -> int:
    """``drake-coop compare``: runs scenarios side by side (optionally their linear analysis and
    robustness) and writes ``comparison.md``; returns the exit code."""
    from drake_coop.compare import compare

    if args.duration is not None:
        from drake_coop.runner.simulate import check_duration

        check_duration(args.duration)
    out = pathlib.Path(args.out) if args.out else pathlib.Path("out") / "compare"
    print(f"comparing {', '.join(args.scenarios)} into {out}/", flush=True)
    result = compare(
        args.scenarios,
        out,
        duration=args.duration,
        analyze=args.analyze,
        robustness=args.robustness,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    print((out / "comparison.md").read_text())
    print("outputs: " + ", ".join(pathlib.Path(f).name for f in result["files"]))
    return 0


def cmd_map(args) -> int:
    """``drake-coop map``: runs one of the shipped stability-map sweeps (``diagrams/sweeps/``);
    returns the exit code."""
    from drake_coop.sweep import load_sweep, regrid, run_sweep
    from drake_coop.sweep.report import map_result, write_report

    spec = load_sweep(args.name)
    if args.grid:
        spec = regrid(spec, args.grid)
    out = _out(args, f"maps/{_safe(args.name)}")
    print(
        f"stability map {args.name} (sweep diagrams/sweeps/{args.name}.yaml): "
        f"{spec.num_points} points",
        flush=True,
    )
    df = run_sweep(spec, out, workers=args.processes)
    write_report(spec, df, out)
    result = map_result(spec, df)
    result.to_csv(out / f"{args.name}.csv")
    n, k = result.stable.size, int(result.stable.sum())
    print(f"{k} of {n} points stable; figure {out / 'map.png'}, table {out / (args.name + '.csv')}")
    return 0


def cmd_tune(args) -> int:
    """``drake-coop tune``: searches the given gains for the best damped linearized loop that still
    meets the scenario's criteria and writes tuned.yaml and its report; returns the exit code."""
    from drake_coop.scenario import load_scenario
    from drake_coop.tune import parse_parameters, tune

    scenario = load_scenario(args.scenario)
    params = parse_parameters(args.params, scenario)
    out = _out(args, f"tune/{_safe(scenario.name)}")
    from drake_coop.runner.output import check_output

    check_output(out)
    tune(
        scenario,
        params,
        out,
        objective=args.objective,
        budget=args.budget,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    print((out / "report.md").read_text())
    print(f"tuned scenario {out / 'tuned.yaml'}; search, poles and runs in {out}/")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """``drake-coop``'s argument parser (its sub-commands and their options; the docs'
    command-line reference is generated from it, :func:`drake_coop.reference.cli_rst`)."""
    parser = argparse.ArgumentParser(
        prog="drake-coop",
        description="Cooperative manipulation control on Drake.",
        epilog="Exit codes: 0 completed, 1 internal error, 2 bad input, 3 safety stop (run "
        "guard or sensor fault), 4 diverged. See docs/guide/failure_behaviour.md.",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show the Python traceback of an error"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="list the scenarios in diagrams/")
    p.add_argument("--check", action="store_true", help="also load and validate every scenario")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser(
        "show", help="a world or scenario's arms, joints, contacts and start pose (show.html)"
    )
    p.add_argument("file", help="a world file (with directives), a scenario file or name")
    p.add_argument("--out", help="output folder (default out/<name>_show)")
    p.add_argument("--meshcat-port", type=int, default=None, help="Meshcat's HTTP port")
    p.set_defaults(func=cmd_show)
    p = sub.add_parser("run", help="run a scenario")
    p.add_argument("scenario", help="scenario name (diagrams/<name>.yaml) or path")
    p.add_argument("--out", help="output folder (default out/<scenario>)")
    p.add_argument("--duration", type=float, help="override the simulated time [s]")
    p.add_argument("--no-meshcat", action="store_true", help="skip the Meshcat replay")
    p.add_argument(
        "--meshcat-port",
        type=int,
        help="Meshcat's HTTP port (default: the first free one from 7000; 0: any free port)",
    )
    p.add_argument(
        "--lcm",
        help="run the robot and the controller as two sides over this LCM URL in this process, "
        "in lockstep (memq://: no network)",
    )
    p.add_argument("--record", help="with --lcm: write every LCM message into this LCM log")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("robot", help="the scenario's world as a simulated robot on LCM")
    p.add_argument("scenario", help="scenario name (diagrams/<name>.yaml) or path")
    p.add_argument("--lcm", default="udpm://239.255.76.67:7667?ttl=0", help="the LCM URL")
    p.add_argument("--out", help="output folder (default out/<scenario>_robot)")
    p.add_argument("--duration", type=float, help="override the simulated time [s]")
    p.add_argument(
        "--command-expire",
        type=float,
        default=0.05,
        help="the watchdog: brake when the newest command is older than this [s]",
    )
    p.add_argument("--record", help="write every LCM message of the session into this LCM log")
    p.add_argument(
        "--realtime-rate",
        type=float,
        default=1.0,
        help="pace the simulated robot at this many simulated seconds per wall second (default "
        "1: real time; less where the machine cannot run every process at the control rate)",
    )
    p.set_defaults(func=cmd_robot)
    p = sub.add_parser(
        "replay",
        help="replay an LCM log's status into the controller (its commands again?) and show "
        "the session in Meshcat",
    )
    p.add_argument("log", help="an LCM log written by --record")
    p.add_argument("scenario", help="the scenario the log was recorded with")
    p.add_argument("--out", help="where replay.html goes (default out/<scenario>_replay)")
    p.add_argument("--no-meshcat", action="store_true", help="skip the Meshcat view")
    p.add_argument(
        "--meshcat-port",
        type=int,
        help="Meshcat's HTTP port (default: the first free one from 7000; 0: any free port)",
    )
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("control", help="the scenario's controller on LCM, one tick per status")
    p.add_argument("scenario", help="scenario name (diagrams/<name>.yaml) or path")
    p.add_argument("--lcm", default="udpm://239.255.76.67:7667?ttl=0", help="the LCM URL")
    p.add_argument(
        "--out", help="output folder (default out/<scenario>_control, out/<scenario>_<arm>_control)"
    )
    p.add_argument("--duration", type=float, help="end after this much status time [s]")
    p.add_argument(
        "--arm",
        help="run only this arm's controller of a distributed controller: it reads only that "
        "arm's status and force channels and publishes only its command",
    )
    p.add_argument(
        "--status-timeout",
        type=float,
        default=0.1,
        help="stop when no status came for this long [s of wall time]",
    )
    p.set_defaults(func=cmd_control)
    p = sub.add_parser(
        "live", help="run a scenario live in Meshcat: move its target, squeeze, joints; push it"
    )
    p.add_argument("scenario", help="scenario name (diagrams/<name>.yaml) or path")
    p.add_argument("--out", help="where the session is kept (default out/<scenario>_live)")
    p.add_argument(
        "--meshcat-port",
        type=int,
        help="Meshcat's HTTP port (default: the first free one from 7000; 0: any free port)",
    )
    p.add_argument(
        "--duration", type=float, help="end after this simulated time [s] (default: at Stop)"
    )
    p.add_argument(
        "--realtime-rate",
        type=float,
        default=1.0,
        help="the simulator's target real-time rate (default 1; 0: as fast as it goes)",
    )
    p.set_defaults(func=cmd_live)
    p = sub.add_parser(
        "analyze", help="linearize a scenario's closed loop at its equilibrium and report stability"
    )
    p.add_argument("scenario", help="scenario name or path")
    p.add_argument("--json", help="also write the result to this JSON file")
    p.add_argument(
        "--out", help="folder for poles.png and analysis.json (default out/<scenario>_analysis)"
    )
    p.add_argument(
        "--settle", type=float, help="settling time before the equilibrium refinement [s]"
    )
    p.set_defaults(func=cmd_analyze)
    p = sub.add_parser(
        "osim",
        help="Jain's closed-chain OSCM/OSIM of the live plant at the scenario's configuration",
    )
    p.add_argument("scenario", help="scenario name or path")
    p.add_argument("--json", help="also write the result to this JSON file")
    p.set_defaults(func=cmd_osim)
    p = sub.add_parser(
        "sweep", help="parameter grid or Monte Carlo over a scenario, on Dask (results.parquet)"
    )
    p.add_argument("spec", help="sweep spec (a YAML path, or a name in diagrams/sweeps/)")
    p.add_argument("--out", help="results folder (default out/sweeps/<spec>); rerun to resume")
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--workers", type=int, help="local worker processes (default: the core count)"
    )
    group.add_argument(
        "--scheduler", help="address of an existing Dask scheduler, e.g. tcp://10.0.0.5:8786"
    )
    p.add_argument(
        "--max-points",
        type=int,
        default=10_000,
        help="refuse a spec with more points than this (default 10000)",
    )
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser("map", help="a shipped stability map (a sweep of diagrams/sweeps/)")
    p.add_argument("name", help="transport_force_loop, contact_mass_damping or object_impedance")
    p.add_argument("--grid", type=int, help="values per axis (default: the spec's)")
    p.add_argument("--out", help="output folder (default out/maps/<name>)")
    p.add_argument("--processes", type=int, help="worker processes (default: all cores)")
    p.set_defaults(func=cmd_map)
    p = sub.add_parser(
        "compare", help="run scenarios and write a side-by-side table (comparison.md) and plots"
    )
    p.add_argument("scenarios", nargs="+", help="two or more scenario names or paths")
    p.add_argument("--out", help="output folder (default out/compare)")
    p.add_argument("--duration", type=float, help="override every scenario's simulated time [s]")
    p.add_argument(
        "--analyze", action="store_true", help="add the stability margin (drake-coop analyze)"
    )
    p.add_argument(
        "--robustness",
        action="store_true",
        help="rerun each under mass +-20 %%, a 2 N bias, 1 N noise and 5 ms sampling",
    )
    p.add_argument(
        "--workers", type=int, help="robustness runs: local worker processes (default: all cores)"
    )
    p.add_argument(
        "--scheduler", help="robustness runs: an existing Dask scheduler (tcp://host:port)"
    )
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser(
        "tune",
        help="search gains for the best damped (or fastest) linearized loop that still meets "
        "the scenario's criteria",
    )
    p.add_argument("scenario", help="scenario name or path")
    p.add_argument(
        "--params",
        nargs="+",
        required=True,
        metavar="KEY=LOW:HIGH",
        help="dotted scenario keys and their search boxes (log-scaled when HIGH >= 10 LOW > 0)",
    )
    p.add_argument(
        "--objective",
        choices=("damping", "margin"),
        default="damping",
        help="maximize the least damping ratio (default) or the stability margin -max Re(lambda)",
    )
    p.add_argument(
        "--budget", type=int, default=32, help="linearized evaluations in all (default 32)"
    )
    p.add_argument("--seed", type=int, default=0, help="the search's random seed (default 0)")
    p.add_argument("--out", help="output folder (default out/tune/<scenario>)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    group.add_argument("--scheduler", help="an existing Dask scheduler (tcp://host:port)")
    p.set_defaults(func=cmd_tune)
    return parser


def main(argv=None) -> int:
    """Runs ``drake-coop`` with ``argv`` (default: the command line); returns the exit code
    (0 completed, 1 internal error, 2 bad input, 3 safety stop, 4 diverged, 130/143 a
    signal). Every error is one line on stderr (``--debug`` adds the traceback)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    from drake_coop._interrupt import interruptible
    from drake_coop.errors import exit_code

    try:
        with interruptible():
            return args.func(args)
    except KeyboardInterrupt as err:  # Interrupted (SIGINT, SIGTERM) included
        print(f"drake-coop: {_one_line(err) if str(err) else 'interrupted'}", file=sys.stderr)
        return exit_code(err)
    except DrakeCoopError as err:
        if args.debug:
            traceback.print_exc()
        kind = "error" if exit_code(err) == 2 else "run failed"
        print(f"drake-coop: {kind}: {_one_line(err)}", file=sys.stderr)
        return exit_code(err)
    except Exception as err:  # noqa: BLE001 - every error is one line (--debug shows the trace)
        cause = err.__cause__ or err.__context__
        if isinstance(cause, KeyboardInterrupt):  # raised inside a compiled kernel or C++ call
            print(
                f"drake-coop: {_one_line(cause) if str(cause) else 'interrupted'}", file=sys.stderr
            )
            return exit_code(cause)
        if args.debug:
            traceback.print_exc()
        print(
            f"drake-coop: internal error: {type(err).__name__}: {_one_line(err)} "
            "(run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1


def _one_line(err) -> str:
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__


if __name__ == "__main__":
    sys.exit(main())
