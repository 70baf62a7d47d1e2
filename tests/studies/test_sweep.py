"""Parametric sweeps (`vbi sweep`, vbi_exudyn.studies.sweep): the resonance physics of a speed
sweep, per-case peaks equal to a direct run, resume, atomic writes, bad input, failing
cases, and a process pool that gives the same numbers as one process.

All runs use the 25 m Yang & Yau beam (`[bridge] type = "simple"`) with a few modes and
the condensed solver, so the whole file takes seconds.
"""
import json
import math
import tomllib

import numpy as np
import pytest
from scenario_texts import HSLM_BEAM, TWO_VEHICLES_ON_BEAM

from vbi_exudyn import build_problem, parse_scenario, solve
from vbi_exudyn.cli import main
from vbi_exudyn.results.checks import check_table, find_row
from vbi_exudyn.results.safety import contact_events
from vbi_exudyn.studies import sweep as sweep_module
from vbi_exudyn.studies.resonance import regular_spacing, resonance_speeds
from vbi_exudyn.studies.sweep import (
    PEAK_UNITS,
    load_sweep,
    parse_sweep,
    run_sweep,
    scenario_toml,
)

# two 31-DOF vehicles of the paper's train with an irregularity
PAPER_BEAM = (TWO_VEHICLES_ON_BEAM
              # the sweep mechanics, not accuracy, are tested
              .replace("dt = 0.002", 'dt = 0.004\nsolver = "condensed"')
              # the rigid point contact (as the paper scenarios): no sliding at 250 km/h
              .replace("seed = 3", "seed = 3\nmin_wavelength = 3.0"))


def write_sweep(folder, base_text, sweep_lines, name="sweep.toml"):
    """A base scenario ``base.toml`` and a sweep file over it in ``folder``."""
    (folder / "base.toml").write_text(base_text)
    path = folder / name
    path.write_text('[sweep]\nscenario = "base.toml"\n' + sweep_lines)
    return path


def files_in(folder):
    """Every file below ``folder``, hidden ones included: name -> (mtime_ns, bytes)."""
    return {str(p.relative_to(folder)): (p.stat().st_mtime_ns, p.read_bytes())
            for p in folder.rglob("*") if p.is_file()}


# ------------------------------------------------------------------ physics
def test_speed_sweep_peaks_at_the_bridge_resonance_speed(tmp_path):
    """HSLM-A1 over the simply supported beam: the sweep's largest midspan displacement is
    at the resonance speed v = 3.6 f1 D of the first mode.

    f1 = (pi / (2 L^2)) sqrt(EI / m) (closed form, Yang & Yau beam: L = 25 m,
    EI = 2.87e9 x 2.9 N m^2, m = 2303 kg/m) = 4.78 Hz, and HSLM-A1 repeats its loads every
    coach length D = 18 m (EN 1991-2 Table E.1): v = 309.6 km/h.

    Tolerance: one speed step (5 km/h, 1.6 %). The sweep samples the response every
    5 km/h, so the sample nearest the true peak is up to half a step from it; the true
    peak of the damped response (zeta = 5 % on mode 1, the default Rayleigh damping) of a
    finite train (19 coaches) lies somewhat below the undamped formula — less than 1 %,
    i.e. less than another half step.
    """
    L, EI, m, D = 25.0, 2.87e9 * 2.9, 2303.0, 18.0
    f1 = math.pi / (2.0 * L ** 2) * math.sqrt(EI / m)
    v_resonance = 3.6 * f1 * D
    step = 5.0
    path = write_sweep(tmp_path, HSLM_BEAM, "[sweep.vary]\n"
                       f'"run.speed_kmh" = {{start = 280.0, stop = 340.0, step = {step}}}\n')
    result = run_sweep(load_sweep(path), tmp_path / "out")
    assert not result.failed
    peak = result.peak_case("midspan_uz_max")
    v_peak = peak.case.value("run.speed_kmh")
    assert abs(v_peak - v_resonance) <= step, (v_peak, v_resonance)
    # a resonance peak inside the range, well above the response at both ends
    uz = result.peak("midspan_uz_max")
    assert uz.max() > 1.1 * uz[0] and uz.max() > 1.1 * uz[-1]
    # the printed prediction uses the FE modes of the sweep's bridge (20 elements:
    # f1 within 0.2 % of the closed form) and the HSLM coach length
    assert result.resonance.spacing_m == D
    assert result.resonance.bridge_speeds_kmh[0] == pytest.approx(v_resonance, rel=2e-3)
    assert (tmp_path / "out" / "fig5.png").stat().st_size > 10_000


def test_resonance_prediction_of_the_paper_train_on_the_beam():
    """d = 25 m (Pioneer M, 24.775 m, coupled with 0.225 m gaps), the beam's closed-form
    f1, and the vehicle's car-body bounce over L = 25 m for i = 1, 2."""
    from vbi_exudyn.vehicles import load_vehicle
    from vbi_exudyn.vehicles.modes import vehicle_modes

    problem = build_problem(parse_scenario(PAPER_BEAM))
    assert regular_spacing(problem.train) == pytest.approx(25.0, abs=1e-12)
    prediction = resonance_speeds(problem)
    f1 = math.pi / (2.0 * 25.0 ** 2) * math.sqrt(2.87e9 * 2.9 / 2303.0)
    assert prediction.bridge_frequencies_hz[0] == pytest.approx(f1, rel=2e-3)
    assert prediction.bridge_speeds_kmh[0] == pytest.approx(3.6 * f1 * 25.0, rel=2e-3)
    bounce = vehicle_modes(load_vehicle("pioneer_m")).find("car-body bounce").frequency_hz
    assert prediction.vehicle_speeds_kmh == pytest.approx((3.6 * bounce * 25.0,
                                                           3.6 * bounce * 12.5))


# ------------------------------------------------------------------ per-case peaks
def test_resonance_speeds_of_the_paper_train_on_the_calibrated_arch(paper_problem):
    """Paper section 3: critical speeds 184 / 270 / 363 km/h of the first three vertical
    modes (2.04 / 3.00 / 4.03 Hz, 25 m vehicles) and 227 km/h for the vehicle (0.90 Hz;
    our Pioneer bounce is 0.8935 Hz). The calibrated arch and the ten-vehicle scenario
    reproduce them within 1 % (the modes within 0.1 %, the rounding of the paper's
    km/h values 0.3 %)."""
    prediction = resonance_speeds(paper_problem("paper_fig3_ten"))
    assert prediction.spacing_m == pytest.approx(25.0, abs=1e-9)
    np.testing.assert_allclose(prediction.bridge_speeds_kmh, [184.0, 270.0, 363.0], rtol=0.01)
    assert prediction.vehicle_speeds_kmh[1] == pytest.approx(227.0, rel=0.01)


def test_case_peaks_equal_a_direct_run_and_vbi_run(tmp_path, capsys):
    path = write_sweep(tmp_path, PAPER_BEAM,
                       '[sweep.vary]\n"run.speed_kmh" = [150.0, 250.0]\n')
    sweep = load_sweep(path)
    out = tmp_path / "out"
    result = run_sweep(sweep, out, save_results=True)
    assert [r.status for r in result.records] == ["ok", "ok"]
    for record in result.records:
        text = record.case.scenario_text
        # the case is the base scenario with the swept key overridden
        expected = tomllib.loads(PAPER_BEAM)
        expected["run"]["speed_kmh"] = record.case.value("run.speed_kmh")
        assert tomllib.loads(text) == expected
        direct = solve(build_problem(parse_scenario(text, sweep.base_path)), "condensed")
        uz, az = direct.bridge_point("midspan_uz")
        acc = np.abs(direct.carbody_acceleration[..., 1])          # (n_t, veh, 3)
        on = direct.on_bridge.any(axis=-1)                          # (n_t, veh)
        rows = check_table(direct)
        events = contact_events(direct)
        lateral = np.abs(direct.carbody_acceleration[..., 0])
        expected_peaks = {
            "midspan_uz_max": np.abs(uz).max(),
            "midspan_uz_uplift": max(0.0, uz.max()),
            "midspan_uy_max": (np.abs(direct.bridge_point("midspan_uy")[0]).max()
                               if "midspan_uy" in direct.bridge_point_names else None),
            "midspan_az_max": np.abs(az).max(),
            "carbody_az_max_vehicle1": acc[on[:, 0], 0].max(),
            "carbody_az_max": max(acc[on[:, k], k].max() for k in range(on.shape[1])),
            "carbody_ay_max": max(lateral[on[:, k], k].max() for k in range(on.shape[1])),
            **{f"{name}_max": find_row(rows, row).value for name, row in (
                ("derailment_factor", "derailment_factor"),
                ("derailment_factor_2m", "derailment_factor_2m"),
                ("track_shift_force", "track_shift_force"),
                ("track_shift_force_2m", "track_shift_force_2m"),
                ("offload_factor", "wheel_unloading"),
                ("offload_factor_20hz", "wheel_unloading_20hz"),
                ("wheel_load_reduction", "wheel_load_reduction"),
                ("wheel_load_reduction_20hz", "wheel_load_reduction_20hz"))},
            **{f"sperling_{d}_max": max(find_row(rows, f"sperling_{d}_vehicle{k + 1}").value
                                        for k in range(on.shape[1]))
               for d in ("vertical", "lateral")},
            "unloading_steps": sum(e.kind == "unloading" for e in events),
            "sliding_steps": sum(e.kind == "sliding" for e in events),
        }
        assert record.peaks == expected_peaks                      # exactly
        saved = json.loads((out / "cases" / f"{record.case.case_id}.json").read_text())
        assert saved["peaks"] == expected_peaks                    # JSON round trip exact
        assert saved["scenario_text"] == text
        assert saved["seeds"] == {"irregularity": 3, "wind": None}
        assert saved["parameters"] == {"run.speed_kmh": record.case.value("run.speed_kmh")}
        assert saved["versions"]["numpy"] == np.__version__
        from vbi_exudyn.results.file import read_result
        assert read_result(out / "cases" / f"{record.case.case_id}.h5").scenario_text == text
    # the case text is a scenario `vbi run` runs, with the same numbers
    case_file = tmp_path / "case.toml"
    case_file.write_text(result.records[1].case.scenario_text)
    assert main(["run", str(case_file), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    deflection = {r["name"]: r for r in summary["checks"]}["deflection_midspan_uz"]
    assert deflection["value"] == result.records[1].peaks["midspan_uz_max"]
    # the table: one row per case, parameter and peak columns with units
    rows = (out / "sweep.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert "run.speed_kmh [km/h]" in header and "midspan_uz_max [m]" in header
    assert "carbody_az_max_vehicle1 [m/s2]" in header and len(rows) == 3
    column = header.index("midspan_uz_max [m]")
    assert float(rows[2].split(",")[column]) == result.records[1].peaks["midspan_uz_max"]
    summary = json.loads((out / "sweep.json").read_text())
    assert [c["peaks"] for c in summary["cases"]] == [r.peaks for r in result.records]


def test_a_local_cluster_of_two_gives_the_numbers_of_one_process(tmp_path, monkeypatch):
    clusters = []
    real_connect = sweep_module.connect

    def counting_connect(options, n_pending):
        clusters.append((options.workers, n_pending))
        return real_connect(options, n_pending)

    monkeypatch.setattr(sweep_module, "connect", counting_connect)
    path = write_sweep(tmp_path, HSLM_BEAM,
                       '[sweep.vary]\n"run.speed_kmh" = [250.0, 280.0, 300.0, 320.0]\n')
    sweep = load_sweep(path)
    one = run_sweep(sweep, tmp_path / "one", workers=1)
    two = run_sweep(sweep, tmp_path / "two", workers=2)
    assert clusters == [(1, 4), (2, 4)]
    assert {r["worker"] for r in _case_jsons(tmp_path / "one")} == {
        f"{__import__('socket').gethostname()}:{__import__('os').getpid()}"}  # this process
    assert len({r["worker"] for r in _case_jsons(tmp_path / "two")}) == 2   # two others
    assert [r.case.case_id for r in one.records] == [r.case.case_id for r in two.records]
    assert [r.peaks for r in one.records] == [r.peaks for r in two.records]
    for record in one.records:
        name = f"{record.case.case_id}.json"
        first = json.loads((tmp_path / "one" / "cases" / name).read_text())
        second = json.loads((tmp_path / "two" / "cases" / name).read_text())
        assert first["peaks"] == second["peaks"]
        assert first["scenario_text"] == second["scenario_text"]


def _case_jsons(out):
    return [json.loads(p.read_text()) for p in sorted((out / "cases").glob("*.json"))]


# ------------------------------------------------------------------ resume, atomic writes
def test_resume_skips_done_cases_force_recomputes_and_deleted_case_reruns(
        tmp_path, monkeypatch, capsys):
    path = write_sweep(tmp_path, HSLM_BEAM,
                       '[sweep.vary]\n"run.speed_kmh" = [200.0, 250.0, 300.0]\n')
    sweep = load_sweep(path)
    out = tmp_path / "out"
    computed = []
    real_compute_case = sweep_module.compute_case

    def counting_compute_case(case, *args):
        computed.append(case.case_id)
        return real_compute_case(case, *args)

    monkeypatch.setattr(sweep_module, "compute_case", counting_compute_case)
    first = run_sweep(sweep, out)
    assert len(computed) == 3 and first.n_skipped == 0
    cases_before = files_in(out / "cases")

    computed.clear()
    messages = []
    again = run_sweep(sweep, out, log=messages.append)
    assert computed == [] and again.n_skipped == 3
    assert "3 skipped" in messages[0]
    assert files_in(out / "cases") == cases_before                 # untouched
    assert [r.peaks for r in again.records] == [r.peaks for r in first.records]

    interrupted = sweep.cases[1].case_id
    (out / "cases" / f"{interrupted}.json").unlink()
    resumed = run_sweep(sweep, out)
    assert computed == [interrupted] and resumed.n_skipped == 2
    after = files_in(out / "cases")
    for name, entry in cases_before.items():
        if not name.startswith(interrupted):
            assert after[name] == entry
    assert [r.peaks for r in resumed.records] == [r.peaks for r in first.records]

    computed.clear()
    assert main(["sweep", str(path), "--out", str(out), "--force", "--quiet"]) == 0
    assert sorted(computed) == sorted(c.case_id for c in sweep.cases)

    # the CLI says how many it skipped
    computed.clear()
    assert main(["sweep", str(path), "--out", str(out)]) == 0
    assert computed == [] and "3 skipped" in capsys.readouterr().out

    # atomic writes: only the final files, no temporary ones left behind
    names = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    assert names == sorted(["cases", "sweep.csv", "sweep.json", "peaks.png", "fig5.png"]
                           + [f"cases/{c.case_id}.json" for c in sweep.cases])


def test_changed_base_scenario_is_not_mixed_with_old_cases(tmp_path, capsys):
    path = write_sweep(tmp_path, HSLM_BEAM, '[sweep.vary]\n"run.speed_kmh" = [250.0, 300.0]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 0
    before = files_in(out)
    (tmp_path / "base.toml").write_text(HSLM_BEAM.replace("hslm = 1", "hslm = 2"))
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another scenario text" in err and "--force" in err
    assert files_in(out) == before


# ------------------------------------------------------------------ bad input
GOOD_VARY = '[sweep.vary]\n"run.speed_kmh" = [200.0, 250.0]\n'


@pytest.mark.parametrize("case, sweep_text, key", [
    ("unknown [sweep] key", '[sweep]\nscenario = "base.toml"\nworker = 2\n' + GOOD_VARY,
     "[sweep] worker"),
    ("unknown top-level table", '[sweeps]\nscenario = "base.toml"\n', "[sweeps]"),
    ("missing base scenario", '[sweep]\nscenario = "nope.toml"\n' + GOOD_VARY,
     "[sweep] scenario"),
    ("workers < 1", '[sweep]\nscenario = "base.toml"\nworkers = 0\n' + GOOD_VARY,
     "[sweep] workers"),
    ("no vary table", '[sweep]\nscenario = "base.toml"\n', "[sweep] vary"),
    ("zero step", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speed_kmh" = {start = 100.0, stop = 200.0, step = 0.0}\n', '"run.speed_kmh" step'),
    ("stop before start", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speed_kmh" = {start = 300.0, stop = 200.0, step = 10.0}\n', '"run.speed_kmh"'),
    ("range key", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speed_kmh" = {start = 100.0, end = 200.0, step = 10.0}\n', '"run.speed_kmh" end'),
    ("empty product", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n"run.speed_kmh" = []\n'
     '"run.dt" = [0.002]\n', '"run.speed_kmh"'),
    ("not table.key", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n"speed_kmh" = [1.0]\n',
     '"speed_kmh"'),
    ("unknown scenario key", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speedkmh" = [100.0]\n', "[run] speedkmh"),
    ("unknown scenario table", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"track.gauge" = [1.435]\n', "[track]"),
    ("bad value in a later case", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speed_kmh" = [100.0, -5.0]\n', "[run] speed_kmh"),
    ("bad [sweep.set] value", '[sweep]\nscenario = "base.toml"\n[sweep.set]\n'
     '"run.solver" = "ansys"\n' + GOOD_VARY, "[run] solver"),
    ("duplicate value", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"run.speed_kmh" = [100.0, 100.0]\n', '"run.speed_kmh"'),
    ("invalid TOML", '[sweep]\nscenario = "base.toml\n', "invalid TOML"),
    # [sweep.samples] and the cluster and storage keys
    ("sampled key not a seed", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"run.dt" = {count = 2, first = 1}\n', '[sweep.samples] "run.dt"'),
    ("sample count 0", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"irregularity.seed" = {count = 0, first = 1}\n',
     '"irregularity.seed" count'),
    ("sample first negative", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"irregularity.seed" = {count = 2, first = -1}\n',
     '"irregularity.seed" first'),
    ("sample field unknown", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"irregularity.seed" = {n = 2, first = 1}\n',
     '"irregularity.seed" n'),
    ("sample not a table", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"irregularity.seed" = [1, 2]\n', '"irregularity.seed"'),
    ("sample counts differ", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"irregularity.seed" = {count = 2, first = 1}\n'
     '"wind.seed" = {count = 3, first = 1}\n', "same count"),
    ("sampled and swept", '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
     '"irregularity.seed" = [1, 2]\n[sweep.samples]\n'
     '"irregularity.seed" = {count = 2, first = 1}\n', "also in [sweep.vary]"),
    ("wind seed without wind", '[sweep]\nscenario = "base.toml"\n' + GOOD_VARY
     + '[sweep.samples]\n"wind.seed" = {count = 2, first = 1}\n', "[wind]"),
    ("retries < 0", '[sweep]\nscenario = "base.toml"\nretries = -1\n' + GOOD_VARY,
     "[sweep] retries"),
    ("scheduler not an address", '[sweep]\nscenario = "base.toml"\nscheduler = "head"\n'
     + GOOD_VARY, "[sweep] scheduler"),
    ("save_results not a bool", '[sweep]\nscenario = "base.toml"\nsave_results = 1\n'
     + GOOD_VARY, "[sweep] save_results"),
    ("result_dtype unknown", '[sweep]\nscenario = "base.toml"\nresult_dtype = "float16"\n'
     + GOOD_VARY, "[sweep] result_dtype"),
    ("result_decimate 0", '[sweep]\nscenario = "base.toml"\nresult_decimate = 0\n'
     + GOOD_VARY, "[sweep] result_decimate"),
])
def test_bad_sweep_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, case,
                                                            sweep_text, key):
    (tmp_path / "base.toml").write_text(HSLM_BEAM)
    path = tmp_path / "bad.toml"
    path.write_text(sweep_text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert key in err and str(path) in err, err
    assert not out.exists()


@pytest.mark.parametrize("argv, message", [
    (["--workers", "0"], "--workers"),
    (["--out", "afile"], "--out"),
    (["--decimate", "0", "--save-results"], "--decimate"),
    (["--decimate", "2"], "--float32, --decimate: only with kept results"),
    (["--float32"], "--float32, --decimate: only with kept results"),
    (["--scheduler", "localhost"], "--scheduler"),
])
def test_bad_options_exit_2(tmp_path, capsys, argv, message):
    path = write_sweep(tmp_path, HSLM_BEAM, GOOD_VARY)
    (tmp_path / "afile").write_text("")
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = [str(tmp_path / a) if a == "afile" else a for a in argv]
    assert main(["sweep", str(path), "--quiet"] + argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_missing_sweep_file(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "nope.toml" in err and "not found" in err and err.count("\n") == 1
    assert not out.exists()


# ------------------------------------------------------------------ failing cases
def test_failing_cases_are_recorded_and_the_others_complete(tmp_path, capsys):
    """Two ways to fail: an approach shorter than the train + irregularity ramp (rejected
    when the problem is built) and the irregularity of very poor track (FRA class 1,
    wavelengths 3-120 m) at 350 km/h, under which wheels unload and wheelsets slide,
    breaking the rigid-contact assumption (the German low-interference track of the same
    band is fine)."""
    base = (PAPER_BEAM.replace("n_vehicles = 2", "n_vehicles = 1")
            .replace("speed_kmh = 200.0", "speed_kmh = 350.0")
            .replace("dt = 0.004", "dt = 0.001"))
    path = write_sweep(tmp_path, base, '[sweep.vary]\n"run.approach_length" = [40.0, 180.0]\n'
                       '"irregularity.spectrum" = ["german_low", "fra_1"]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err

    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")

    # standard JSON everywhere (no Infinity / NaN), also for the broken case's Q/P
    for file in [out / "sweep.json", *sorted((out / "cases").glob("*.json"))]:
        json.loads(file.read_text(), parse_constant=refuse)
    records = {c["case_id"]: c for c in json.loads((out / "sweep.json").read_text())["cases"]}
    assert list(records) == ["000_approach_length=40_spectrum=german_low",
                             "001_approach_length=40_spectrum=fra_1",
                             "002_approach_length=180_spectrum=german_low",
                             "003_approach_length=180_spectrum=fra_1"]
    for case_id in list(records)[:2]:
        record = records[case_id]
        assert record["status"] == "failed" and record["peaks"] is None
        assert "[run] approach_length" in record["reason"] and "too short" in record["reason"]
        assert "\n" not in record["reason"]
    assert records["002_approach_length=180_spectrum=german_low"]["status"] == "ok"
    broken = records["003_approach_length=180_spectrum=fra_1"]
    assert broken["status"] == "failed" and "rigid contact broken" in broken["reason"]
    assert broken["peaks"]["unloading_steps"] > 0                  # kept for diagnosis
    assert broken["peaks"]["derailment_factor_max"] is None        # Q/P undefined: P <= 0
    # every case has its file; stderr names each failed case in one line, plus a total
    assert len(list((out / "cases").glob("*.json"))) == 4
    assert err.count("failed:") == 3 and "3 of 4 cases failed" in err
    rows = (out / "sweep.csv").read_text().splitlines()
    assert len(rows) == 5 and rows[1].split(",")[1] == "failed"
    assert not (out / "fig5.png").exists()                         # two keys vary


# ------------------------------------------------------------------ the file format
def test_cases_are_the_cartesian_product_with_readable_ids(tmp_path):
    path = write_sweep(tmp_path, PAPER_BEAM, '[sweep.set]\n"run.dt" = 0.001\n'
                       '[sweep.vary]\nrun.speed_kmh = {start = 100, stop = 120, step = 10}\n'
                       '"irregularity.seed" = [7, 8]\n')
    sweep = load_sweep(path)
    assert sweep.vary == (("run.speed_kmh", (100, 110, 120)), ("irregularity.seed", (7, 8)))
    assert [c.case_id for c in sweep.cases] == [
        "000_speed_kmh=100_seed=7", "001_speed_kmh=100_seed=8", "002_speed_kmh=110_seed=7",
        "003_speed_kmh=110_seed=8", "004_speed_kmh=120_seed=7", "005_speed_kmh=120_seed=8"]
    data = tomllib.loads(sweep.cases[3].scenario_text)
    assert (data["run"]["speed_kmh"], data["run"]["dt"], data["irregularity"]["seed"]) == \
        (110, 0.001, 8)
    assert not sweep.is_speed_sweep
    # ranges of floats are the decimal values, stop included
    floats = parse_sweep('[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
                         '"run.speed_kmh" = {start = 100.0, stop = 100.3, step = 0.1}\n',
                         path)
    assert floats.vary[0][1] == (100.0, 100.1, 100.2, 100.3) and floats.is_speed_sweep


def test_case_text_round_trips_and_makes_file_names_absolute(tmp_path):
    data = {"bridge": {"type": "arch", "parameters": "arch.toml"},
            "run": {"speed_kmh": 1e-05, "tail": 0.0, "solver": 'a "quoted" name'},
            "wind": {"mean_speed": 10, "buffeting": False,
                     "deck_coefficients": [1.18, 0.12, 0.21]}}
    assert tomllib.loads(scenario_toml(data, "a header\nof two lines")) == data
    (tmp_path / "arch.toml").write_text("")
    path = write_sweep(tmp_path, '[bridge]\ntype = "arch"\nparameters = "arch.toml"\n'
                       '[run]\nspeed_kmh = 100.0\n', GOOD_VARY)
    other = tmp_path / "elsewhere"
    other.mkdir()
    case = load_sweep(path).cases[0]
    assert tomllib.loads(case.scenario_text)["bridge"]["parameters"] == \
        str((tmp_path / "arch.toml").resolve())
    parse_scenario(case.scenario_text, other / "case.toml")        # runs from anywhere


def test_peak_names_have_units():
    """Every peak has the unit of what it measures (the CSV header shows it)."""
    expected = {"midspan_uz_max": "m", "midspan_uz_uplift": "m", "midspan_uy_max": "m",
                "midspan_az_max": "m/s2",
                "carbody_az_max_vehicle1": "m/s2", "carbody_az_max": "m/s2",
                "carbody_ay_max": "m/s2", "derailment_factor_max": "-",
                "derailment_factor_2m_max": "-", "track_shift_force_max": "kN",
                "track_shift_force_2m_max": "kN", "offload_factor_max": "-",
                "offload_factor_20hz_max": "-", "wheel_load_reduction_max": "-",
                "wheel_load_reduction_20hz_max": "-", "sperling_vertical_max": "-",
                "sperling_lateral_max": "-", "unloading_steps": "steps",
                "sliding_steps": "steps"}
    assert PEAK_UNITS == expected
    # the rule behind the table: displacements in m, accelerations in m/s2, forces in kN,
    # the safety factors, rates and ride indices dimensionless, event counts in steps
    for name, unit in PEAK_UNITS.items():
        quantity = name.split("_")[1] if name.startswith(("midspan", "carbody")) else name
        rule = ("m" if quantity in ("uz", "uy") else "m/s2" if quantity in ("az", "ay")
                else "kN" if "force" in name
                else "-" if any(w in name for w in ("factor", "reduction", "sperling"))
                else "steps" if name.endswith("_steps") else None)
        assert unit == rule, (name, unit)


# ------------------------------------------------------------------ kept results, storage
def test_kept_results_in_float32_every_2nd_step_open_as_one_dataset(tmp_path, capsys):
    """`--save-results --float32 --decimate 2`: each case's file holds the histories of a
    direct run rounded to float32 at every 2nd step, the choice is recorded in the files
    and sweep.json, the folder opens as one lazy dataset, and a case whose kept file is
    gone is computed again on resume."""
    from vbi_exudyn.results.file import ResultStorage, read_result, read_storage
    from vbi_exudyn.studies.sweep_dataset import open_sweep_dataset

    path = write_sweep(tmp_path, HSLM_BEAM, '[sweep.vary]\n"run.speed_kmh" = [250.0, 300.0]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet", "--save-results",
                 "--float32", "--decimate", "2"]) == 0
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["storage"] == ResultStorage("float32", 2).as_dict()
    sweep = load_sweep(path)
    for case, entry in zip(sweep.cases, summary["cases"]):
        stored = out / entry["result_file"]
        assert read_storage(stored) == ResultStorage("float32", 2)
        direct = solve(build_problem(parse_scenario(case.scenario_text, sweep.base_path)),
                       "condensed")
        kept = read_result(stored)
        np.testing.assert_array_equal(kept.time, direct.time[::2])
        np.testing.assert_array_equal(kept.modal_displacement,
                                      direct.modal_displacement[::2].astype(np.float32))
    with open_sweep_dataset(out) as ds:
        assert ds.sizes["case"] == 2
        assert list(ds["case"].values) == [c.case_id for c in sweep.cases]
        first = read_result(out / summary["cases"][0]["result_file"])
        n = first.time.size
        np.testing.assert_array_equal(ds["modal_displacement"].values[0, :n],
                                      first.modal_displacement.astype(np.float32))
    gone = sweep.cases[1].case_id
    (out / "cases" / f"{gone}.h5").unlink()
    messages = []
    run_sweep(sweep, out, save_results=True, storage=ResultStorage("float32", 2),
              log=messages.append)
    assert "1 skipped" in messages[0] and (out / "cases" / f"{gone}.h5").is_file()


def test_samples_cross_the_swept_keys_with_the_seeds_drawn_together(tmp_path):
    """[sweep.samples]: every combination of the swept keys (a group) gets `count`
    samples, sample k sets each sampled seed to its first + k, the samples vary fastest."""
    from pathlib import Path

    base = Path(__file__).resolve().parents[2] / "scenarios" / "paper_fig6_wind_10.toml"
    path = tmp_path / "mc.toml"
    path.write_text(f'[sweep]\nscenario = "{base}"\n[sweep.vary]\n'
                    '"wind.mean_speed" = [10.0, 30.0]\n[sweep.samples]\n'
                    '"irregularity.seed" = {count = 3, first = 7}\n'
                    'wind.seed = {count = 3, first = 100}\n')
    sweep = load_sweep(path)
    assert sweep.n_groups == 2 and sweep.n_samples == 3 and len(sweep.cases) == 6
    assert sweep.is_wind_sweep
    for case in sweep.cases:
        data = tomllib.loads(case.scenario_text)
        assert case.group == case.index // 3 and case.sample == case.index % 3
        assert data["wind"]["mean_speed"] == (10.0, 30.0)[case.group]
        assert data["irregularity"]["seed"] == 7 + case.sample
        assert data["wind"]["seed"] == 100 + case.sample
    assert [c.case_id for c in sweep.group_cases(1)] == [
        f"00{i}_mean_speed=30_irregularity.seed={7 + k}_wind.seed={100 + k}"
        for k, i in enumerate(range(3, 6))]


def test_peaks_figure_of_a_sweep_over_text_values(tmp_path):
    """peaks.png when the first key that varies takes text values (here the solver), with
    a second numeric key: categories on the x axis, one line per speed."""
    path = write_sweep(tmp_path, HSLM_BEAM, '[sweep.vary]\n"run.solver" = ["condensed", '
                       '"exudyn"]\n"run.speed_kmh" = [250.0, 300.0]\n')
    sweep = load_sweep(path)
    from vbi_exudyn.studies.sweep_summary import write_summary

    records = tuple(sweep_module.CaseRecord.from_json(
        case, {"status": "ok", "reason": "", "seeds": {}, "solver": None, "wall_time": 1.0,
               "peaks": {name: 1.0 + case.index for name in PEAK_UNITS}}, computed=True)
        for case in sweep.cases)
    files = write_summary(sweep, records, None, tmp_path)
    assert tmp_path / "peaks.png" in files and (tmp_path / "peaks.png").stat().st_size > 10_000
