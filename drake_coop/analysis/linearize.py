"""Linearization of drake_coop closed loops around an equilibrium.

* :func:`analysis_scenario` turns a scenario into its analysis variant: continuous controllers
  (``control_period = 0``) and, for Abdallah's world, the object on an RpyFloatingJoint (the
  quaternion free joint adds a spurious zero eigenvalue for its unit-norm constraint).
* :func:`find_equilibrium` settles the closed loop by simulation, then refines ẋ = 0 by Newton
  steps with the linearization's Jacobian (least squares: continua of equilibria are allowed).
* :class:`Linearizer` computes A = ∂ẋ/∂x by autodiff (the diagram converted to AutoDiffXd once,
  reused for every point) and by central finite differences, and reports their relative
  difference ‖A_ad − A_fd‖_max / ‖A_ad‖_max.
* :func:`sampled_linearization` gives the one-period map x_{k+1} = Φ x_k of a sampled
  (zero-order-hold) closed loop by finite differences of the simulation over one period — the
  discrete update of a hybrid diagram, which Drake's ``Linearize`` does not handle.
"""

from __future__ import annotations

import copy
import dataclasses as dc

import numpy as np
from pydrake.autodiffutils import InitializeAutoDiff
from pydrake.systems.analysis import Simulator

from drake_coop.errors import ConfigError, DrakeCoopError, SimulationError

#: Central-difference step, relative to max(1, |x_i|).
FD_STEP = 1e-6


def analysis_scenario(scenario, **overrides):
    """A copy of ``scenario`` for linear analysis: continuous controllers, RPY object joint.

    Keyword overrides are dotted paths, e.g. ``{"controller.distributed_impedance.arm1.y.damping":
    900}``.
    """
    s = copy.deepcopy(scenario)
    s.controller = s.controller.continuous()
    # a free 3-D object gets an RpyFloatingJoint (no quaternion norm constraint, whose
    # spurious zero eigenvalue would pollute the spectrum); planar and finger worlds keep theirs
    s.world.object_joint = "rpy"
    for path, value in overrides.items():
        set_by_path(s, path, value)
    s.validate()
    return s


def set_by_path(obj, path: str, value):
    """Sets a dotted attribute path (``"controller.distributed_impedance.arm1.y.damping"``) on a
    dataclass tree."""
    parts = path.split(".")
    for p in parts[:-1]:
        if not hasattr(obj, p):
            raise ConfigError(f"{path}: no field '{p}'")
        obj = getattr(obj, p)
    if not hasattr(obj, parts[-1]):
        raise ConfigError(f"{path}: no field '{parts[-1]}'")
    setattr(obj, parts[-1], value)


def continuous_state_names(diagram) -> list[str]:
    """Names of the diagram's continuous state entries, in the diagram's order.

    The plant's entries use MultibodyPlant's state names (model instance prefix, joint and
    q/v); every other system's entries are ``<system name>[i]``.
    """
    from pydrake.multibody.plant import MultibodyPlant

    names = []
    for system in diagram.GetSystems():
        n = system.CreateDefaultContext().num_continuous_states()
        if n == 0:
            continue
        if isinstance(system, MultibodyPlant):
            names.extend(system.GetStateNames(add_model_instance_prefix=True))
        else:
            names.extend(f"{system.get_name()}[{i}]" for i in range(n))
    if len(names) != diagram.CreateDefaultContext().num_continuous_states():
        raise AssertionError("continuous_state_names: subsystem state sizes do not add up")
    return names


def central_difference(f, x0: np.ndarray, step: float = FD_STEP) -> np.ndarray:
    """Jacobian of f at x0 by central differences, step h_i = step·max(1, |x_i|)."""
    n = x0.size
    D = None
    for i in range(n):
        h = step * max(1.0, abs(x0[i]))
        e = np.zeros(n)
        e[i] = h
        col = (f(x0 + e) - f(x0 - e)) / (2 * h)
        if D is None:
            D = np.zeros((col.size, n))
        D[:, i] = col
    return D if D is not None else np.zeros((0, 0))


@dc.dataclass
class LinearModel:
    """A linearized closed loop ẋ ≈ A (x − x₀) (continuous) or x_{k+1} ≈ Φ x_k (sampled).

    Attributes:
        A: the state matrix (continuous) or the one-period map Φ (sampled), shape (n, n).
        state_names: n names. x0: the operating point. time: its time [s].
        method: "autodiff", "finite_difference" or "sampled_finite_difference".
        autodiff_vs_fd_max_rel_diff: ‖A_ad − A_fd‖_max / ‖A_ad‖_max (None if not compared).
        equilibrium_residual: ‖ẋ(x₀)‖_∞ (continuous) or ‖x₁ − x₀‖_∞ (sampled).
        period: sample period [s] for sampled models, else None.
    """

    A: np.ndarray
    state_names: list
    x0: np.ndarray
    time: float
    method: str
    autodiff_vs_fd_max_rel_diff: float | None
    equilibrium_residual: float
    period: float | None = None

    @property
    def discrete(self) -> bool:
        return self.period is not None


class Linearizer:
    """Autodiff and finite-difference linearization of a continuous diagram (no input ports).

    Args:
        diagram: the closed loop (continuous states only; time-varying sources are held at the
            context's time).
    """

    def __init__(self, diagram):
        self.diagram = diagram
        ctx = diagram.CreateDefaultContext()
        if ctx.num_discrete_state_groups() or ctx.num_abstract_states():
            raise ConfigError(
                "diagram: Linearizer needs a continuous-time closed loop (set control_period = 0) "
                f"— got {ctx.num_discrete_state_groups()} discrete state groups"
            )
        self._ad = None
        self._ad_context = None

    def _autodiff(self):
        if self._ad is None:
            try:
                self._ad = self.diagram.ToAutoDiffXd()
            except (RuntimeError, SystemExit) as err:
                raise ConfigError(f"diagram: cannot be converted to AutoDiffXd ({err})") from None
            self._ad_context = self._ad.CreateDefaultContext()
        return self._ad, self._ad_context

    def derivatives(self, context, x) -> np.ndarray:
        """ẋ at state x (and the context's time)."""
        ctx = context.Clone()
        ctx.SetContinuousState(x)
        try:
            return self.diagram.EvalTimeDerivatives(ctx).CopyToVector()
        except SystemExit as err:
            raise SimulationError(
                f"derivatives: Drake failed at the operating point ({err})"
            ) from None

    def autodiff(self, context) -> np.ndarray:
        """A = ∂ẋ/∂x by AutoDiffXd at the context's state."""
        ad, actx = self._autodiff()
        actx.SetTimeStateAndParametersFrom(context)
        x0 = context.get_continuous_state_vector().CopyToVector()
        actx.SetContinuousState(InitializeAutoDiff(x0).ravel())
        try:
            xd = ad.EvalTimeDerivatives(actx).CopyToVector()
        except SystemExit as err:
            raise SimulationError(
                f"autodiff: Drake failed at the operating point ({err})"
            ) from None
        n = x0.size
        A = np.zeros((n, n))
        for i, e in enumerate(xd):
            d = e.derivatives()
            if d.size:
                A[i, : d.size] = d
        return A

    def jacobian(self, context) -> np.ndarray:
        """A by autodiff, or by finite differences when the diagram has no AutoDiffXd support."""
        try:
            return self.autodiff(context)
        except (ConfigError, SimulationError, RuntimeError):
            return self.finite_difference(context)

    def finite_difference(self, context, step: float = FD_STEP) -> np.ndarray:
        """A by central differences of ẋ (step h_i = step·max(1, |x_i|))."""
        return central_difference(
            lambda x: self.derivatives(context, x),
            context.get_continuous_state_vector().CopyToVector(),
            step,
        )

    def linearize(
        self, context, *, method: str = "autodiff", cross_check: bool = True
    ) -> LinearModel:
        """Linearizes at the context: autodiff (with a finite-difference cross-check) or FD only.

        If autodiff fails (a system or geometry without AutoDiffXd support) the finite-difference
        matrix is used and ``method`` says so.
        """
        x0 = context.get_continuous_state_vector().CopyToVector()
        residual = float(np.max(np.abs(self.derivatives(context, x0)))) if x0.size else 0.0
        A_fd = (
            self.finite_difference(context)
            if (cross_check or method == "finite_difference")
            else None
        )
        rel = None
        if method == "autodiff":
            try:
                A = self.autodiff(context)
            except (ConfigError, SimulationError, RuntimeError):
                # e.g. point-contact geometry without AutoDiffXd support: finite differences only
                A, method = (
                    A_fd if A_fd is not None else self.finite_difference(context),
                    "finite_difference",
                )
            else:
                if A_fd is not None:
                    rel = float(np.max(np.abs(A - A_fd)) / max(np.max(np.abs(A)), 1e-300))
        else:
            A = A_fd
        names = continuous_state_names(self.diagram)
        return LinearModel(
            A=A,
            state_names=names,
            x0=x0,
            time=context.get_time(),
            method=method,
            autodiff_vs_fd_max_rel_diff=rel,
            equilibrium_residual=residual,
        )


def find_equilibrium(
    diagram,
    context=None,
    *,
    settle_time: float = 2.0,
    newton_steps: int = 8,
    integrator: str = "radau3",
    accuracy: float = 1e-6,
    max_step: float = 0.01,
    tolerance: float = 1e-9,
    start_time: float | None = None,
):
    """An equilibrium of a continuous closed loop: settle by simulation, then Newton on ẋ = 0.

    Newton uses least squares on the autodiff Jacobian, so a continuum of equilibria (zero
    eigenvalues) is allowed: the step is the minimum-norm correction.

    Args:
        diagram: the closed loop. context: start (default: the diagram's default context).
        settle_time: simulated time before the refinement [s].
        tolerance: stop when ‖ẋ‖_∞ <= tolerance.
        start_time: set the context's time to this at the start [s] — e.g. the end of a
            trajectory, from which on every reference is constant (default: keep it).

    Returns:
        (context at the equilibrium, ‖ẋ‖_∞ there).
    """
    from pydrake.systems.analysis import ResetIntegratorFromFlags

    start = context.Clone() if context is not None else diagram.CreateDefaultContext()
    if start_time is not None:
        start.SetTime(start_time)
    sim = Simulator(diagram, start)
    ResetIntegratorFromFlags(sim, integrator, max_step)
    sim.get_mutable_integrator().set_target_accuracy(accuracy)
    try:
        if settle_time > 0.0:
            sim.AdvanceTo(start.get_time() + settle_time)
    except (SystemExit, RuntimeError, DrakeCoopError) as err:
        raise SimulationError(
            f"find_equilibrium: the settling simulation failed at "
            f"t = {sim.get_context().get_time():.4f} s ({err})"
        ) from None
    ctx = sim.get_context().Clone()
    lin = Linearizer(diagram)
    x = ctx.get_continuous_state_vector().CopyToVector()
    res = np.max(np.abs(lin.derivatives(ctx, x))) if x.size else 0.0
    for _ in range(newton_steps):
        if res <= tolerance:
            break
        ctx.SetContinuousState(x)
        A = lin.jacobian(ctx)
        f = lin.derivatives(ctx, x)
        dx = np.linalg.lstsq(A, -f, rcond=1e-12)[0]
        for alpha in (1.0, 0.5, 0.25, 0.1):
            x_new = x + alpha * dx
            r_new = np.max(np.abs(lin.derivatives(ctx, x_new)))
            if r_new < res:
                x, res = x_new, r_new
                break
        else:
            break
    ctx.SetContinuousState(x)
    return ctx, float(res)


def transfer_state(src_diagram, src_context, dst_diagram, dst_context) -> None:
    """Copies a (sampled) run's state into the continuous analysis variant of the same scenario.

    Subsystems are matched by name; a destination subsystem's continuous state is taken from the
    source's continuous state or, for a sampled controller, its first discrete state group of
    the same size (the force-loop offsets and filter states keep their meaning; later groups,
    such as the held saturation flags, have no continuous counterpart).

    Raises:
        ConfigError: a destination state has no counterpart of the same size.
    """
    from pydrake.multibody.plant import MultibodyPlant

    src = {s.get_name(): s for s in src_diagram.GetSystems()}
    for system in dst_diagram.GetSystems():
        dctx = system.GetMyMutableContextFromRoot(dst_context)
        n = dctx.num_continuous_states()
        if n == 0:
            continue
        other = src.get(system.get_name())
        if other is None:
            raise ConfigError(
                f"transfer_state: no subsystem named {system.get_name()!r} in the source diagram"
            )
        sctx = other.GetMyContextFromRoot(src_context)
        if (
            isinstance(system, MultibodyPlant)
            and isinstance(other, MultibodyPlant)
            and sctx.num_continuous_states() != n
        ):
            _transfer_plant_state(other, sctx, system, dctx)
            continue
        if sctx.num_continuous_states() == n:
            value = sctx.get_continuous_state_vector().CopyToVector()
        elif sctx.num_discrete_state_groups() >= 1 and sctx.get_discrete_state(0).size() == n:
            value = sctx.get_discrete_state(0).get_value().copy()
        else:
            raise ConfigError(
                f"transfer_state: {system.get_name()!r} has {n} continuous states and no "
                f"matching state in the source diagram"
            )
        dctx.SetContinuousState(value)
    dst_context.SetTime(src_context.get_time())


def _transfer_plant_state(src, sctx, dst, dctx) -> None:
    """Plant state across object-joint types (the run's quaternion free body, the analysis
    variant's RpyFloatingJoint): joints are matched by model instance and name (two copies of a
    robot have joints of the same name); a floating body's pose and spatial velocity in the
    world carry over, revolute joints' angles and rates are copied.

    Raises:
        ConfigError: a destination joint with states has no counterpart in the source plant.
    """
    from pydrake.multibody.tree import RpyFloatingJoint

    for index in dst.GetJointIndices():
        joint = dst.get_joint(index)
        if joint.num_positions() == 0:
            continue
        inst = src.GetModelInstanceByName(dst.GetModelInstanceName(joint.model_instance()))
        if isinstance(joint, RpyFloatingJoint):
            body = src.GetBodyByName(joint.child_body().name(), inst)
            X = src.EvalBodyPoseInWorld(sctx, body)
            V = src.EvalBodySpatialVelocityInWorld(sctx, body)
            if joint.frame_on_parent().body().index() != dst.world_body().index():
                raise ConfigError(
                    f"transfer_state: floating joint {joint.name()!r} is not attached to the world"
                )
            joint.SetPose(dctx, X)
            joint.set_angular_velocity(dctx, V.rotational())
            joint.set_translational_velocity(dctx, V.translational())
            continue
        if not src.HasJointNamed(joint.name(), inst):
            raise ConfigError(
                f"transfer_state: joint {joint.name()!r} of the analysis plant has no "
                "counterpart in the source plant"
            )
        other = src.GetJointByName(joint.name(), inst)
        q = src.GetPositions(sctx)[
            other.position_start() : other.position_start() + other.num_positions()
        ]
        v = src.GetVelocities(sctx)[
            other.velocity_start() : other.velocity_start() + other.num_velocities()
        ]
        qd, vd = dst.GetPositions(dctx), dst.GetVelocities(dctx)
        qd[joint.position_start() : joint.position_start() + joint.num_positions()] = q
        vd[joint.velocity_start() : joint.velocity_start() + joint.num_velocities()] = v
        dst.SetPositions(dctx, qd)
        dst.SetVelocities(dctx, vd)


def sampled_linearization(
    diagram, context, period: float, *, step: float = FD_STEP, configure=None
) -> LinearModel:
    """The one-period map Φ of a sampled closed loop by finite differences of the simulation.

    State: the continuous state followed by every discrete state group. The context should be
    at a sample instant (its time a multiple of ``period``) of a periodic steady state.
    ``configure(simulator)`` sets the integrator (default: Drake's).
    """
    base = context.Clone()
    nc = base.num_continuous_states()
    groups = base.num_discrete_state_groups()

    def get(ctx):
        parts = [ctx.get_continuous_state_vector().CopyToVector()]
        parts += [ctx.get_discrete_state(g).get_value().copy() for g in range(groups)]
        return np.concatenate(parts)

    sizes = [base.get_discrete_state(g).size() for g in range(groups)]

    def put(ctx, x):
        ctx.SetContinuousState(x[:nc])
        k = nc
        for g, m in enumerate(sizes):
            ctx.SetDiscreteState(g, x[k : k + m])
            k += m

    t0 = base.get_time()

    def advance(x):
        ctx = base.Clone()
        put(ctx, x)
        sim = Simulator(diagram, ctx)
        if configure is not None:
            configure(sim)
        try:
            sim.AdvanceTo(t0 + period)
        except (
            SystemExit,
            RuntimeError,
            DrakeCoopError,
        ) as err:  # e.g. a controller's NonFiniteError
            raise SimulationError(f"sampled_linearization: simulation failed ({err})") from None
        return get(sim.get_context())

    x0 = get(base)
    Phi = central_difference(advance, x0, step)
    residual = float(np.max(np.abs(advance(x0) - x0)))
    names = continuous_state_names(diagram) if nc else []
    # diagram-level discrete groups are the subsystems' groups, in subsystem order
    owners: list[str] = []
    for system in diagram.GetSystems():
        sub = system.CreateDefaultContext()
        owners.extend(
            system.get_name()
            if sub.num_discrete_state_groups() == 1
            else f"{system.get_name()}#{g}"
            for g in range(sub.num_discrete_state_groups())
        )
    for g, m in enumerate(sizes):
        owner = owners[g] if g < len(owners) else f"discrete_group{g}"
        names.extend(f"{owner}[{i}]" for i in range(m))
    return LinearModel(
        A=Phi,
        state_names=names,
        x0=x0,
        time=t0,
        method="sampled_finite_difference",
        autodiff_vs_fd_max_rel_diff=None,
        equilibrium_residual=residual,
        period=period,
    )
