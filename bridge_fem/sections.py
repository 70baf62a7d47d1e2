"""Materials and cross-sections as small named dataclasses (SI units).

All values are validated at construction: a non-positive property raises
:class:`bridge_fem.errors.FEModelError` naming the field.
"""
from __future__ import annotations

from dataclasses import dataclass

from bridge_fem.errors import FEModelError


def _require_positive(owner: str, **values: float | None) -> None:
    for name, value in values.items():
        if value is None:
            continue
        if not (value > 0.0):
            raise FEModelError(f"{owner}.{name} must be > 0, got {value!r}")


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio [-], in (-1, 0.5).
    density : float
        Mass density [kg/m^3]. Zero is allowed for massless members.
    name : str
        Label used in messages.
    """

    E: float
    nu: float
    density: float
    name: str = "material"

    def __post_init__(self) -> None:
        _require_positive(f"Material {self.name!r}", E=self.E)
        if not (-1.0 < self.nu < 0.5):
            raise FEModelError(f"Material {self.name!r}.nu must lie in (-1, 0.5), got {self.nu!r}")
        if not (self.density >= 0.0):
            raise FEModelError(f"Material {self.name!r}.density must be >= 0, got {self.density!r}")

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)) [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    @classmethod
    def from_E_G(cls, E: float, G: float, density: float, name: str = "material") -> Material:
        """Build from Young's and shear moduli [Pa] (nu = E / (2 G) - 1)."""
        _require_positive(f"Material {name!r}", E=E, G=G)
        return cls(E=E, nu=E / (2.0 * G) - 1.0, density=density, name=name)


@dataclass(frozen=True)
class BeamSection:
    """Cross-section of a 3D beam in its local axes (x along the beam, y, z principal).

    Parameters
    ----------
    area : float
        Cross-section area A [m^2].
    Iy : float
        Second moment of area about the local y axis [m^4] (bending in the x–z plane).
    Iz : float
        Second moment of area about the local z axis [m^4] (bending in the x–y plane).
    J : float
        St Venant torsion constant [m^4].
    shear_area_y, shear_area_z : float or None
        Shear areas for shear force along local y and z [m^2]. ``None`` means
        Euler–Bernoulli (rigid in shear) in that plane; a value switches on Timoshenko
        shear deformation.
    name : str
        Label used in messages.
    """

    area: float
    Iy: float
    Iz: float
    J: float
    shear_area_y: float | None = None
    shear_area_z: float | None = None
    name: str = "section"

    def __post_init__(self) -> None:
        _require_positive(
            f"BeamSection {self.name!r}",
            area=self.area, Iy=self.Iy, Iz=self.Iz, J=self.J,
            shear_area_y=self.shear_area_y, shear_area_z=self.shear_area_z,
        )

    @property
    def polar_inertia(self) -> float:
        """Polar second moment Iy + Iz [m^4], used for the torsional mass inertia."""
        return self.Iy + self.Iz


@dataclass(frozen=True)
class TrussSection:
    """Section of an axial bar: area [m^2]."""

    area: float
    name: str = "truss"

    def __post_init__(self) -> None:
        _require_positive(f"TrussSection {self.name!r}", area=self.area)


@dataclass(frozen=True)
class ShellSection:
    """Homogeneous shell section: thickness [m]."""

    thickness: float
    name: str = "shell"

    def __post_init__(self) -> None:
        _require_positive(f"ShellSection {self.name!r}", thickness=self.thickness)


def box_section(height: float, width: float, t_web: float, t_flange: float,
                name: str = "box") -> BeamSection:
    """Welded rectangular box section (two webs, two flanges), local z along ``height``.

    Parameters
    ----------
    height, width : float
        Outer depth (along local z) and width (along local y) [m].
    t_web, t_flange : float
        Web and flange plate thicknesses [m].

    Notes
    -----
    A and the second moments are exact for the rectangle-minus-rectangle shape; the torsion
    constant is Bredt's thin-walled closed-cell value J = 4 A_m² / ∮ ds/t with the
    centre-line cell (width − t_web) × (height − t_flange) (e.g. Young & Budynas, Roark's
    Formulas, table 10.7). Shear areas are the web areas (vertical shear) and the flange
    areas (lateral shear).
    """
    _require_positive(f"box_section {name!r}", height=height, width=width, t_web=t_web,
                      t_flange=t_flange)
    if 2 * t_web >= width or 2 * t_flange >= height:
        raise FEModelError(f"box_section {name!r}: plates thicker than half the box")
    inner_h, inner_b = height - 2 * t_flange, width - 2 * t_web
    area = width * height - inner_b * inner_h
    Iy = (width * height ** 3 - inner_b * inner_h ** 3) / 12.0
    Iz = (height * width ** 3 - inner_h * inner_b ** 3) / 12.0
    cell_b, cell_h = width - t_web, height - t_flange
    J = 4.0 * (cell_b * cell_h) ** 2 / (2 * cell_b / t_flange + 2 * cell_h / t_web)
    return BeamSection(area=area, Iy=Iy, Iz=Iz, J=J, shear_area_z=2 * height * t_web,
                       shear_area_y=2 * width * t_flange, name=name)


def i_section(height: float, width: float, t_web: float, t_flange: float,
              name: str = "I") -> BeamSection:
    """Doubly symmetric welded I-section, web along local z.

    Parameters
    ----------
    height, width : float
        Overall depth (local z) and flange width (local y) [m].
    t_web, t_flange : float
        Web and flange thicknesses [m].

    Notes
    -----
    Exact A, Iy, Iz of the three rectangles; St Venant J of open thin-walled plates,
    J = (2 b t_f³ + (h − 2 t_f) t_w³) / 3. Shear area for vertical shear = web area
    h t_w, for lateral shear 5/6 of the flange areas.
    """
    _require_positive(f"i_section {name!r}", height=height, width=width, t_web=t_web,
                      t_flange=t_flange)
    if t_web >= width or 2 * t_flange >= height:
        raise FEModelError(f"i_section {name!r}: plates too thick for the outline")
    web_h = height - 2 * t_flange
    area = 2 * width * t_flange + web_h * t_web
    Iy = (width * height ** 3 - (width - t_web) * web_h ** 3) / 12.0
    Iz = (2 * t_flange * width ** 3 + web_h * t_web ** 3) / 12.0
    J = (2 * width * t_flange ** 3 + web_h * t_web ** 3) / 3.0
    return BeamSection(area=area, Iy=Iy, Iz=Iz, J=J, shear_area_z=height * t_web,
                       shear_area_y=5.0 / 6.0 * 2 * width * t_flange, name=name)
