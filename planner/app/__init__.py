"""The application layer: the ``stamp`` CLI and its commands, the benches, the runtime wiring
(the real modules behind the state machine's ports), the scenario runner and the metrics.

Nothing outside this package (and the tests) imports it.
"""
