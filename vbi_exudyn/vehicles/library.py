"""The vehicle library (``vbi_exudyn/data/vehicles``) and vehicle data files.
"""
from __future__ import annotations

from dataclasses import MISSING, fields
from importlib import resources
from pathlib import Path

from vbi_exudyn._util.checks import check_keys
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.datafile import file_prefix, read_toml
from vbi_exudyn.vehicles.dofs import MODEL_31DOF, MODEL_SPRUNG_MASS
from vbi_exudyn.vehicles.parameters import SprungMassParameters, VehicleParameters

__all__ = ["library_vehicle_names", "library_vehicle_path", "load_vehicle",
           "load_vehicle_parameters", "load_sprung_mass"]


_LIBRARY_PACKAGE = "vbi_exudyn"
_LIBRARY_FOLDER = ("data", "vehicles")


def _library_dir() -> Path:
    return Path(str(resources.files(_LIBRARY_PACKAGE).joinpath(*_LIBRARY_FOLDER)))


def library_vehicle_names() -> tuple[str, ...]:
    """Names of the vehicles shipped in ``vbi_exudyn/data/vehicles`` (sorted)."""
    return tuple(sorted(p.stem for p in _library_dir().glob("*.toml")))


def library_vehicle_path(name: str) -> Path:
    """Path of a library vehicle file.

    Raises
    ------
    InputError
        ``"vehicle: unknown vehicle 'x' (available: ...)"`` for an unknown name.
    """
    names = library_vehicle_names()
    if not isinstance(name, str) or name not in names:
        raise InputError(f"vehicle: unknown vehicle {name!r} (available: {', '.join(names)})")
    return _library_dir() / f"{name}.toml"


def _resolve(name_or_path: str | Path) -> Path:
    if isinstance(name_or_path, Path) or str(name_or_path).endswith(".toml") \
            or "/" in str(name_or_path) or "\\" in str(name_or_path):
        return Path(name_or_path)
    return library_vehicle_path(str(name_or_path))


def _required_optional(cls: type) -> tuple[list[str], list[str]]:
    required, optional = [], []
    for f in fields(cls):
        if f.name in ("name", "description"):
            optional.append(f.name)
        elif f.default is MISSING:
            required.append(f.name)
        else:
            optional.append(f.name)
    return required, optional


def load_vehicle(name_or_path: str | Path) -> VehicleParameters | SprungMassParameters:
    """Load a vehicle from the library (by name) or from a TOML file (by path).

    File format: flat ``key = value`` pairs named as the fields of
    :class:`VehicleParameters` or :class:`SprungMassParameters`, plus ``model``
    (``"rail_vehicle_31dof"`` or ``"sprung_mass"``, required), ``name`` (optional, default
    the file stem) and ``description`` (optional). Units are SI as in the field docs.

    Parameters
    ----------
    name_or_path : str or Path
        A library name (see :func:`library_vehicle_names`) or a path ending in ``.toml``.

    Raises
    ------
    InputError
        One line ``"<file>: <key>: <what is wrong>"`` for an unknown key, a missing key or a
        bad value (e.g. a mass <= 0); ``"vehicle: unknown vehicle ..."`` for an unknown name.
    """
    path = _resolve(name_or_path)
    table = read_toml(path)
    prefix = file_prefix(path)
    model = table.get("model")
    if model is None:
        raise InputError(f"{prefix('model')}: missing required key "
                         f"(one of {MODEL_31DOF!r}, {MODEL_SPRUNG_MASS!r})")
    classes: dict[str, type[VehicleParameters] | type[SprungMassParameters]] = {
        MODEL_31DOF: VehicleParameters, MODEL_SPRUNG_MASS: SprungMassParameters}
    if model not in classes:
        raise InputError(f"{prefix('model')}: must be {MODEL_31DOF!r} or "
                         f"{MODEL_SPRUNG_MASS!r}, got {model!r}")
    cls = classes[model]
    values = {key: value for key, value in table.items() if key != "model"}
    required, optional = _required_optional(cls)
    check_keys(values, required, optional, prefix)
    for key in ("name", "description"):
        if key in values and not isinstance(values[key], str):
            raise InputError(f"{prefix(key)}: must be a string, got {values[key]!r}")
    values.setdefault("name", path.stem)
    if not values["name"]:
        raise InputError(f"{prefix('name')}: must be a non-empty string")
    checked = cls.validate_values(values, prefix)
    values.update(checked)
    return cls(**values)


def load_vehicle_parameters(name_or_path: str | Path) -> VehicleParameters:
    """Load a 31-DOF vehicle (library name or TOML path); see :func:`load_vehicle`."""
    vehicle = load_vehicle(name_or_path)
    if not isinstance(vehicle, VehicleParameters):
        raise InputError(f"{_resolve(name_or_path)}: model: is {MODEL_SPRUNG_MASS!r}, "
                         f"expected a {MODEL_31DOF!r} vehicle")
    return vehicle


def load_sprung_mass(name_or_path: str | Path) -> SprungMassParameters:
    """Load a sprung-mass benchmark vehicle (library name or TOML path)."""
    vehicle = load_vehicle(name_or_path)
    if not isinstance(vehicle, SprungMassParameters):
        raise InputError(f"{_resolve(name_or_path)}: model: is {MODEL_31DOF!r}, "
                         f"expected a {MODEL_SPRUNG_MASS!r} vehicle")
    return vehicle
