"""Temporal Sequence Selection: the offline library of (alpha, dh) command sequences."""

from cart.tss.library import SequenceLibrary, build_library

__all__ = ["SequenceLibrary", "build_library"]
