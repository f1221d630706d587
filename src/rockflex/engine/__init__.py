"""The numerics: the one event-driven integrator (a numba kernel) that advances a
:class:`~rockflex.model.hybrid.HybridSystem` exactly between events and locates guards.

One concept per module: :mod:`.kernel` the loop (:func:`~rockflex.engine.kernel.run`),
:mod:`.propagation` the exact solution of a phase, :mod:`.guards` guard values and their
crossings, :mod:`.resets` the resets at events, :mod:`.energy` the energy balance,
:mod:`.coefficients` the nominal step (numpy), :mod:`.records` the typed records,
:mod:`.events` the named constants, :mod:`.batch` many records in one compiled call,
:mod:`.shared` the rest phase's motion once for the systems that share it. Imports
``model`` and the core only.

numba caches each compiled function keyed on its own source file only: the cached
``kernel.run`` holds the code of every engine module it calls, so after editing
another engine module (or a constant of :mod:`rockflex.model.hybrid` it reads) delete
the stale cache (``find src -name '*.nb[ic]' -delete``).
"""
from .coefficients import nominal_step as nominal_step
from .events import MESSAGES as MESSAGES
from .events import EventKind as EventKind
from .events import Guard as Guard
from .events import Status as Status
from .kernel import run as run
from .records import Buffers as Buffers
from .records import Contact as Contact
from .records import Inertia as Inertia
from .records import Outcome as Outcome
from .records import Step as Step
from .records import contact_record as contact_record
from .records import empty_buffers as empty_buffers
from .records import inertia_record as inertia_record

__all__ = ["run", "nominal_step", "contact_record", "inertia_record", "empty_buffers", "Buffers", "Contact",
           "Inertia", "Outcome", "Step", "Guard", "EventKind", "Status", "MESSAGES"]
