"""The exceptions of ppfc_rs: every Rust error becomes one of these, with the same message.

``Error`` is the base of all. Bad input (``InvalidInput`` and its subclasses) is also a
``ValueError``; a failed experiment is also a ``RuntimeError``, so ``except ValueError`` works.
A failed solve is not an exception: it is the ``status`` of the ``SolveResult``.
"""


class Error(Exception):
    """The base class of every error of ppfc_rs."""


class InvalidInput(Error, ValueError):
    """Bad input: a wrong dimension, a non-finite number, an empty interval, an unknown name."""


class InvalidType(InvalidInput, TypeError):
    """An argument, or a callback's result, of the wrong type: strings, booleans or objects where
    numbers are expected (they are never converted). Also a ``TypeError``."""


class ConfigError(InvalidInput):
    """An invalid scenario, parameter or setting (the message names the field)."""


class PathError(InvalidInput):
    """An invalid desired path or path file (the message names the point or the line)."""


class RobotError(InvalidInput):
    """A robot that cannot be used: an unreadable URDF, a missing link, bad limits."""


class ExperimentError(Error, RuntimeError):
    """The simulated experiment could not be built or evaluated (e.g. a failed registration)."""
