"""Gaits: classical phase vectors, the ``gait.json`` record, gait search and foot contacts.

Leg order everywhere is the paper's i = 1..4: FL, FR, HL, HR. This module holds the light
pieces (no simulation); :mod:`cpgquad.gaits.search` (PSO over the phases),
:mod:`cpgquad.gaits.contacts` (stance/swing traces), :mod:`cpgquad.gaits.probe` (the learned
gait's probes during training, and the gait a run keeps) and :mod:`cpgquad.gaits.experiment`
(what ``cpgquad-gaits`` runs) step the env.
"""

from cpgquad.gaits.classical import CLASSICAL_GAITS, PHASE_NAMES, classical_gait
from cpgquad.gaits.record import GAIT_FILE_FORMAT, GaitRecord, steady_cycle
from cpgquad.morphology import LEG_NAMES

__all__ = [
    "CLASSICAL_GAITS",
    "GAIT_FILE_FORMAT",
    "LEG_NAMES",
    "PHASE_NAMES",
    "GaitRecord",
    "classical_gait",
    "steady_cycle",
]
