"""Szewczyk Secs. 5-6 reproduced: the transport and contact scenarios against the paper's bounds.

Marked slow; CI runs them. The paper's bounds are the floor; the goal beyond the paper (issue 5)
is checked too.
"""

import pytest

from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.slow

PAPER_POSITION_M = 1e-3  # Sec. 5.3: "linear and angular errors less than 1 mm and 0.03 radian"
PAPER_ANGLE_RAD = 0.03
PAPER_FORCE_N = 1.0  # Fig. 12a / Sec. 6.1.1: within 1 N
GOAL_POSITION_M, GOAL_ANGLE_RAD, GOAL_FORCE_N = 0.3e-3, 0.005, 0.1
GOAL_CONTACT_FORCE_N = 0.3
MIN_RTF = 1.0  # sanity only: the speed goal (>= 5) is measured and reported, not asserted


@pytest.fixture(scope="module")
def transport(tmp_path_factory):
    return run(
        load_scenario("szewczyk_transport"),
        tmp_path_factory.mktemp("tr"),
        meshcat=False,
        progress=False,
    )


@pytest.fixture(scope="module")
def contact(tmp_path_factory):
    return run(
        load_scenario("szewczyk_contact"),
        tmp_path_factory.mktemp("ct"),
        meshcat=False,
        progress=False,
    )


def test_transport_tracks_the_square_within_the_papers_bounds_and_the_goal(transport):
    m = transport
    assert m["object_position_error_max_m"] <= PAPER_POSITION_M
    assert m["object_orientation_error_max_rad"] <= PAPER_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= PAPER_FORCE_N
    assert m["object_position_error_max_m"] <= GOAL_POSITION_M
    assert m["object_orientation_error_max_rad"] <= GOAL_ANGLE_RAD
    assert m["internal_force_error_max_N"] <= GOAL_FORCE_N
    assert m["real_time_factor"] > MIN_RTF


def test_transport_reports_the_stability_conditions(transport):
    c = transport["stability_conditions"]
    assert c["F_y^1 Eqs. (24)-(25)"]["ok"] and c["F_y^1 Eqs. (24)-(25)"]["margin"] > 0
    assert c["Eq. (44)"]["ok"] and c["Eq. (44)"]["margin"] > 0


def test_contact_task_regulates_wall_and_internal_forces(contact):
    m = contact
    assert m["contact_force_error_final_N"] <= PAPER_FORCE_N
    assert m["internal_force_error_final_N"] <= PAPER_FORCE_N
    assert m["contact_force_error_final_N"] <= GOAL_CONTACT_FORCE_N
    assert m["internal_force_error_final_N"] <= GOAL_CONTACT_FORCE_N
    assert len(m["contact_force_errors_per_hold_N"]) == 5
    # the measured wall force and the fingers' net push agree at rest (quasi-static balance)
    assert m["quasi_static_balance_error_max_N"] <= 0.05


def test_contact_task_reports_that_the_f_y2_loop_violates_eq_25_yet_runs_stably(contact):
    c = contact["stability_conditions"]
    assert c["F_y^1 Eqs. (24)-(25)"]["ok"]
    assert not c["F_y^2 Eqs. (24)-(25)"]["ok"] and c["F_y^2 Eqs. (24)-(25)"]["margin"] < 0
    assert contact["internal_force_error_final_N"] <= GOAL_CONTACT_FORCE_N  # stable in simulation
