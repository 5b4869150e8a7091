"""Simulates a built scenario and reads its logged signals."""

from __future__ import annotations

import sys
import time

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import EventStatus

from drake_coop.errors import SimulationError
from drake_coop.math.grasp import interaction_force
from drake_coop.runner.build import Built
from drake_coop.scenario import FIXED_STEP_INTEGRATORS

__all__ = ["configure_integrator", "make_simulator", "signals", "simulate"]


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


def simulate(built: Built, *, duration: float | None = None, progress: bool = True) -> dict:
    """Simulates and returns the logged signals (see :func:`signals`), with wall time and RTF.

    Raises:
        SimulationError: the simulation failed (Drake's C++ failures arrive as SystemExit).
    """
    duration = built.scenario.simulation.duration if duration is None else float(duration)
    simulator = make_simulator(built)
    last = [time.perf_counter()]
    start = last[0]

    def monitor(root_context):
        now = time.perf_counter()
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

    simulator.set_monitor(monitor)
    try:
        simulator.AdvanceTo(duration)
    except (SystemExit, RuntimeError) as err:
        t = simulator.get_context().get_time()
        raise SimulationError(
            f"simulation of '{built.scenario.name}' failed at t = {t:.4f} s: {err}"
        ) from None
    wall = time.perf_counter() - start
    out = signals(built, simulator.get_context())
    out["wall_time_s"] = wall
    out["real_time_factor"] = duration / wall if wall > 0 else float("inf")
    out["sim_time_s"] = duration
    return out


def signals(built: Built, root_context) -> dict:
    """Logged signals as arrays: t, q/v of the arms, object pose, contact points and forces."""
    h = built.handles
    plant = h.plant
    state = built.loggers["state"].FindLog(root_context)
    forces = built.loggers["grasp_forces"].FindLog(root_context)
    t = state.sample_times()
    x = state.data().T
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
    f = forces.data().T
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
    if "wall_force" in built.loggers:
        out["wall_force"] = built.loggers["wall_force"].FindLog(root_context).data().T
    if len(h.contacts) == 2:
        out["interaction_force"] = np.array(
            [interaction_force(fl[0], fl[1], pc[0], pc[1]) for fl, pc in zip(f_lin, p_contacts)]
        )
    return out
