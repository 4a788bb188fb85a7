# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""celestim: exact synthetic images of celestial bodies, with labels, noise, post-processing,
validation, SPICE look-ups and the closed-loop client (docs/python.md).

    import celestim
    job = celestim.demo_job()
    frame = celestim.Renderer(job).render(0)
    print(frame.stats, frame.image.shape, frame.image.dtype)
"""
from ._celestim import *  # noqa: F401,F403
import sys as _sys

from ._celestim import __version__, spice  # noqa: F401

# `import celestim.spice` finds the extension's submodule.
_sys.modules[__name__ + ".spice"] = spice
