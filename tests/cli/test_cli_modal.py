"""`vbi modal`: the table on stdout, VTK output, and one-line errors with exit status 2."""
import meshio
import numpy as np
import pytest

from vbi_exudyn.cli import main


def test_modal_prints_table(capsys):
    assert main(["modal", "--bridge", "simple", "--modes", "6"]) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert len(lines) == 6
    first = lines[0].split()
    # Yang & Yau beam: f1 = (pi/L)^2 sqrt(EI/m) / 2 pi = 4.52 Hz (closed form)
    f1 = (np.pi / 25.0) ** 2 * np.sqrt(2.87e9 * 2.9 / 2303.0) / (2 * np.pi)
    assert float(first[1]) == pytest.approx(f1, rel=2e-3)
    assert first[3] == "vertical"


def test_modal_writes_vtk(tmp_path, capsys):
    target = tmp_path / "bridge.vtu"
    assert main(["modal", "--bridge", "simple", "--modes", "4", "--vtk", str(target)]) == 0
    mesh = meshio.read(target)
    assert mesh.points.shape == (21, 3)
    series = tmp_path / "bridge_modes.pvd"
    assert series.exists()
    frame = meshio.read(tmp_path / "bridge_modes_0000.vtu")
    assert frame.point_data["displacement"].shape == (21, 3)
    assert np.abs(frame.point_data["displacement"]).max() > 0


@pytest.mark.parametrize("argv, message", [
    (["modal", "--modes", "0"], "--modes must be >= 1"),
    (["modal", "--vtk", "out.txt"], "ending in .vtu"),
])
def test_modal_bad_input_exits_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_modal_default_is_the_arch_and_vtk_stem(tmp_path, capsys):
    assert main(["modal", "--modes", "8", "--vtk", str(tmp_path / "out" / "arch")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("bridge: arch")
    assert "vertical" in out
    mesh = meshio.read(tmp_path / "out" / "arch.vtu")
    assert mesh.points.shape[0] > 2000
    assert (tmp_path / "out" / "arch_modes.pvd").exists()


def _vertical_hz(out):
    rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    return [float(r[1]) for r in rows if len(r) > 3 and r[3] == "vertical"]


def test_modal_prints_the_paper_modes_and_the_physical_variant(capsys):
    """`vbi modal` prints the calibrated first three vertical modes (paper: 2.04 / 3.00 /
    4.03 Hz, 3 %); `--bridge arch-realistic` (stiffness_factor 1) prints them divided by
    sqrt(stiffness_factor) of the defaults."""
    from bridge_fem.arch import load_arch_parameters
    assert main(["modal", "--modes", "10"]) == 0
    default = _vertical_hz(capsys.readouterr().out)[:3]
    np.testing.assert_allclose(default, [2.04, 3.00, 4.03], rtol=0.03)
    assert main(["modal", "--modes", "10", "--bridge", "arch-realistic"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("bridge: arch-realistic")
    physical = _vertical_hz(out)[:3]
    factor = load_arch_parameters().stiffness_factor
    np.testing.assert_allclose(physical, np.array(default) / np.sqrt(factor), rtol=2e-4)
