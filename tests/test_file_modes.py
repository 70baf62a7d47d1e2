"""Output files are readable by others: under the usual umask 022 every file the package
writes (atomically, :mod:`bridge_fem.atomic`) is 0644 — a result file, a text file, a
modal-cache entry, a figure and a VTK series (frames in their subfolder) — as an ordinary
``open(path, "w")`` would make it, never the 0600 of :func:`tempfile.mkstemp`."""
import os
import stat

import numpy as np
import pytest
from matplotlib.figure import Figure

from bridge_fem.figures import save_png
from bridge_fem.io import write_series
from bridge_fem.simple import simply_supported_beam
from vbi_exudyn._util.files import write_text_atomically
from vbi_exudyn.io.cache import cache_dir, cached_modal_analysis
from vbi_exudyn.results.file import read_result, write_result
from vbi_exudyn.results.result import SimulationResult

N_T, N_V, N_A = 5, 1, 4


def small_result() -> SimulationResult:
    """A five-step result of one vehicle (zeros; only the file is of interest)."""
    z = np.zeros
    return SimulationResult(
        solver="test", time=np.arange(N_T) * 1e-3, modal_displacement=z((N_T, 2)),
        modal_velocity=z((N_T, 2)), modal_acceleration=z((N_T, 2)),
        bridge_point_names=("midspan_uz",), bridge_displacement=z((N_T, 1)),
        bridge_acceleration=z((N_T, 1)), vehicle_displacement=z((N_T, N_V, 31)),
        vehicle_acceleration=z((N_T, N_V, 31)), carbody_acceleration=z((N_T, N_V, 3, 2)),
        wheel_normal_force=np.full((N_T, N_V, N_A, 2), 7e4),
        wheelset_lateral_force=z((N_T, N_V, N_A)), contact_x=z((N_T, N_V, N_A)),
        on_bridge=np.ones((N_T, N_V, N_A), dtype=bool), constraint_drift=z(N_T),
        static_wheel_load=np.full((N_V, N_A, 2), 7e4))


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_written_files_are_0644_under_umask_022(tmp_path, monkeypatch, umask_022):
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "out"
    out.mkdir()
    result = write_result(out / "results.h5", small_result())
    text = write_text_atomically(out / "summary.json", "{}\n")
    beam = simply_supported_beam()
    cached_modal_analysis(beam.model, n_modes=3)
    (entry,) = cache_dir().glob("modal-*.npz")
    figure = Figure(figsize=(2, 2))
    figure.add_subplot().plot([0, 1], [0, 1])
    png = save_png(figure, out / "fig.png")
    pvd = write_series(out / "bridge_deformed.pvd", beam.model,
                       np.zeros((2, beam.model.n_dof)), frame_folder="bridge_deformed")
    frames = sorted((out / "bridge_deformed").iterdir())

    assert read_result(result).time.shape == (N_T,)
    modes = {p.name: _mode(p) for p in (result, text, entry, png, pvd, *frames)}
    assert modes == {name: 0o644 for name in modes}
    assert len(frames) == 2
    # folders as mkdir makes them (0777 & ~umask): the frame folder, the cache
    assert (_mode(out / "bridge_deformed"), _mode(cache_dir())) == (0o755, 0o755)
    # no temporary left behind
    assert not [p for p in tmp_path.rglob(".vbi-tmp.*")]
