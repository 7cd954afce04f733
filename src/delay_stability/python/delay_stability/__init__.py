"""delay_stability: rightmost characteristic roots, stability charts, D-subdivision boundaries and
delay margins of linear(ised) systems with several discrete delays,

    x'(t) = A0 x(t) + sum_k A_k x(t - tau_k),

on numpy arrays or from system files (YAML; the format is in the package README).

    >>> import numpy as np, delay_stability as ds
    >>> r = ds.rightmost_roots(np.array([[-1.0]]), [(np.array([[-2.0]]), 1.0)], count=4)
    >>> s = ds.load_system(ds.system_path("neural_network.yaml"))
    >>> s.roots(a21=0.8)["max_re"]
"""
import os

from delay_stability._delay_stability import (System, SystemFileError,  # noqa: F401
                                              load_system, rightmost_roots)


def system_path(name):
    """The path of an example system file of the package (its systems/ folder), from the
    source tree or the install space."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, "..", "..", "systems", name)]  # source tree: python/..
    try:
        import rospkg

        candidates.insert(0, os.path.join(rospkg.RosPack().get_path("delay_stability"), "systems",
                                          name))
    except Exception:
        pass
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    raise FileNotFoundError("no system file %s in %s" % (name, ", ".join(candidates)))
