"""One task, two controllers: the humanoid transport by Szewczyk's distributed impedance in 3-D
and by Abdallah's object impedance, against the paper's bounds (Szewczyk Sec. 5.3, now in 3-D)
and the goals of the comparison issue; and the lag of Abdallah's Eq. (1) without the
trajectory feedforward against an independent model of its closed loop.

Marked slow; CI runs them.
"""

import importlib.util
import pathlib

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from scipy.integrate import solve_ivp

from drake_coop.controllers._transport import transport_path
from drake_coop.plant import add_abdallah_world
from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.slow

PAPER_POSITION_M, PAPER_ANGLE_RAD, PAPER_FORCE_N = 1e-3, 0.03, 1.0  # Sec. 5.3, Fig. 12a
GOAL_POSITION_M, GOAL_ANGLE_RAD, GOAL_FORCE_N = 0.3e-3, 0.005, 0.1
#: The 1-D model of the lag reproduces the simulated bar to this fraction of the lag itself
#: (the rest: the grasp compliance and the 1 ms sampling the model leaves out).
LAG_MODEL_RTOL = 0.01
SCENARIOS = ("szewczyk_humanoid_transport", "abdallah_humanoid_transport")
#: Abdallah with Table II's (soft) object gains: the paper's bounds, not the goals.
TABLE2 = "abdallah_humanoid_transport_table2"
#: The convergence check integrates the plant at this fraction of the scenarios' 1 ms step.
FINE_STEP_FACTOR = 0.25


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return {
        name: run(load_scenario(name), tmp_path_factory.mktemp(name), meshcat=False, progress=False)
        for name in SCENARIOS
    }


@pytest.mark.parametrize("name", SCENARIOS)
def test_both_controllers_meet_the_papers_bounds_and_the_goals(results, name):
    m = results[name]
    assert m["status"] == "completed", name
    assert m["object_position_error_max_m"] <= PAPER_POSITION_M
    assert m["object_orientation_error_max_rad"] <= PAPER_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= PAPER_FORCE_N
    assert m["object_position_error_max_m"] <= GOAL_POSITION_M
    assert m["object_orientation_error_max_rad"] <= GOAL_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= GOAL_FORCE_N
    assert m["internal_force_final_N"] == pytest.approx(20.0, abs=PAPER_FORCE_N)
    assert m["torque_saturated_ticks_fraction"] == 0.0


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_goals_hold_with_a_quarter_of_the_plant_step(name, tmp_path):
    """The pair's results are not an artefact of the 1 ms explicit step: the goals hold at 0.25 ms
    too (diagrams/README.md gives the convergence down to 0.1 ms; with Table II's soft rotation
    they do not, see abdallah_humanoid_transport_table2)."""
    s = load_scenario(name)
    s.simulation.max_step *= FINE_STEP_FACTOR
    m = run(s, tmp_path, duration=4.0, meshcat=False, progress=False)
    assert m["object_position_error_max_m"] <= GOAL_POSITION_M
    assert m["object_orientation_error_max_rad"] <= GOAL_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= GOAL_FORCE_N


def test_table_ii_gains_meet_the_papers_bounds(tmp_path):
    m = run(load_scenario(TABLE2), tmp_path, meshcat=False, progress=False)
    assert m["status"] == "completed"
    assert m["object_position_error_max_m"] <= PAPER_POSITION_M
    assert m["object_orientation_error_max_rad"] <= PAPER_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= PAPER_FORCE_N


def test_distributed_gains_satisfy_the_3d_stability_conditions(results):
    conditions = results["szewczyk_humanoid_transport"]["stability_conditions"]
    assert set(conditions) == {"right.x Eqs. (24)-(25)", "Eq. (21)"}
    assert all(c["ok"] and c["margin"] > 0 for c in conditions.values())


def test_abdallah_without_feedforward_lags_as_its_closed_loop_predicts(tmp_path):
    """Eq. (1) with Eq. (18)'s estimate closes (M_o + m) ÿ + B_o ẏ + K_o (y − y_d) = 0: the bar
    lags the moving reference by ~20 mm at 0.125 m/s, as the 1-D model says (and not the model
    with M_o alone). With the feedforward the same scenario meets the bounds
    (test_table_ii_gains_meet_the_papers_bounds)."""
    s = load_scenario(TABLE2)
    cfg = s.controller.config
    cfg.trajectory_feedforward = False
    m = run(s, tmp_path, duration=2.5, meshcat=False, progress=False)
    sig = np.load(tmp_path / "signals.npz")
    t, x = sig["t"], sig["object_position"][:, 0]
    path = transport_path(add_abdallah_world(DiagramBuilder()), s.task)
    x_des = np.array([path.value(ti)[0][0] for ti in t])
    M_o, B_o, K_o = cfg.object_inertia[0], cfg.object_damping[0], cfg.object_stiffness[0]

    def lag_of(inertia):
        sol = solve_ivp(
            lambda ti, y: [y[1], -(B_o * y[1] + K_o * (y[0] - path.value(ti)[0][0])) / inertia],
            (0.0, t[-1]),
            [x_des[0], 0.0],
            t_eval=t,
            max_step=1e-3,
            rtol=1e-9,
            atol=1e-12,
        )
        return sol.y[0] - x_des

    lag = x - x_des
    peak = np.abs(lag).max()
    assert peak > 10 * PAPER_POSITION_M and m["object_position_error_max_m"] == pytest.approx(
        peak, rel=0.05
    )
    mass = 2.0  # the bar (Table I)
    assert np.abs(lag - lag_of(M_o + mass)).max() <= LAG_MODEL_RTOL * peak
    assert np.abs(lag - lag_of(M_o)).max() > 5 * LAG_MODEL_RTOL * peak


def test_the_python_example_composes_the_distributed_controller_by_hand(tmp_path):
    path = pathlib.Path(__file__).parents[1] / "examples" / "distributed_humanoid_lift.py"
    spec = importlib.util.spec_from_file_location("example_distributed", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    final = mod.main(["--duration", "3.0", "--out", str(tmp_path)])
    assert final["position_error_max_m"] <= GOAL_POSITION_M
    assert abs(np.radians(final["yaw_error_final_deg"])) <= GOAL_ANGLE_RAD
    assert final["f12_N"] == pytest.approx(2 * mod.ETA, abs=GOAL_FORCE_N)
    assert (tmp_path / "object_pose.png").stat().st_size > 5000
