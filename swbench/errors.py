"""Exceptions of swbench: every one carries a one-line message naming the bad value.

Library code raises these; only ``swbench.cli`` turns them into exit codes
(2 = bad input, 1 = a gate or a run failed).
"""


class SwbenchError(Exception):
    """Base class of every error swbench raises on purpose."""


class InputError(SwbenchError, ValueError):
    """A value given by the user (or a caller) is out of its valid range or unknown."""


class SpecError(InputError):
    """A matrix spec, rules file or other input file cannot be read or is malformed."""


class GateFailure(SwbenchError):
    """At least one accuracy gate failed."""
