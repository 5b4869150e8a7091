"""``drake-coop show FILE``: a world or a scenario as a user sees it before running a controller
on it: arms, joints (start angle, limits, effort limit), contacts and the start pose's grasp
residual, the object's mass and inertia, what the world builder decided, and a Meshcat snapshot
of the start pose (``show.html``)."""

from __future__ import annotations

import pathlib

import numpy as np

__all__ = ["load_for_show", "show", "world_report"]


def load_for_show(path_or_name: str):
    """A scenario for ``path_or_name``: a scenario file or name, or a world file (a mapping with
    ``directives``), which is shown under a default scenario."""
    from pydrake.common.yaml import yaml_load

    from drake_coop.errors import ScenarioError
    from drake_coop.resources import scenario_path
    from drake_coop.scenario import Scenario, load_scenario

    p = pathlib.Path(path_or_name)
    if p.is_file():
        from drake_coop._yaml_guard import read_yaml_file
        from drake_coop.errors import ConfigError

        try:
            data = yaml_load(data=read_yaml_file(p))
        except ConfigError as err:
            raise ScenarioError(str(err)) from None
        except Exception as err:  # PyYAML's errors
            raise ScenarioError(f"{p}: not valid YAML: {' '.join(str(err).split())}") from None
        if isinstance(data, dict) and "directives" in data:
            s = Scenario()
            s.world.file = str(p.resolve())
            s.name = p.stem
            s.source = str(p)
            s.validate()
            return s
    return load_scenario(str(scenario_path(path_or_name)))


def world_report(world) -> list[tuple[str, str]]:
    """(label, text) rows describing a built world (see the module docstring)."""
    from drake_coop.plant.start_pose import grasp_residuals

    plant = world.plant
    ctx = plant.CreateDefaultContext()
    rows = []
    desc = world.description
    if desc is not None and desc.description:
        rows.append(("world", desc.description))
    limits = {}
    for i in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(i)
        limits[act.joint().index()] = act.effort_limit()
    names = world.joint_names
    for arm, sl in world.arms.items():
        joints = world.arm_joints[sl]
        inst = plant.GetModelInstanceName(joints[0].model_instance())
        rows.append((f"arm {arm}", f"{len(joints)} joints of model instance '{inst}'"))
        for name, j in zip(names[sl], joints):
            q = float(j.default_positions()[0])
            lo, hi = float(j.position_lower_limits()[0]), float(j.position_upper_limits()[0])
            eff = limits.get(j.index(), float("nan"))
            rows.append(
                (
                    f"  {name}",
                    f"start {np.rad2deg(q):8.2f} deg, limits [{np.rad2deg(lo):.1f}, "
                    f"{np.rad2deg(hi):.1f}] deg, effort limit {eff:g} N·m",
                )
            )
    residuals = {a: (dp, dr) for a, dp, dr in grasp_residuals(world, ctx)}
    for c in world.contacts:
        dp, dr = residuals[c.name]
        rows.append(
            (
                f"contact {c.name}",
                f"{c.robot_frame.name()} holds {c.object_frame.name()} ({c.kind.name.lower()}, "
                f"{world.grasp.model}); start residual {dp:.3g} m, {dr:.3g} rad",
            )
        )
    body = world.object_body
    G = body.CalcSpatialInertiaInBodyFrame(ctx)
    inertia = np.diag(G.CalcRotationalInertia().CopyToFullMatrix3())
    X = plant.EvalBodyPoseInWorld(ctx, body)
    rows.append(
        (
            "object",
            f"{body.name()}: {G.get_mass():g} kg, inertia diag "
            f"{np.round(inertia, 6).tolist()} kg·m², start at "
            f"{np.round(X.translation(), 4).tolist()} m",
        )
    )
    k = len(world.contacts)
    hands = all(c.kind.rows == 6 for c in world.contacts)
    if hands:
        n = world.num_arm_dofs
        pose, position = n - 6 * k, n - (6 * k - 3)
        rows.append(
            (
                "closed-chain null space",
                f"{max(pose, 0)} (full-pose task), {max(position, 0)} (position-only task) "
                f"of {n} joints with {k} hand grasps (full-rank Jacobians)",
            )
        )
    for note in world.notes:
        rows.append(("note", note))
    return rows


def show(scenario, out_dir: pathlib.Path, *, meshcat_port: int | None = None):
    """Builds the scenario's world (with the checks a run makes), returns its report rows and
    writes ``out_dir/show.html``, a Meshcat snapshot of the start pose."""
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop import viz
    from drake_coop.plant.shorthands import add_world
    from drake_coop.runner.build import preflight

    world = preflight(scenario)
    rows = world_report(world)
    builder = DiagramBuilder()
    shown = add_world(builder, scenario)
    meshcat = viz.start_meshcat(meshcat_port)
    viz.set_scene(meshcat, shown)
    viz.add_visualizer(builder, shown.scene_graph, meshcat, 30.0)
    diagram = builder.Build()
    diagram.ForcedPublish(diagram.CreateDefaultContext())
    out_dir.mkdir(parents=True, exist_ok=True)
    html = out_dir / "show.html"
    html.write_text(meshcat.StaticHtml())
    return rows, html
