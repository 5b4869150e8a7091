"""Simulates a built scenario and reads its logged signals."""

from __future__ import annotations

import sys
import time

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator, SimulatorStatus
from pydrake.systems.framework import EventStatus

from drake_coop._interrupt import deferred, pending
from drake_coop.errors import (
    DivergenceError,
    DrakeCoopError,
    GeometryError,
    Interrupted,
    NonFiniteError,
    SafetyStop,
    SimulationError,
    TimedOut,
    check_finite,
)
from drake_coop.math.grasp import interaction_force
from drake_coop.runner.build import Built
from drake_coop.scenario import FIXED_STEP_INTEGRATORS

__all__ = [
    "as_divergence",
    "check_duration",
    "configure_integrator",
    "make_simulator",
    "safety_status",
    "signals",
    "simulate",
]


def configure_integrator(simulator, simulation, refine: int = 1) -> None:
    """Gives a Simulator the scenario's integrator settings
    (:class:`~drake_coop.scenario.SimulationConfig`),
    with the step (and for error-controlled schemes the accuracy, squared) refined ``refine``
    times."""
    ResetIntegratorFromFlags(simulator, simulation.integrator, simulation.max_step / refine)
    if simulation.integrator not in FIXED_STEP_INTEGRATORS:
        simulator.get_mutable_integrator().set_target_accuracy(simulation.accuracy / refine**2)


def make_simulator(built: Built) -> Simulator:
    """A Simulator with the scenario's integrator settings."""
    simulator = Simulator(built.diagram)
    configure_integrator(simulator, built.scenario.simulation)
    simulator.Initialize()
    return simulator


_AT_BOUNDARY = SimulatorStatus.ReturnReason.kReachedBoundaryTime

#: Fragments of Drake's (and our) messages that mean the state or a signal became non-finite.
_NON_FINITE = ("isfinite", "allfinite", "nan", "not finite", "non-finite", "infinite", "inf ")


def check_duration(duration) -> float:
    """A simulated duration [s]: finite and > 0 (else ConfigError naming ``duration``)."""
    from drake_coop.errors import ConfigError

    try:
        d = float(duration)
    except (TypeError, ValueError):
        raise ConfigError(f"duration: expected a number of seconds, got {duration!r}") from None
    check_finite("duration", d, strict=True, unit="s")
    return d


def safety_status(safety, root_context) -> EventStatus:
    """The safety layer after a step (for a simulator monitor): the run guard and the
    consistency monitor (at the check times of ``safety.check_period_s``: each control tick of
    a sampled controller, else every step), and the stops the sensor validator recorded during
    the step; ReachedTermination at the first stop, else Succeeded. Nothing to do when one
    system runs them at each tick (``safety.tick``: it stops the run itself)."""
    if safety.tick is not None:
        return EventStatus.Succeeded()
    if not safety.due(root_context.get_time()):
        v = safety.validator
        if v is not None and v.stop is not None:
            return EventStatus.ReachedTermination(v, str(v.stop))
        return EventStatus.Succeeded()
    if safety.guard is not None:
        status = safety.guard.check(root_context)
        if safety.guard.violation is not None:
            return status
    if safety.monitor is not None:
        safety.monitor.check(root_context)
    for s in (safety.validator, safety.monitor):
        if s is not None and s.stop is not None:
            return EventStatus.ReachedTermination(s, str(s.stop))
    return EventStatus.Succeeded()


#: Simulated time between the checks of a run whose safety layer runs inside its tick [s]: the
#: interrupt, the wall-time bound and the progress line (:func:`_advance_in_chunks`).
CHUNK_S = 0.05


def _chunk_grid(built: Built, context) -> float | None:
    """The tick period [s] on whose grid a run advances in chunks, or None for a per-step
    simulator monitor.

    A run whose safety layer runs inside its tick (``safety.tick``: the tick stops the run
    itself) needs no Python call on each step: it advances :data:`CHUNK_S` at a time and checks
    the interrupt and the wall-time bound between chunks. The chunk ends are tick times
    (k·period, the times Drake's periodic events fall on, bit for bit) and the stepping is
    fixed-step, so the steps are the ones a single ``AdvanceTo`` takes. An error-controlled
    integrator (whose steps a chunk end would cut, unless the diagram has no continuous state)
    and the separate safety systems (checked after every step) keep the monitor."""
    safety, sim = built.safety, built.scenario.simulation
    period = safety.check_period_s
    if safety.tick is None or period <= 0.0:
        return None
    if sim.integrator not in FIXED_STEP_INTEGRATORS and context.num_continuous_states() > 0:
        return None
    return period


def _advance_in_chunks(simulator, duration: float, grid: float, check) -> bool:
    """Advances to ``duration`` in chunks ending on the tick grid, calling ``check(context)``
    (the run's monitor: interrupt, wall-time bound, progress) between chunks; True when the
    run reached ``duration``, False when the tick or a check stopped it."""
    n = max(1, int(round(CHUNK_S / grid)))
    k = 0
    while True:
        k += n
        target = min(float(k) * grid, duration)  # Drake's periodic event time k·period
        if simulator.AdvanceTo(target).reason() != _AT_BOUNDARY:
            return False
        if target >= duration:
            return True
        if check(simulator.get_context()).severity() != EventStatus.Severity.kSucceeded:
            return False


def simulate(built: Built, *, duration: float | None = None, progress: bool = True) -> dict:
    """Simulates and returns the logged signals (see :func:`signals`), with wall time and RTF.

    Raises:
        SafetyStop: the run guard, the sensor validator or the consistency monitor stopped the
            run (a SensorFault for the sensors; DivergenceError for a non-finite state, also
            when Drake's own finiteness checks fail mid-step; TimedOut when the wall time
            exceeds ``simulation.wall_time_grace_s + max_wall_time_ratio * t``). ``err.signals``
            holds the signals logged up to the stop.
        Interrupted: SIGINT/SIGTERM (under :func:`drake_coop._interrupt.interruptible`) or a
            KeyboardInterrupt, with ``signals`` and ``time_s`` set.
        SimulationError: any other failure of the simulation (an internal error).
        ConfigError: a bad ``duration``.
    """
    duration = check_duration(built.scenario.simulation.duration if duration is None else duration)
    simulator = make_simulator(built)
    last = [time.perf_counter()]
    start = last[0]

    safety = built.safety
    sim = built.scenario.simulation
    timed_out: list[TimedOut] = []

    def monitor(root_context):
        if pending() is not None:  # SIGINT/SIGTERM (drake_coop._interrupt): end the run here
            return EventStatus.ReachedTermination(None, "interrupted")
        status = safety_status(safety, root_context)
        if status.severity() != EventStatus.Severity.kSucceeded:
            return status
        now = time.perf_counter()
        t = root_context.get_time()
        bound = sim.wall_time_grace_s + sim.max_wall_time_ratio * t
        if now - start > bound:
            timed_out.append(
                TimedOut(
                    f"wall time {now - start:.1f} s exceeds its bound {bound:.1f} s "
                    f"(simulation.wall_time_grace_s + max_wall_time_ratio x t) at t = {t:.4f} s",
                    quantity="wall_time_s",
                    value=now - start,
                    bound=bound,
                    time_s=t,
                )
            )
            return EventStatus.ReachedTermination(None, str(timed_out[0]))
        if progress and now - last[0] > 2.0:
            t = root_context.get_time()
            print(
                f"  t = {t:6.2f} / {duration:.2f} s ({100 * t / duration:5.1f} %), "
                f"real-time factor {t / (now - start):.2f}",
                file=sys.stderr,
                flush=True,
            )
            last[0] = now
        return EventStatus.Succeeded()

    grid = _chunk_grid(built, simulator.get_context())
    if grid is None:
        simulator.set_monitor(monitor)
    name = built.scenario.name or "scenario"
    failure: SafetyStop | SimulationError | Interrupted | None = None
    interrupted = None
    try:
        with deferred():
            if grid is None:
                at_end = simulator.AdvanceTo(duration).reason() == _AT_BOUNDARY
            else:
                at_end = _advance_in_chunks(simulator, duration, grid, monitor)
            if safety.tick is not None and at_end and pending() is None:
                # the checks at the end time (the separate systems check the last step)
                safety.tick.finish_safety(simulator.get_context())
        interrupted = pending()
    except SafetyStop as err:
        failure = err
    except KeyboardInterrupt as err:  # a plain Ctrl-C outside drake-coop's CLI
        interrupted = err if isinstance(err, Interrupted) else Interrupted("interrupted")
    except SystemError as err:
        # a KeyboardInterrupt raised inside a compiled kernel arrives as a SystemError
        cause = err.__cause__ or err.__context__
        if not isinstance(cause, KeyboardInterrupt):
            raise
        interrupted = cause if isinstance(cause, Interrupted) else Interrupted("interrupted")
    except (DrakeCoopError, SystemExit, RuntimeError, ValueError, ArithmeticError) as err:
        t = simulator.get_context().get_time()
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        if isinstance(err, NonFiniteError) or any(k in msg.lower() for k in _NON_FINITE):
            failure = DivergenceError(
                f"simulation of '{name}' diverged at t = {t:.4f} s: {msg}",
                quantity="non_finite",
                time_s=t,
                where=type(err).__name__,
            )
        else:
            failure = SimulationError(f"simulation of '{name}' failed at t = {t:.4f} s: {msg}")
    if interrupted is not None and failure is None:
        t = simulator.get_context().get_time()
        failure = interrupted
        failure.time_s = t
        failure.args = (f"simulation of '{name}' {interrupted} at t = {t:.4f} s",)
    if failure is None and timed_out:
        failure = timed_out[0]
        failure.args = (f"simulation of '{name}' stopped: {failure}",)
    if failure is None:
        stop = built.safety.stop()
        if stop is not None:
            failure = stop
            stop.args = (f"simulation of '{name}' stopped: {stop}",)
    if isinstance(failure, SimulationError) and not isinstance(failure, DivergenceError):
        failure = as_divergence(built, simulator.get_context(), failure, name)
    wall = time.perf_counter() - start
    t_end = simulator.get_context().get_time()
    try:
        out = signals(built, simulator.get_context())
    except Exception:  # noqa: BLE001 - a failed run may leave unreadable logs; report the failure
        out = None
    if out is not None:
        out["wall_time_s"] = wall
        out["real_time_factor"] = t_end / wall if wall > 0 else float("inf")
        out["sim_time_s"] = t_end
    if failure is not None:
        failure.signals = out
        raise failure
    if out is None:
        raise SimulationError(f"simulation of '{name}': the logged signals could not be read")
    return out


def as_divergence(built: Built, root_context, failure, name: str):
    """``failure`` as a DivergenceError when the plant state, or the true (un-faulted) grasp
    forces, are not finite: a diverging plant also makes the sensors read NaN, and whichever
    monitor noticed it first, the run diverged. Else ``failure`` itself."""
    plant = built.handles.plant
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root_context))
    what = None
    if not np.all(np.isfinite(x)):
        what = ("plant_state", f"entry {int(np.nonzero(~np.isfinite(x))[0][0])}")
    else:
        try:
            sensor = built.sensor
            f = sensor.get_output_port_grasp_forces().Eval(
                sensor.GetMyContextFromRoot(root_context)
            )
            if not np.all(np.isfinite(f)):
                what = ("grasp_forces", f"entry {int(np.nonzero(~np.isfinite(f))[0][0])}")
        except Exception:  # noqa: BLE001 - a sensor that cannot evaluate: keep the failure
            what = None
    if what is None:
        return failure
    t = root_context.get_time()
    return DivergenceError(
        f"simulation of '{name}' diverged at t = {t:.4f} s: the true {what[0].replace('_', ' ')} "
        f"is not finite ({what[1]}; first noticed as: {str(failure).splitlines()[0]})",
        quantity=what[0],
        time_s=t,
        where=what[1],
    )


def signals(built: Built, root_context) -> dict:
    """Logged signals as arrays: t, q/v of the arms, object pose, contact points and forces."""
    h = built.handles
    plant = h.plant
    state = built.loggers["state"].FindLog(root_context)
    forces = built.loggers["grasp_forces"].FindLog(root_context)
    t = state.sample_times()
    x = state.data().T
    f_all = forces.data().T
    n = min(len(t), len(f_all))
    t, x, f_all = t[:n], x[:n], f_all[:n]
    # a diverged run: keep the samples before the first non-finite state or force
    finite = np.all(np.isfinite(x), axis=1) & np.all(np.isfinite(f_all), axis=1)
    if not finite.all():
        keep = int(np.argmin(finite))
        t, x, f_all = t[:keep], x[:keep], f_all[:keep]
    nq = plant.num_positions()
    ctx = plant.CreateDefaultContext()
    p_obj, rpy_obj, R_obj, p_contacts = [], [], [], []
    for xi in x:
        plant.SetPositions(ctx, xi[:nq])
        X = plant.EvalBodyPoseInWorld(ctx, h.object_body)
        p_obj.append(X.translation())
        R_obj.append(X.rotation().matrix())
        rpy_obj.append(RollPitchYaw(X.rotation()).vector())
        p_contacts.append([c.object_frame.CalcPoseInWorld(ctx).translation() for c in h.contacts])
    f = f_all
    dims = [c.dim for c in h.contacts]
    offsets = np.cumsum([0] + dims)
    f_lin = np.stack([f[:, offsets[i] : offsets[i] + 3] for i in range(len(dims))], axis=1)
    p_contacts = np.array(p_contacts)
    out = {
        "t": t,
        "q_arms": x[:, h.arm_position_indices],
        "v_arms": x[:, nq + h.arm_velocity_indices],
        "object_position": np.array(p_obj),
        "object_rpy": np.array(rpy_obj),
        "object_rotation": np.array(R_obj),
        "contact_points": p_contacts,
        "contact_forces": f_lin,
        "grasp_forces": f,
    }
    if "contact_state" in built.loggers:
        cs = built.loggers["contact_state"].FindLog(root_context).data().T[: len(t)]
        out["contact_state"] = cs.reshape(len(cs), len(h.contacts), -1)
        sp = built.loggers["sensed_contact_points"].FindLog(root_context).data().T[: len(t)]
        out["sensed_contact_points"] = sp.reshape(len(sp), len(h.contacts), 3)
    if "wall_force" in built.loggers:
        out["wall_force"] = built.loggers["wall_force"].FindLog(root_context).data().T[: len(t)]
    if "actuation" in built.loggers:
        # the applied torques, arm joints' order (build checks the actuation order)
        out["actuation"] = built.loggers["actuation"].FindLog(root_context).data().T[: len(t)]
    if built.loggers.get("saturation"):
        logs = [lg.FindLog(root_context) for lg in built.loggers["saturation"]]
        n = min(lg.num_samples() for lg in logs)
        out["saturation_t"] = logs[0].sample_times()[:n]
        out["torque_saturated"] = np.hstack([lg.data()[:, :n].T for lg in logs])
    if len(h.contacts) == 2:
        out["interaction_force"] = np.array(
            [_interaction_force(fl, pc) for fl, pc in zip(f_lin, p_contacts)]
        )
    return out


def _interaction_force(f_lin, p_contacts) -> float:
    """f12 of one sample, NaN when the contact points coincide numerically (a run diverging to
    huge coordinates): the samples before it keep their metrics."""
    try:
        return interaction_force(f_lin[0], f_lin[1], p_contacts[0], p_contacts[1])
    except GeometryError:
        return float("nan")
