"""Temporal Sequence Selection: the offline library of (alpha, dh) command sequences."""

from cart.tss.library import Command, SequenceLibrary, build_library, command_key

__all__ = ["Command", "SequenceLibrary", "build_library", "command_key"]
