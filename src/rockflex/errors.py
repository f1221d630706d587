"""The package's own error type for bad input.

Every problem with what a user gave us (a system file, a record, an argument) is raised
as :class:`InputError`, a ``ValueError`` subclass whose text is ``"<field>: <what is
wrong>"``. The command line prints it as one line ``error: <field>: <what is wrong>``
and exits with status 2.
"""
from __future__ import annotations


class InputError(ValueError):
    """Bad input: names the offending field and says what is wrong with it."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")
