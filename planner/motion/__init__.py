"""The behavior manager (paper §2.2.3): behavior messages, behavior modules, OMPL motion planning.

Public entry points (imported from their modules so that ``import stamp.planner.motion`` stays light):

- :func:`stamp.planner.motion.message.build_message` (primitive, args, constraints, WorldView) -> BehaviorMessage
- :func:`stamp.sim.perception.world_view` (World) -> WorldView, the plain perception data a message needs
- :class:`stamp.planner.motion.manager.BehaviorManager` ``.plan(msg) -> MotionResult`` and ``.execute(result) -> ExecResult``
- :mod:`stamp.planner.app.bench_motion` for ``stamp bench motion``
"""
