"""delta-bt: the DeLTa method as a py_trees behavior-tree task executive.

Layers (dependencies point one way): ``geometry``/``types`` <- ``world`` <- ``planning``,
``perception``, ``motion``, ``skills`` <- ``bt`` <- ``viz``, ``eval``, ``cli``.
"""

__version__ = "0.1.0"
