"""Borrowed views: arrays the kernel's loop reads and writes without reference counting.

A compiled function increfs every array it is passed, or takes out of a record, and
decrefs it when done — an atomic operation each, which numba prunes only in simple
control flow. In the event search (guards located by Newton steps, dozens of calls per
event) those operations took three quarters of the time. :func:`run` therefore works on
views that own nothing: their reference counting is compiled out. The caller owns the
arrays (they are the run's arguments, allocated in Python) and holds them for the whole
call, which is what makes the views safe; never borrow an array allocated inside the
kernel.
"""
from __future__ import annotations

from numba import carray, njit, types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic, overload

from .records import Buffers, Events, Inertia, Phases, Step, Workspace

__all__ = ["borrowed", "borrowed_records"]


@intrinsic
def _address_as_pointer(typingctx, address):
    """The integer ``address`` as a ``void*``."""
    sig = types.voidptr(address)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)
    return sig, codegen


def borrowed(a):
    """A view of the C-contiguous array ``a`` that holds no reference to it (compiled code
    only): valid while the caller owns ``a``."""
    raise NotImplementedError("borrowed() is for compiled code")


@overload(borrowed, jit_options={"cache": True})
def _borrowed(a):
    if not isinstance(a, types.Array) or a.layout != "C":
        raise TypingError(f"borrowed() takes a C-contiguous array, got {a}")

    def impl(a):
        return carray(_address_as_pointer(a.ctypes.data), a.shape, a.dtype)
    return impl


@njit(cache=True, forceinline=True)
def borrowed_records(phases, inertia, step, buffers):
    """Borrowed views of every array of the kernel's records (the caller's arrays)."""
    phases = Phases(borrowed(phases.lam), borrowed(phases.V), borrowed(phases.W), borrowed(phases.beta),
                    borrowed(phases.gam_rock), borrowed(phases.outputs), borrowed(phases.mo_rate_row),
                    borrowed(phases.mo_rate_beta), borrowed(phases.sizes), borrowed(phases.Z_rest),
                    borrowed(phases.Z_rock), borrowed(phases.out_ground), borrowed(phases.out_pivot))
    inertia = Inertia(borrowed(inertia.mass), borrowed(inertia.damping), borrowed(inertia.lever))
    step = Step(step.h, borrowed(step.E), borrowed(step.C0), borrowed(step.C1), borrowed(step.CC),
                borrowed(step.accel), borrowed(step.accel_ground), borrowed(step.accel_pivot),
                borrowed(step.hold), borrowed(step.damping), borrowed(step.coupled), borrowed(step.lam_max))
    ev, ws = buffers.events, buffers.workspace
    buffers = Buffers(buffers.store, buffers.energy, borrowed(buffers.series), borrowed(buffers.series_pivot),
                      Events(borrowed(ev.time), borrowed(ev.kind), borrowed(ev.pivot), borrowed(ev.state)),
                      borrowed(buffers.state), borrowed(buffers.peaks), borrowed(buffers.counts),
                      borrowed(buffers.work),
                      Workspace(borrowed(ws.y), borrowed(ws.ynew), borrowed(ws.work), borrowed(ws.zero),
                                borrowed(ws.flat), borrowed(ws.form)), buffers.start_pivot)
    return phases, inertia, step, buffers
