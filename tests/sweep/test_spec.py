"""Sweep specs: strict loading (file: key: reason, before any worker starts), grids, draws."""

import numpy as np
import pytest

from drake_coop.errors import ScenarioError
from drake_coop.sweep import load_sweep, load_sweep_text

BASE = "scenario: hold_posture\nduration: 0.2\n"


@pytest.mark.parametrize(
    "body,match",
    [
        ("", r"s\.yaml: empty sweep spec"),
        ("scenario: hold_posture\nparamters: {}\n", r"s\.yaml: <top>\.paramters: unknown key"),
        (BASE, r"parameters: expected a grid"),
        (
            BASE + "parameters: {controller.joint_pd.kd: {values: []}}\n",
            r"kd\.values: expected a non-empty list",
        ),
        (
            BASE + "parameters: {controller.joint_pd.kdd: {values: [1.0]}}\n",
            r"parameters\.controller\.joint_pd\.kdd: the scenario has no field 'kdd'",
        ),
        (
            BASE + "parameters: {controller.distributed.arm1.y.damping: {values: [1.0]}}\n",
            r"now 'controller\.distributed_impedance'",
        ),
        (
            BASE + "parameters: {controller.joint_pd.kd: {log_space: [0.0, 1.0], num: 3}}\n",
            r"log_space: expected positive ends",
        ),
        (
            BASE + "parameters: {controller.joint_pd.kd: {lin_space: [1.0, 2.0]}}\n",
            r"kd\.num: expected an integer >= 1",
        ),
        (
            BASE + "random: {controller.joint_pd.kd: {normal: [1.0, -1.0]}}\nsamples: 3\n",
            r"random\.controller\.joint_pd\.kd\.normal: expected \[mean, sd\] with sd > 0",
        ),
        (
            BASE + "random: {controller.joint_pd.kd: {gamma: [1.0, 1.0]}}\nsamples: 3\n",
            r"random\.controller\.joint_pd\.kd\.gamma: unknown key",
        ),
        (
            BASE + "random: {controller.joint_pd.kd: {uniform: [2.0, 1.0]}}\nsamples: 3\n",
            r"low < high",
        ),
        (
            BASE + "parameters: {controller.joint_pd.kd: {values: [-5.0]}}\n",
            r"point 0 \(controller\.joint_pd\.kd = -5\): controller\.joint_pd\.kd: expected a "
            r"finite value >= 0",
        ),
        (
            BASE + "compute: [movies]\nparameters: {controller.joint_pd.kd: {values: [1.0]}}\n",
            r"compute: expected a non-empty list",
        ),
        ("scenario: no_such\nparameters: {a: {values: [1.0]}}\n", r"no_such"),
        (
            BASE + "parameters: {world.model_set: {values: [1.0]}}\n",
            r"sweeps set numbers; the scenario holds str",
        ),
    ],
)
def test_bad_spec_is_refused_with_file_key_and_reason(body, match):
    with pytest.raises(ScenarioError, match=match) as err:
        load_sweep_text(body, filename="s.yaml")
    assert "\n" not in str(err.value)


def test_grid_is_the_cartesian_product_and_draws_are_reproducible():
    spec = load_sweep_text(
        BASE
        + "parameters:\n  controller.joint_pd.kd: {values: [10.0, 20.0]}\n"
        + "  controller.joint_pd.kp: {log_space: [100.0, 400.0], num: 3}\n"
        + "samples: 4\nseed: 9\nrandom:\n  world.object_offset[2]: {uniform: [-0.001, 0.001]}\n",
        filename="g.yaml",
    )
    points = spec.points()
    assert len(points) == 2 * 3 * 4 and [p.point_id for p in points] == list(range(24))
    kd = [p.values["controller.joint_pd.kd"] for p in points]
    kp = [p.values["controller.joint_pd.kp"] for p in points]
    assert kd[:12] == [10.0] * 12 and kp[:4] == [100.0] * 4 and kp[4] == pytest.approx(200.0)
    draws = [p.values["world.object_offset[2]"] for p in points]
    assert all(-0.001 <= d <= 0.001 for d in draws) and len(set(draws)) == 24
    again = load_sweep_text(spec.text, filename="g.yaml").points()
    assert [p.values for p in again] == [p.values for p in points]
    assert [p.seed for p in again] == [p.seed for p in points]
    s = spec.point_scenario(points[5])
    assert s.world.object_offset[2] == draws[5] and s.controller.config.kd == 10.0


def test_linked_keys_and_list_entries():
    spec = load_sweep("object_impedance")
    p = spec.points()[9]
    s = spec.point_scenario(p)
    b = p.values["controller.object_impedance.object_damping[0]"]
    assert s.controller.config.object_damping == [b, b, b, 3.0, 3.0, 3.0]
    assert s.disturbance.enabled is False  # the spec's overrides


def test_every_shipped_sweep_loads():
    import pathlib

    from drake_coop.resources import diagrams_dir

    names = sorted(p.stem for p in pathlib.Path(diagrams_dir(), "sweeps").glob("*.yaml"))
    assert {"transport_force_loop", "contact_mass_damping", "object_impedance"} <= set(names)
    for name in names:
        spec = load_sweep(name)
        assert spec.points() and spec.description
        assert np.all([isinstance(v, float) for v in spec.points()[0].values.values()])
