"""The run guard's contact-loss check on its own (drop into tests/reliability/): a finger contact
absent for exactly ``contact_loss_checks`` consecutive checks (default 5, diagrams/README.md:
"a contact absent for 5 consecutive steps stops the run") stops the run with ``contact_lost``
naming the contact; one check fewer does not, and a contact that comes back resets the count.

The guard is fed a fixed, valid plant state (the finger world's default: every other bound
holds) and a hand-made ``contact_state`` (7 entries per finger, the in-contact flag at entry 3),
and checked through :meth:`RunGuard.check` as the runner's monitor does after every step.
"""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.errors import SafetyStop
from drake_coop.plant.fingers_world import add_fingers_world
from drake_coop.systems.contact_sensor import CONTACT_STATE_FIELDS
from drake_coop.systems.run_guard import GuardLimits, RunGuard

#: The documented default number of consecutive absent checks that stop the run.
DEFAULT_LOSS_CHECKS = 5
#: Time between checks [s] (a plant step).
STEP_S = 0.001
IN_CONTACT = CONTACT_STATE_FIELDS.index("in_contact")


@pytest.fixture(scope="module")
def world():
    return add_fingers_world(DiagramBuilder(), object="sphere", squeeze=10.0)


def _guard(world, **kwargs):
    k = len(world.contacts)
    guard = RunGuard(
        world.plant,
        world.contacts,
        world.object_joint,
        GuardLimits(),
        per_step_event=False,
        contact_state_size=len(CONTACT_STATE_FIELDS) * k,
        **kwargs,
    )
    ctx = guard.CreateDefaultContext()
    plant_ctx = world.plant.CreateDefaultContext()
    guard.get_input_port_plant_state().FixValue(
        ctx, world.plant.GetPositionsAndVelocities(plant_ctx)
    )
    guard.get_input_port_grasp_forces().FixValue(ctx, np.zeros(3 * k))
    return guard, ctx


def _contacts(ctx, guard, touching):
    state = np.zeros((len(touching), len(CONTACT_STATE_FIELDS)))
    state[:, IN_CONTACT] = [1.0 if t else 0.0 for t in touching]
    guard.get_input_port_contact_state().FixValue(ctx, state.reshape(-1))


def _checks(guard, ctx, pattern, start_step=1):
    """Runs one check per entry of ``pattern`` (the touching flags per contact); returns the
    step of the first stop (or None)."""
    for i, touching in enumerate(pattern):
        step = start_step + i
        ctx.SetTime(step * STEP_S)
        _contacts(ctx, guard, touching)
        guard.check(ctx)
        if guard.violation is not None:
            return step
    return None


def test_default_stops_after_exactly_five_absent_checks(world):
    guard, ctx = _guard(world)
    lost = (True, False, True)  # contact 2 (index 1) is gone
    assert _checks(guard, ctx, [(True, True, True)] * 3) is None
    assert _checks(guard, ctx, [lost] * (DEFAULT_LOSS_CHECKS - 1), start_step=4) is None
    assert guard.violation is None
    ctx.SetTime(20 * STEP_S)
    _contacts(ctx, guard, lost)
    guard.check(ctx)  # the 5th consecutive absent check
    stop = guard.violation
    assert isinstance(stop, SafetyStop) and stop.status == "safety_stop"
    assert stop.quantity == "contact_lost"
    assert stop.where == f"contact {world.contacts[1].name}"
    assert stop.time_s == pytest.approx(20 * STEP_S)
    assert f"no contact for {DEFAULT_LOSS_CHECKS} consecutive checks" in str(stop)


@pytest.mark.parametrize("checks", [1, 3, 7])
def test_stop_comes_at_the_configured_count(world, checks):
    guard, ctx = _guard(world, contact_loss_checks=checks)
    step = _checks(guard, ctx, [(True, True, False)] * (checks + 3))
    assert step == checks
    assert guard.violation.where == f"contact {world.contacts[2].name}"


def test_a_contact_that_comes_back_resets_the_count(world):
    guard, ctx = _guard(world)
    gone, back = (False, True, True), (True, True, True)
    one_fewer = [gone] * (DEFAULT_LOSS_CHECKS - 1)
    assert _checks(guard, ctx, (one_fewer + [back]) * 4) is None
    assert guard.violation is None
    # each contact is counted on its own: two contacts that alternate never add up
    alternating = [(False, True, True), (True, False, True)] * (2 * DEFAULT_LOSS_CHECKS)
    assert _checks(guard, ctx, alternating, start_step=100) is None


def test_no_contact_check_at_time_zero(world):
    # the fingers start pressed in: t = 0 (the initialization check) never counts as absent
    guard, ctx = _guard(world, contact_loss_checks=1)
    ctx.SetTime(0.0)
    _contacts(ctx, guard, (False, False, False))
    guard.check(ctx)
    assert guard.violation is None
    ctx.SetTime(STEP_S)
    guard.check(ctx)
    assert guard.violation is not None and guard.violation.quantity == "contact_lost"
