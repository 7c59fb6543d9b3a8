"""pebbledem: an open, fast 2D bonded-particle DEM for rock cutting.

The engine is compiled Rust (``pebbledem._core``); this package is the
Python workflow on top of it::

    import numpy as np
    import pebbledem as pd

    sim = pd.Simulation(positions, radii, np.zeros(len(radii), dtype=int), [pd.preset("sandstone")])
    sim.install_bonds(1e-5)
    sim.add_wall((0, 0), (0.05, 0), velocity=(0, 0.05))
    sim.run(10_000)
    print(sim.breaks())

Units are SI everywhere (m, kg, s, N, Pa, rad).
"""

from ._core import InputError, NonFiniteError, PebbledemError, TimeStepError, __version__
from .engine import Simulation
from .materials import PRESETS, Material, load_toml, preset, resolve

__all__ = [
    "Simulation",
    "Material",
    "PRESETS",
    "preset",
    "resolve",
    "load_toml",
    "PebbledemError",
    "InputError",
    "TimeStepError",
    "NonFiniteError",
    "__version__",
]
