"""The base of prv's result objects: built from the CLI's JSON, giving it back with ``to_dict()``,
picklable through that dictionary."""

from __future__ import annotations

import copy
import json
from typing import Any, Callable, Dict, Tuple, Type, TypeVar

R = TypeVar("R", bound="Result")


class Result:
    """A result of prv. ``to_dict()`` is the JSON that the matching ``prv`` command prints with
    ``--format json`` (numbers to the last bit); pickling goes through it."""

    _raw: Dict[str, Any]

    @classmethod
    def from_dict(cls: Type[R], data: Dict[str, Any]) -> R:
        """Builds the result from its dictionary (``to_dict()`` of an equal result)."""
        raise NotImplementedError

    def to_dict(self) -> Dict[str, Any]:
        """The result as the CLI's JSON (a fresh copy)."""
        return copy.deepcopy(self._raw)

    def to_json(self) -> str:
        """``to_dict()`` as JSON text."""
        return json.dumps(self._raw)

    def __reduce__(self) -> Tuple[Callable[[Dict[str, Any]], Any], Tuple[Dict[str, Any]]]:
        return (type(self).from_dict, (self.to_dict(),))

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and self._raw == getattr(other, "_raw", None)

    def __hash__(self) -> int:
        return hash(json.dumps(self._raw, sort_keys=True))


def loads(text: str) -> Any:
    """Parses the JSON text of the native module."""
    return json.loads(text)
