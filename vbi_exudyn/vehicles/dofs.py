"""DOF numbering of the 31-DOF vehicle and the contact-force order.

Degrees of freedom (31, DESIGN.md)
----------------------------------
Car body (y, z, roll, pitch, yaw), bogie 1 (same five), bogie 2, then wheelsets 1..4
(y, z, roll, yaw), front to rear. The longitudinal motion is prescribed (x = x0 + v t, the
same for all bodies) and the wheelset pitch (spin) is excluded, so those coordinates are
zero in the linear model. Use :func:`dof_index` (``dof_index("bogie", 1, "z")``) and
:data:`DOF_LABELS` instead of numbers.
"""
from __future__ import annotations

import numpy as np

from vbi_exudyn.errors import InputError

__all__ = ["GRAVITY", "N_DOF_VEHICLE", "MODEL_31DOF", "MODEL_SPRUNG_MASS", "BODY_KEYS",
           "DOF_LABELS", "CONTACT_LABELS", "body_key", "dof_index", "body_dof_indices",
           "contact_index", "body_kind"]


#: load of Pioneer M is 58 000 kg · 9.81 m/s² / 8).
GRAVITY = 9.81

#: Number of DOF of one 31-DOF vehicle.
N_DOF_VEHICLE = 31

#: ``model`` value of a 31-DOF vehicle data file.
MODEL_31DOF = "rail_vehicle_31dof"
#: ``model`` value of a sprung-mass benchmark vehicle data file.
MODEL_SPRUNG_MASS = "sprung_mass"

# ---------------------------------------------------------------------------------------
# DOF numbering
# ---------------------------------------------------------------------------------------

_BODY_KIND_DOFS = {
    "carbody": ("y", "z", "roll", "pitch", "yaw"),
    "bogie": ("y", "z", "roll", "pitch", "yaw"),
    "wheelset": ("y", "z", "roll", "yaw"),
}
_BODY_COUNT = {"carbody": 1, "bogie": 2, "wheelset": 4}
_DOF_ALIASES = {"phi": "roll", "theta": "pitch", "psi": "yaw"}

#: Body keys in DOF order: car body, bogies front to rear, wheelsets front to rear.
BODY_KEYS = ("carbody", "bogie1", "bogie2", "wheelset1", "wheelset2", "wheelset3", "wheelset4")


def body_kind(key: str) -> str:
    """Body kind of a key of :data:`BODY_KEYS` (``"bogie1"`` -> ``"bogie"``)."""
    return key.rstrip("0123456789")


def _build_dof_table() -> dict[tuple[str, str], int]:
    table: dict[tuple[str, str], int] = {}
    index = 0
    for key in BODY_KEYS:
        for dof in _BODY_KIND_DOFS[body_kind(key)]:
            table[(key, dof)] = index
            index += 1
    assert index == N_DOF_VEHICLE
    return table


_DOF_TABLE = _build_dof_table()

#: Labels of the 31 DOF, e.g. ``"carbody.y"``, ``"bogie1.pitch"``, ``"wheelset4.yaw"``.
DOF_LABELS = tuple(f"{key}.{dof}" for (key, dof) in _DOF_TABLE)


def body_key(kind: str, number: int | None = None) -> str:
    """Return the body key (``"carbody"``, ``"bogie1"``, ..., ``"wheelset4"``).

    Parameters
    ----------
    kind : {"carbody", "bogie", "wheelset"}
        Body kind.
    number : int or None
        Bogie 1..2 or wheelset 1..4, counted from the front; ``None`` (or 1) for the car
        body.

    Raises
    ------
    InputError
        If the kind or the number is not valid.
    """
    if kind not in _BODY_KIND_DOFS:
        raise InputError(f"kind: must be one of {tuple(_BODY_KIND_DOFS)}, got {kind!r}")
    if kind == "carbody":
        if number not in (None, 1):
            raise InputError(f"number: the car body has no number other than 1, got {number!r}")
        return "carbody"
    count = _BODY_COUNT[kind]
    if isinstance(number, bool) or not isinstance(number, (int, np.integer)) \
            or not 1 <= number <= count:
        raise InputError(f"number: {kind} number must be an integer in 1..{count}, got {number!r}")
    return f"{kind}{int(number)}"


def dof_index(kind: str, number: int | None, dof: str) -> int:
    """Index of one DOF in the 31-DOF vehicle vector.

    Parameters
    ----------
    kind : {"carbody", "bogie", "wheelset"}
        Body kind.
    number : int or None
        Bogie 1..2 / wheelset 1..4 (front to rear); ``None`` for the car body.
    dof : {"y", "z", "roll", "pitch", "yaw"}
        The coordinate (``"phi"``, ``"theta"``, ``"psi"`` are accepted as aliases). A
        wheelset has no ``"pitch"``.

    Returns
    -------
    int
        Index in 0..30.

    Examples
    --------
    >>> dof_index("bogie", 1, "z")
    6
    """
    key = body_key(kind, number)
    name = _DOF_ALIASES.get(dof, dof)
    try:
        return _DOF_TABLE[(key, name)]
    except KeyError:
        raise InputError(f"dof: {key} has DOFs {_BODY_KIND_DOFS[kind]}, got {dof!r}") from None


def body_dof_indices(key: str) -> dict[str, int]:
    """DOF indices of one body, ``{"y": i, "z": j, ...}``, for a key of :data:`BODY_KEYS`."""
    if key not in BODY_KEYS:
        raise InputError(f"key: must be one of {BODY_KEYS}, got {key!r}")
    return {dof: _DOF_TABLE[(key, dof)] for dof in _BODY_KIND_DOFS[body_kind(key)]}


#: Contact force labels in the column order of :func:`contact_matrix`: the 8 normal forces
#: (wheelset 1 left, wheelset 1 right, ..., wheelset 4 right), then the 4 lateral forces.
CONTACT_LABELS = tuple(
    [f"wheelset{i}.normal_{side}" for i in range(1, 5) for side in ("left", "right")]
    + [f"wheelset{i}.lateral" for i in range(1, 5)]
)


def contact_index(wheelset: int, kind: str) -> int:
    """Column of :func:`contact_matrix` (and index of λ) for one contact force.

    Parameters
    ----------
    wheelset : int
        Wheelset number 1..4 (front to rear).
    kind : {"left", "right", "lateral"}
        Normal force at the left (+y) or right rail, or the lateral force.
    """
    body_key("wheelset", wheelset)
    if kind == "left":
        return 2 * (wheelset - 1)
    if kind == "right":
        return 2 * (wheelset - 1) + 1
    if kind == "lateral":
        return 8 + (wheelset - 1)
    raise InputError(f"kind: must be 'left', 'right' or 'lateral', got {kind!r}")
