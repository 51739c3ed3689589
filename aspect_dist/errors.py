"""The project's exception hierarchy.

Every error a user can cause is an :class:`AspectDistError`; the command line prints its message
on one line and exits with status 2.  Subclasses say which stage refused the input.
"""


class AspectDistError(Exception):
    """Base class of every error raised on purpose by aspect-dist."""


class InvalidInputError(AspectDistError, ValueError):
    """An argument is malformed: the message names the argument and what is wrong with it."""


class SystemFormatError(InvalidInputError):
    """A polynomial system (expression, string or PHCpack file) cannot be read or is invalid."""


class SolveError(AspectDistError):
    """The solver could not complete a request (for example a backend failure)."""
