"""Watching a run: the live browser viewer (tree and 3D scene), the replay of execution logs and
the terminal view.

``live`` (the observer fed by ``run_tree`` and the live page), ``stream`` (the coalescing hub),
``server`` (the page, its assets and the stream, on loopback), ``scene_drawer`` and
``meshcat_process``/``meshcat_bridge`` (the 3D scene in meshcat), ``replay`` (``delta-bt view``),
``tui`` (``delta-bt run --tui``), ``commands``/``options`` (the command line). The snapshot
messages themselves come from :mod:`delta_bt.bt.snapshot`; nothing outside this package imports it.
"""
