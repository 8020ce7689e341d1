"""The kernel state in a serialized FMU state, of either packaging of the gear-set FMU."""

from __future__ import annotations


def kernel_state(saved: bytes) -> list[float]:
    """[q, q', phi] at the communication time in a state serialized by the pythonfmu FMU (JSON)
    or by the native FMU (gearset_native.image's format); [] before initialisation."""
    from gearset_native.image import STATE_MAGIC, state_kernel_state

    if bytes(saved[: len(STATE_MAGIC)]) == STATE_MAGIC:
        return state_kernel_state(bytes(saved))
    from gearset_fmu.cosim import saved_kernel_state

    return saved_kernel_state(bytes(saved))
