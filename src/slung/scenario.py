"""Old import path of the scenario schema, kept working: use :mod:`slung.scenarios`."""

from slung.scenarios.schema import *  # noqa: F403
from slung.scenarios.schema import __all__  # noqa: F401
