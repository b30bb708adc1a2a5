# SPDX-License-Identifier: MIT
"""Fixes for the Blender this add-on is written for, applied only while it is enabled.

Debian's Blender 3.4 ships the glTF importer 3.4.50, which still uses `numpy.bool`; Debian's
numpy 1.24 removed that alias, so File > Import > glTF fails half-way (`module 'numpy' has
no attribute 'bool'`, a half-imported hierarchy left behind; KhronosGroup/glTF-Blender-IO#1844,
fixed in Blender 3.5). The documented workaround is `numpy.bool = bool`: the add-on sets it when
numpy lacks it (never replacing a numpy.bool that exists) and removes it again when it is
disabled, if it is still the one it set.
"""

import numpy

_set_numpy_bool = False


def numpy_bool_shimmed():
    """Whether this add-on supplied numpy.bool (it was missing)."""
    return _set_numpy_bool


def register():
    global _set_numpy_bool
    if not hasattr(numpy, "bool"):
        numpy.bool = bool
        _set_numpy_bool = True
        print(
            "Point Animation: numpy has no 'bool' (numpy >= 1.24); set numpy.bool = bool for "
            "Blender 3.4's glTF importer while the add-on is enabled"
        )


def unregister():
    global _set_numpy_bool
    if _set_numpy_bool and getattr(numpy, "__dict__", {}).get("bool") is bool:
        del numpy.bool
    _set_numpy_bool = False
