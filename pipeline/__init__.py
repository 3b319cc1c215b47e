"""SpinPhase pipeline: the spin-recovery phase method of Kapuscinski et al. (2020).

Pure core (arrays and :class:`~pipeline.params.Params` in, arrays and frozen dataclasses
out); only :mod:`pipeline.io` touches files and codecs.
"""

__version__ = "0.1.0"
