"""Exceptions of the swayid package.

Bad input raises :class:`InputError`, a :class:`ValueError` that names the
offending field as the HTTP API names it (``subject.mass_kg``,
``cycle_samples``, ``fixed.Kx``) and says whether the input could not be read
(``kind == "malformed"``, HTTP 400) or was read but cannot be used
(``kind == "invalid"``, HTTP 422). Errors of the HTTP service arrive as
:class:`ApiError` (problem+json: status, field, detail); the 400 and 422 ones
are also :class:`InputError`.
"""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Bad input: ``field`` names it, ``message`` says what is wrong and
    what is allowed, ``kind`` is ``"malformed"`` or ``"invalid"``."""

    def __init__(self, message: str, field: str | None = None, kind: str = "invalid") -> None:
        super().__init__(message)
        self.message = message
        self.field = field
        self.kind = kind

    @property
    def status(self) -> int:
        """The HTTP status the service answers this input with (400 or 422)."""
        return 400 if self.kind == "malformed" else 422


class ApiError(Exception):
    """An error response of the swayid service (RFC 9457 problem+json)."""

    def __init__(
        self,
        status: int,
        detail: str,
        field: str | None = None,
        type: str | None = None,
        title: str | None = None,
        body: Any = None,
    ) -> None:
        super().__init__(f"HTTP {status}: {detail}")
        self.status = status
        self.detail = detail
        self.field = field
        self.type = type
        self.title = title
        self.body = body


class ApiInputError(ApiError, InputError):
    """A 400 or 422 answer: the request's input was at fault (``field``)."""

    def __init__(self, status: int, detail: str, field: str | None = None, **rest: Any) -> None:
        ApiError.__init__(self, status, detail, field, **rest)
        self.message = detail
        self.kind = "malformed" if status == 400 else "invalid"

    @property  # type: ignore[override]
    def status(self) -> int:
        return self._status

    @status.setter
    def status(self, value: int) -> None:
        self._status = value
