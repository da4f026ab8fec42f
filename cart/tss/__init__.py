"""Temporal Sequence Selection: the offline library of (alpha, dh) command sequences."""

from cart.tss.library import Command, SequenceLibrary, applied_command, applied_commands, build_library, command_key

__all__ = ["Command", "SequenceLibrary", "applied_command", "applied_commands", "build_library", "command_key"]
