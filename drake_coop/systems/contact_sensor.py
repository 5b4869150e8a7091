"""Fingertip contact sensing from the plant's contact results (finger grasps).

The finger world holds the object by Drake point contact with friction; this system plays the
fingertip force/tactile sensors. Per finger, in the order of ``WorldHandles.contacts``:

* ``grasp_forces`` (3 per finger): the force applied BY the fingertip ON the object [N], world
  components — the same convention as the hands' grasp-force port (Abdallah Eq. 14's f).
* ``contact_points`` (3 per finger): where the contact is, world [m]. While a finger has no
  contact the last point is held (initially the grasp-time point).
* ``contact_state`` (7 per finger): normal force f_n = −f·n [N], tangential force |f_t| [N],
  slip speed [m/s] (Drake's tangential speed of the fingertip relative to the object), in
  contact (1/0), and the object's outward normal n (3).

Several point pairs on one finger (not expected with sphere fingertips) are summed; the point is
their force-weighted mean.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_coop.errors import ConfigError
from drake_coop.systems._ports import connect

__all__ = ["CONTACT_STATE_FIELDS", "FingerContactSensor", "add_finger_contact_sensor"]

#: Entries of ``contact_state`` per finger.
CONTACT_STATE_FIELDS = (
    "normal_force_N",
    "tangential_force_N",
    "slip_speed_mps",
    "in_contact",
    "normal_x",
    "normal_y",
    "normal_z",
)
_STATE = len(CONTACT_STATE_FIELDS)


class FingerContactSensor(LeafSystem):
    """Per-finger contact forces, points, normal/tangential split and slip from ContactResults.

    .. pydrake_system::

        name: FingerContactSensor
        input_ports:
        - contact_results
        output_ports:
        - grasp_forces
        - contact_points
        - contact_state

    Args:
        world: finger-world handles (``add_fingers_world``): the plant, its object body and
            the contacts, whose robot frames are on the fingertips' bodies.
    """

    def __init__(self, world):
        super().__init__()
        plant = world.plant
        if world.finger_grasp is None:
            raise ConfigError("world: FingerContactSensor needs the finger world")
        self._plant = plant
        self._finger_of = {}
        for i, c in enumerate(world.contacts):
            body = c.robot_frame.body()
            for gid in plant.GetCollisionGeometriesForBody(body):
                self._finger_of[gid] = i
        self._object_geoms = set(plant.GetCollisionGeometriesForBody(world.object_body))
        if not self._finger_of or not self._object_geoms:
            raise ConfigError("world: the fingertips and the object need collision geometry")
        self._k = len(world.contacts)
        ctx = plant.CreateDefaultContext()
        self._p0 = np.concatenate(
            [c.object_frame.CalcPoseInWorld(ctx).translation() for c in world.contacts]
        )
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._held = self.DeclareDiscreteState(self._p0.copy())  # last contact points
        # one reading of the contact results per context change, shared by the three outputs
        empty = (np.zeros(3 * self._k), np.zeros(3 * self._k), np.zeros(_STATE * self._k))
        self._cache = self.DeclareCacheEntry(
            "reading",
            ValueProducer(lambda: AbstractValue.Make(empty), self._calc_reading),
            prerequisites_of_calc={self.input_port_ticket(self._results.get_index())},
        )
        self._forces = self.DeclareVectorOutputPort(
            "grasp_forces", 3 * self._k, lambda c, o: o.SetFromVector(self._eval(c)[0])
        )
        self._points = self.DeclareVectorOutputPort(
            "contact_points", 3 * self._k, self._calc_points
        )
        self._state = self.DeclareVectorOutputPort(
            "contact_state", _STATE * self._k, lambda c, o: o.SetFromVector(self._eval(c)[2])
        )
        self.DeclarePerStepDiscreteUpdateEvent(self._hold_points)

    def get_input_port_contact_results(self):
        """The ``contact_results`` input port."""
        return self._results

    def get_output_port_grasp_forces(self):
        """The ``grasp_forces`` output port."""
        return self._forces

    def get_output_port_contact_points(self):
        """The ``contact_points`` output port."""
        return self._points

    def get_output_port_contact_state(self):
        """The ``contact_state`` output port."""
        return self._state

    @property
    def num_contacts(self) -> int:
        return self._k

    def _eval(self, context):
        return self._cache.Eval(context)

    def _calc_reading(self, context, value):
        value.set_value(self._read(context))

    def _read(self, context):
        from drake_coop.math.fast.contact_reading import RAW_FIELDS, contact_reading

        results = self._results.Eval(context)
        m = results.num_point_pair_contacts()
        raw = np.empty((m, RAW_FIELDS))
        fingers = np.empty(m, np.int64)
        rows = 0
        finger_of, on_object = self._finger_of, self._object_geoms
        for n in range(m):
            info = results.point_pair_contact_info(n)
            pair = info.point_pair()
            a, b = pair.id_A, pair.id_B
            # contact_force() acts on B; nhat_BA_W points from B into A
            if a in finger_of and b in on_object:
                i, sign = finger_of[a], 1.0
            elif b in finger_of and a in on_object:
                i, sign = finger_of[b], -1.0
            else:
                continue
            row = raw[rows]
            row[0:3] = info.contact_force()
            row[3:6] = pair.nhat_BA_W
            row[6:9] = info.contact_point()
            row[9] = info.slip_speed()
            row[10] = sign
            fingers[rows] = i
            rows += 1
        return contact_reading(raw[:rows], fingers[:rows], self._k)

    def _calc_points(self, context, output):
        from drake_coop.math.fast.contact_reading import held_points

        _, points, state = self._eval(context)
        output.SetFromVector(
            held_points(points, state, context.get_discrete_state(self._held).get_value())
        )

    def _hold_points(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._held).SetFromVector(self._points.Eval(context))


def add_finger_contact_sensor(builder, world) -> FingerContactSensor:
    """Adds a :class:`FingerContactSensor` reading ``world.plant``'s contact results."""
    sensor = builder.AddSystem(FingerContactSensor(world))
    sensor.set_name("finger_contact_sensor")
    connect(
        builder,
        world.plant.get_contact_results_output_port(),
        sensor.get_input_port_contact_results(),
    )
    return sensor
