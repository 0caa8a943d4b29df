"""User brain modes written in Python.

A mode competes for control by its ``priority`` with the built-in modes random_walk (0),
track_food (10) and avoid_obstacle (20); at each control tick the highest-priority mode
that wants control steers. Subclass :class:`BrainMode` and add it to a millipede ``m``
(a :class:`millipede.Millipede` with a brain) with ``m.add_brain_mode(mode)``::

    class FleePredator(mp.BrainMode):
        name, priority = "flee_predator", 15
        def wants_control(self, p):
            return predator_near()
        def control(self, p, brain):
            brain.set_objective_turn(math.pi)   # turn round

    m = world.add_millipede(brain=True)
    m.add_brain_mode(FleePredator())

The step runs without the GIL and takes it to call a Python mode: a Python mode costs a
Python call per control tick (WorldParams.control_period), not per physics step. Its own
state is not part of World.get_state, and a world with a Python mode has no spec
(World.to_spec raises: the mode is code; add it again after loading).
"""

from __future__ import annotations


class BrainMode:
    """Base class of user brain modes: set ``name`` (str) and ``priority`` (int, higher wins)
    and override :meth:`wants_control` and :meth:`control`."""

    name: str = "user_mode"
    priority: int = 15

    def wants_control(self, perception) -> bool:
        """Whether this mode wants control at this tick, given a millipede.Perception."""
        return False

    def control(self, perception, brain) -> None:
        """Steers while in control: call ``brain.set_objective_turn(angle)`` [rad, + = left,
        relative to the heading now]; ``brain.uniform()`` draws from the world's stream."""
