"""pgmreg: a discrete graphical-model engine (pgmreg.pgm) and motion-capture marker
registration on a mesh (pgmreg.registration), bound from the C++ libraries."""

import sys as _sys

from ._pgmreg import pgm, registration

# So that `import pgmreg.pgm` and `from pgmreg.pgm import Factor` work like real submodules.
_sys.modules[__name__ + ".pgm"] = pgm
_sys.modules[__name__ + ".registration"] = registration

__all__ = ["pgm", "registration"]
