"""meshcat, imported once for the viewer: meshcat 0.3.2 imports pyzmq's deprecated
``zmq.eventloop.ioloop`` (a harmless DeprecationWarning, not ours to fix)."""

import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as geometry

__all__ = ["geometry", "meshcat"]
