"""Configs and presets round-trip through TOML; the command line runs on defaults."""

import subprocess
import sys

import motioncore.models as mm
import numpy as np
import pytest
from motioncore import config
from motioncore.cli import load_simulation, main


def test_toml_round_trip(tmp_path):
    for m in (mm.DiffDrive(track=0.3, integrator="heun"), mm.Omni3(base_radius=0.3),
              mm.BicycleSteered(drive="front", wheelbase=1.1), mm.Pendulum(damping=0.5)):
        p = tmp_path / f"{m.kind}.toml"
        m.to_toml(p)
        m2 = type(m).from_toml(p)
        assert m2.config == m.config and m2.integrator == m.integrator
        assert mm.from_toml(p).config == m.config


def test_presets_load_and_cite_their_sources():
    ps = config.presets()
    assert {"turtlebot3_burger", "kuka_youbot", "passenger_car"} <= set(ps)
    for name, path in ps.items():
        mf = config.load_toml(path)
        assert mf.source, f"preset {name} names no source"
        mm.from_config(mf.config, integrator=mf.integrator)


def test_malformed_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("model = 'unicycle'\n[params\n")
    with pytest.raises(ValueError, match="malformed TOML"):
        config.load_toml(p)
    p.write_text("model = 'bicycle'\n[params]\nwheelbase = -2\n")
    with pytest.raises(ValueError, match="wheelbase"):
        mm.from_toml(p)


def test_demo_writes_figures_and_data(tmp_path):
    from motioncore.demos import expected_files

    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--quick"]) == 0
    # exactly the files the demo promises (.ci/run checks the same list in a bare venv)
    assert sorted(p.name for p in out.iterdir()) == sorted(expected_files())
    assert len(expected_files()) == 13
    for name in ("additive", "nonlinear_accurate", "nonlinear_poor_steering",
                 "nonlinear_poor_velocity"):
        png = out / f"two_wheeled_{name}.png"
        assert png.stat().st_size > 10_000
    data = np.load(out / "two_wheeled.npz")
    assert data["additive"].shape[1:] == (101, 3)


def test_models_and_simulate(tmp_path, capsys):
    assert main(["models"]) == 0
    assert "bicycle_steered" in capsys.readouterr().out
    sim = tmp_path / "sim.toml"
    sim.write_text(
        "model = 'unicycle'\nintegrator = 'rk4'\n[params]\n"
        "[simulate]\ndt = 0.1\nsteps = 20\nu = [1.0, 0.2]\nparticles = 500\nseed = 3\n"
        "[noise]\nadditive_diag = [0.01, 0.01, 0.001]\n"
    )
    assert main(["simulate", str(sim), "--out", str(tmp_path / "o")]) == 0
    d = np.load(tmp_path / "o" / "sim.npz")
    model, kw, noise = load_simulation(sim)
    np.testing.assert_array_equal(d["trajectories"], model.rollout(noise=noise, **kw))
    assert (tmp_path / "o" / "sim.png").exists()
    sim.write_text("model = 'unicycle'\n[simulate]\nsteps = 3\nspeed = 2\n")
    assert main(["simulate", str(sim)]) == 2
    assert "unknown key" in capsys.readouterr().err


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "motioncore", "models"], capture_output=True,
                       text=True, check=True)
    assert "unicycle" in r.stdout


def test_version(capsys):
    import motioncore

    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"motioncore {motioncore.__version__}"
    assert motioncore.__version__ == "0.1.0"


def test_demo_fails_when_a_promised_file_is_missing(tmp_path, monkeypatch):
    from motioncore.demos import auv

    monkeypatch.setattr(auv, "FILES", (*auv.FILES, "never_written.png"))
    monkeypatch.setattr("motioncore.demos.DEMOS", ["auv"])
    assert main(["demo", "--out", str(tmp_path), "--quick"]) == 1
