"""The :class:`ArmKinematics` system: the controller's arm model evaluated once per tick and
shared on an abstract port (the model itself, with its compiled fast path:
:mod:`drake_coop.systems.arm_model`; the tree it is read from:
:mod:`drake_coop.systems.drake_tree`).
"""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_

from drake_coop._moved import moved_names
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.arm_model import ArmState as _ArmState

__all__ = ["ArmKinematics", "ArmKinematics_"]


@scalar_template("ArmKinematics_", __name__)
def ArmKinematics_(T):
    class Impl(LeafSystem_[T]):
        """Evaluates the controller's arm model once per tick and shares it (abstract port).

        Every controller element reads ``arm_kinematics`` instead of calling Drake itself, so
        M, c, J and J̇q̇ are computed once per evaluation of the controller stack.

        .. pydrake_system::

            name: ArmKinematics
            input_ports:
            - arm_state
            output_ports:
            - arm_kinematics

        Ports:
            arm_state: (q [rad], q̇ [rad/s]) of the arms, papers' joint order, size 2n.
            arm_kinematics: an :class:`ArmState` (abstract value).

        Args:
            arm_model: the controller's :class:`ArmModel`.
        """

        def _construct(self, arm_model, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._source_model = arm_model
            model = arm_model.to_scalar(T)
            # float: the compiled model (one call per evaluation instead of ten Drake calls)
            self._model = model.fast() if T is float else model
            n = arm_model.n
            self._n = n
            self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
            model_value = _ArmState.placeholder(n, arm_model.dims)
            self._kinematics = self.DeclareAbstractOutputPort(
                "arm_kinematics",
                lambda: AbstractValue.Make(model_value),
                self._calc,
                prerequisites_of_calc={self.input_port_ticket(self._state.get_index())},
            )

        def get_input_port_arm_state(self):
            """(q, q̇) of the arms, size 2n."""
            return self._state

        def get_output_port_arm_kinematics(self):
            """The :class:`ArmState` (abstract)."""
            return self._kinematics

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._source_model, converter=converter)

        @property
        def model(self):
            return self._model

        @names_bad_inputs
        def _calc(self, context, output):
            x = self._state.Eval(context)
            output.set_value(self._model.evaluate(x[: self._n], x[self._n :]))

    return Impl


ArmKinematics = ArmKinematics_[None]


#: The names this module held before the split and where they are now.
_MOVED = {
    "ArmState": "drake_coop.systems.arm_model",
    "ArmModel": "drake_coop.systems.arm_model",
    "effort_limits": "drake_coop.systems.arm_model",
    "CompiledArmModel": "drake_coop.systems.arm_model",
    "frame_tree": "drake_coop.systems.drake_tree",
}


__getattr__ = moved_names(__name__, _MOVED)
