"""The ``[output]`` table of a scenario: deck points by (x, y) and section forces of chosen
elements, recorded as histories in the result and as peaks in the summary.

Format (documented with the other tables in :mod:`vbi_exudyn.studies.schema`)::

    [output]
    static_correction = true    # member forces of a modal solver get the static
                                #   correction of the truncated modes       [true]
                                #   (vbi_exudyn.solvers.common.member_force_terms)
    result_dtype = "float64"    # results.h5 of the run stores its time histories as
                                #   "float64" or "float32" (about 7 digits, half the
                                #   size; time itself stays float64)      ["float64"]
    result_decimate = 1         # ... keeping every n-th time step, [::n] from step 0
                                #   (>= 1; summary.json and fig3 use every step)    [1]
                                #   vbi_exudyn.results.file.ResultStorage; the file
                                #   records both (storage_dtype, storage_decimate).
                                #   vbi sweep stores by its own [sweep] result_dtype
                                #   and result_decimate instead

    [[output.point]]            # a deck point (any number of them)
    name = "quarter"            # required: letters, digits, "_"; the result's points are
                                #   "<name>_<dof>", after the bridge's own midspan points
    x = 35.0                    # required: along the deck [m], the FE model's X (the
                                #   track coordinate; the deck spans its rails' x range)
    y = 0.0                     # across [m], the model's Y             [0.0]; a beam
                                #   bridge is one line: y must be 0
    dofs = ["uz", "uy"]         # of "ux" "uy" "uz" "rx" "ry" "rz"        [["uz"]]

    [[output.member]]           # a section of an element (any number of them)
    name = "girder_mid"         # required: as for points; results "<name>_<force>"
    group = "girders"           # required: the FE element group (a beam file's beam:
                                #   "girder"; the arch: "girders", "stringers",
                                #   "crossbeams", "ribs", "suspenders", ...)
    x = 70.0                    # the section at X [m]: the group's element that spans
    y = -5.0                    #   x whose midpoint is nearest (x, y) [y: 0.0];
                                #   trusses (hangers): the element nearest (x, y)
    element = 12                # or: the element's 0-based index within the group ...
    at = 0.5                    #   ... and the position along it, 0 = end i, 1 = end j
                                #   [0.5]; give x or element, not both
    forces = ["My", "Vz"]       # of "N" "Vy" "Vz" "T" "My" "Mz" (beams; local axes,
                                #   positive-face convention of bridge_fem.member_forces:
                                #   a sagging girder moment is My < 0) or "N" (trusses,
                                #   tension > 0)          [beams ["My", "Vz"]; trusses ["N"]]

Points snap to the nearest deck node (the node's position is what the point reports);
sections are exact positions along their element. Both need the FE mesh: a ``type =
"modal"`` bridge has neither (its file's ``points`` are its outputs), and ``[output]``
points or members are refused with it. The member forces are those of the train (and the
wind) on the unloaded bridge: add the dead-load effects of your static analysis.

The two storage keys need no FE mesh (they are allowed with a ``type = "modal"`` bridge).

Errors are one line naming the file, the table entry and the key; entries are checked
against the FE model before the modal analysis (:func:`locate_outputs`).
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from bridge_fem.errors import FEModelError
from bridge_fem.member_forces import SECTION_COMPONENTS, element_at
from bridge_fem.model import DOF_NAMES, FEModel
from vbi_exudyn._util.checks import check_choice, check_integer, check_keys, check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import BridgePoint, MemberOutput, VBIProblem, member_output
from vbi_exudyn.results.file import ResultStorage

__all__ = ["PointSpec", "MemberSpec", "OutputSpec", "parse_outputs", "LocatedOutputs",
           "locate_outputs", "problem_outputs"]

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
#: the values of ``[output] result_dtype``
_RESULT_DTYPES = ("float64", "float32")


@dataclass(frozen=True)
class PointSpec:
    """One ``[[output.point]]``: a deck point at (x, y) [m] and its DOFs."""

    name: str
    x: float
    y: float = 0.0
    dofs: tuple[str, ...] = ("uz",)


@dataclass(frozen=True)
class MemberSpec:
    """One ``[[output.member]]``: an element of ``group`` at (x, y) [m] or by index
    (``element``, position ``at``), and its section forces."""

    name: str
    group: str
    forces: tuple[str, ...] | None = None
    x: float | None = None
    y: float = 0.0
    element: int | None = None
    at: float = 0.5


@dataclass(frozen=True)
class OutputSpec:
    """The ``[output]`` table (module docstring)."""

    points: tuple[PointSpec, ...] = ()
    members: tuple[MemberSpec, ...] = ()
    static_correction: bool = True
    #: how the run's results.h5 stores its time histories (``result_dtype``,
    #: ``result_decimate``)
    storage: ResultStorage = ResultStorage()

    @property
    def empty(self) -> bool:
        return not self.points and not self.members


def _name(entry: Mapping[str, Any], where: str) -> str:
    name = entry["name"]
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise InputError(f"{where} name: must start with a letter and hold only letters, "
                         f"digits and '_', got {name!r}")
    return name


def _names(value: Any, allowed: tuple[str, ...], where: str) -> tuple[str, ...]:
    if (not isinstance(value, list) or not value
            or not all(isinstance(v, str) for v in value)):
        raise InputError(f"{where}: must be a non-empty list of names of {list(allowed)}, "
                         f"got {value!r}")
    bad = [v for v in value if v not in allowed]
    if bad:
        raise InputError(f"{where}: {bad[0]!r} is not one of {list(allowed)}")
    if len(set(value)) != len(value):
        raise InputError(f"{where}: {value!r} names one twice")
    return tuple(value)


def _at_key(at: str, key: str) -> str:
    return f"{at} {key}"


def _entries(table: Mapping[str, Any], key: str, where: str) -> list[dict[str, Any]]:
    entries = table.get(key, [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise InputError(f"{where}: [[output.{key}]]: must be an array of tables "
                         f"(write [[output.{key}]] above each entry)")
    return entries


def parse_outputs(table: Any, where: str) -> OutputSpec:
    """The ``[output]`` table of scenario ``where`` (the file name) as an
    :class:`OutputSpec`; each problem one :class:`InputError` line."""
    if not isinstance(table, dict):
        raise InputError(f"{where}: [output]: must be a table")
    check_keys(table, (), ("point", "member", "static_correction", "result_dtype",
                           "result_decimate"),
               lambda key: f"{where}: [output] {key}")
    correction = table.get("static_correction", True)
    if not isinstance(correction, bool):
        raise InputError(f"{where}: [output] static_correction: must be true or false, "
                         f"got {correction!r}")
    storage = ResultStorage(
        check_choice(table.get("result_dtype", "float64"), _RESULT_DTYPES,
                     f"{where}: [output] result_dtype"),
        check_integer(table.get("result_decimate", 1), f"{where}: [output] result_decimate",
                      1))
    points = []
    for k, entry in enumerate(_entries(table, "point", where)):
        at = f"{where}: [[output.point]] {k + 1}"
        check_keys(entry, ("name", "x"), ("y", "dofs"), partial(_at_key, at))
        name = _name(entry, at)
        points.append(PointSpec(
            name, check_number(entry["x"], "finite", f"{at} ({name}) x"),
            check_number(entry.get("y", 0.0), "finite", f"{at} ({name}) y"),
            _names(entry.get("dofs", ["uz"]), DOF_NAMES, f"{at} ({name}) dofs")))
    members = []
    for k, entry in enumerate(_entries(table, "member", where)):
        at = f"{where}: [[output.member]] {k + 1}"
        check_keys(entry, ("name", "group"), ("x", "y", "element", "at", "forces"),
                   partial(_at_key, at))
        name = _name(entry, at)
        at = f"{at} ({name})"
        group = entry["group"]
        if not isinstance(group, str) or not group:
            raise InputError(f"{at} group: must be an element group name, got {group!r}")
        if ("x" in entry) == ("element" in entry):
            raise InputError(f"{at} x: give the section by x (and y) or by element (and "
                             "at), one of the two")
        for key in ("y",) if "element" in entry else ("at",):
            if key in entry:
                raise InputError(f"{at} {key}: only with " + (
                    "x" if key == "y" else "element") + "; remove it")
        at_value = check_number(entry.get("at", 0.5), "nonnegative", f"{at} at")
        if at_value > 1.0:
            raise InputError(f"{at} at: must be in [0, 1] (0 = end i, 1 = end j), got "
                             f"{at_value:g}")
        members.append(MemberSpec(
            name, group,
            _names(entry["forces"], SECTION_COMPONENTS, f"{at} forces")
            if "forces" in entry else None,
            check_number(entry["x"], "finite", f"{at} x") if "x" in entry else None,
            check_number(entry.get("y", 0.0), "finite", f"{at} y"),
            check_integer(entry["element"], f"{at} element", 0) if "element" in entry
            else None, at_value))
    for kind, entries in (("point", points), ("member", members)):
        names = [e.name for e in entries]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise InputError(f"{where}: [[output.{kind}]]: the name {twice[0]!r} is given "
                             "twice")
    return OutputSpec(tuple(points), tuple(members), correction, storage)


@dataclass(frozen=True)
class LocatedOutputs:
    """The ``[output]`` entries found in the FE model (:func:`locate_outputs`).

    Attributes
    ----------
    points : tuple of BridgePoint
        Deck points (nearest deck node), named ``<name>_<dof>``.
    point_positions : tuple of (float, float, float)
        The node used for each entry of ``spec.points`` [m].
    members : tuple of (name, group, element, xi, component)
        One row per section force, named ``<name>_<force>``.
    static_correction : bool
    """

    points: tuple[BridgePoint, ...]
    point_positions: tuple[tuple[float, float, float], ...]
    members: tuple[tuple[str, str, int, float, str], ...]
    static_correction: bool


def locate_outputs(spec: OutputSpec, model: FEModel, deck_nodes: np.ndarray,
                   line: bool, where: str) -> LocatedOutputs:
    """The points and sections of ``spec`` in ``model`` (cheap: before the modal analysis).

    Parameters
    ----------
    deck_nodes : int array
        The deck's nodes (the points snap to the nearest in plan).
    line : bool
        The deck is one line (a beam bridge): ``y`` must be 0.
    where : str
        The scenario file, for messages.
    """
    deck = np.asarray(deck_nodes, dtype=np.int64).ravel()
    xy = model.nodes[deck, :2]
    x_lo, x_hi = float(xy[:, 0].min()), float(xy[:, 0].max())
    y_lo, y_hi = float(xy[:, 1].min()), float(xy[:, 1].max())
    tol = 1e-6 * max(1.0, x_hi - x_lo)
    points, positions = [], []
    for k, p in enumerate(spec.points):
        at = f"{where}: [[output.point]] {k + 1} ({p.name})"
        if not x_lo - tol <= p.x <= x_hi + tol:
            raise InputError(f"{at} x: {p.x:g} m is off the deck (x = {x_lo:g}..{x_hi:g} m)")
        if line and abs(p.y) > tol:
            raise InputError(f"{at} y: a beam bridge is one line, y must be 0 (got "
                             f"{p.y:g} m)")
        if not line and not y_lo - tol <= p.y <= y_hi + tol:
            raise InputError(f"{at} y: {p.y:g} m is off the deck (y = {y_lo:g}..{y_hi:g} m)")
        node = int(deck[np.argmin(np.hypot(xy[:, 0] - p.x, xy[:, 1] - p.y))])
        px, py, pz = (float(c) for c in model.nodes[node])
        positions.append((px, py, pz))
        points += [BridgePoint(f"{p.name}_{dof}", node, dof) for dof in p.dofs]
    members = []
    groups = {g.name: g for g in model.groups}
    for k, m in enumerate(spec.members):
        at = f"{where}: [[output.member]] {k + 1} ({m.name})"
        group = groups.get(m.group)
        if group is None or group.kind not in ("beam", "truss"):
            have = [g.name for g in model.groups if g.kind in ("beam", "truss")]
            raise InputError(f"{at} group: no beam or truss group {m.group!r}; the model "
                             f"has {have}")
        allowed = ("N",) if group.kind == "truss" else SECTION_COMPONENTS
        forces = m.forces or (("N",) if group.kind == "truss" else ("My", "Vz"))
        bad = [f for f in forces if f not in allowed]
        if bad:
            raise InputError(f"{at} forces: {bad[0]!r}: group {m.group!r} holds "
                             f"{group.kind} elements, which have {list(allowed)}")
        if m.element is not None:
            if m.element >= group.n_elements:
                raise InputError(f"{at} element: {m.element} is not in group {m.group!r} "
                                 f"(it has {group.n_elements} elements, 0-based)")
            element, xi = m.element, m.at
        else:
            assert m.x is not None  # parse_outputs requires x or element
            try:
                element, xi = element_at(model, group, m.x, m.y)
            except FEModelError as exc:
                raise InputError(f"{at} x: {exc}") from None
        members += [(f"{m.name}_{f}", m.group, element, xi, f) for f in forces]
    return LocatedOutputs(tuple(points), tuple(positions), tuple(members),
                          spec.static_correction)


def problem_outputs(located: LocatedOutputs, problem: VBIProblem
                    ) -> dict[str, Any]:
    """The :class:`~vbi_exudyn.problem.VBIProblem` fields of the located outputs (for
    :func:`dataclasses.replace`): the scenario's points after the problem's own, the
    member outputs and the static-correction switch."""
    members: tuple[MemberOutput, ...] = tuple(
        member_output(problem, name, group, element, xi, force)
        for name, group, element, xi, force in located.members)
    return dict(bridge_points=problem.bridge_points + located.points,
                member_outputs=members,
                member_static_correction=located.static_correction)
