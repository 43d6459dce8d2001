"""The one exception type for bad user input.

Anything a user can get wrong (a file, an entry, a value, a unit) raises :class:`InputError` with a message that
names the place and the rule. The command line prints that message and exits with status 2; the Python API lets
it propagate as an ordinary ``ValueError``.
"""

__all__ = ["InputError"]


class InputError(ValueError):
    """Bad input: the message names the file or entry, the value and the rule it breaks."""
