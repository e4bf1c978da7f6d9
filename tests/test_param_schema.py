"""One parameter schema per model: the Python config dataclasses against the core's.

The core states every model's parameters and defaults (``_core.model_params``, read from the
Rust parameter structs); each config dataclass must have the same fields with the same
defaults, and a model built by the core from no parameters must behave as one built from
the config's defaults. The presets are read by both faces from the same TOML files.
"""

import dataclasses
import math

import motioncore.models as mm
import numpy as np
import pytest
from motioncore import _core, config
from motioncore.errors import ArgumentTypeError, InvalidArgumentError

KINDS = list(_core.model_kinds())


def _flat(v):
    """A default as plain data: sequences (nested or not) as flat lists of floats."""
    if isinstance(v, (tuple, list)):
        out = []
        for x in v:
            out.extend(_flat(x) if isinstance(x, (tuple, list)) else [float(x)])
        return out
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    return float(v)


def _config_defaults(cls):
    out = {}
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            out[f.name] = _flat(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            out[f.name] = _flat(f.default_factory())
        else:
            out[f.name] = "<required>"
    return out


def test_every_core_kind_has_a_config():
    assert sorted(config.CONFIGS) == sorted(KINDS)
    with pytest.raises(ValueError, match="unknown model"):
        _core.model_params("trabant")


@pytest.mark.parametrize("kind", KINDS)
def test_config_fields_and_defaults_are_the_cores(kind):
    core = {k: _flat(v) for k, v in _core.model_params(kind).items()}
    py = _config_defaults(config.CONFIGS[kind])
    assert list(py) == list(core), f"{kind}: fields differ"
    differ = {k: (py[k], core[k]) for k in core if py[k] != core[k]}
    assert not differ, f"{kind}: (python, core) defaults differ: {differ}"


def _state(m):
    """A valid state for the model (unit quaternion, moving aircraft)."""
    x = np.linspace(0.1, 0.3, m.nx)
    if m.kind in ("rigid_body", "quadrotor", "fixed_wing"):
        x[6:10] = [0.0, 0.0, 0.0, 1.0]
    if m.kind == "fixed_wing":
        x[3] = 20.0
    return x


@pytest.mark.parametrize("kind", sorted(set(KINDS) - {"robot"}))
def test_the_core_default_model_is_the_config_default(kind):
    """Built from no parameters, from the schema's defaults and from the config's
    defaults, the core's model is the same (same right-hand side and Jacobians)."""
    cfg = config.CONFIGS[kind]()
    bare = _core.Model(kind, {})
    given = {k: v for k, v in _core.model_params(kind).items() if v is not None}
    models = [bare, _core.Model(kind, given), _core.Model(kind, cfg.params())]
    x = _state(bare)
    u = np.linspace(0.2, 0.4, bare.nu)
    ref = bare.deriv(x, u)
    assert np.all(np.isfinite(ref))
    for m in models[1:]:
        np.testing.assert_array_equal(m.deriv(x, u), ref)
        for a, b in zip(m.jacobians(x, u, 0.01), bare.jacobians(x, u, 0.01), strict=True):
            np.testing.assert_array_equal(a, b)


def test_diff_drive_default_is_the_turtlebot3_burger():
    # The documented default (docs/models/planar.md): r = 0.033 m, d = 0.160 m.
    m = _core.Model("diff_drive", {})
    w = np.array([2.0, 1.0])
    v, om = 0.033 * 3.0 / 2, 0.033 * 1.0 / 0.160
    np.testing.assert_allclose(m.deriv([0.0, 0.0, 0.0], w), [v, 0.0, om], rtol=1e-15)
    assert mm.DiffDrive().track == 0.160


def test_config_rules_are_the_cores():
    """A config is checked by the core's constructor: the message names the config's
    field, says what was expected and what came."""
    with pytest.raises(InvalidArgumentError,
                       match=r"^BicycleConfig\.wheelbase: expected a finite value > 0, got 0"):
        config.BicycleConfig(wheelbase=0.0)
    with pytest.raises(InvalidArgumentError, match=r"^PendulumConfig\.damping: expected"):
        config.PendulumConfig(damping=-1.0)
    with pytest.raises(InvalidArgumentError, match=r"^QuadrotorConfig\.rotor_speed_max: "):
        config.QuadrotorConfig(rotor_speed_min=10.0, rotor_speed_max=5.0)
    with pytest.raises(InvalidArgumentError, match=r"^SkidSteerConfig\.slip_left: "):
        config.SkidSteerConfig(slip_left=1.0)
    with pytest.raises(ArgumentTypeError, match=r"^SingleTrackConfig\.strict: expected a bool"):
        config.SingleTrackConfig(strict=1)
    with pytest.raises(InvalidArgumentError, match=r"^DiffDriveConfig\.track: give either"):
        config.DiffDriveConfig(track=0.3, half_track=0.15)
    # the same rule, the same words, from the core directly
    with pytest.raises(InvalidArgumentError, match=r"^track: give either"):
        _core.Model("diff_drive", {"track": 0.3, "half_track": 0.15})
    with pytest.raises(InvalidArgumentError, match="unknown parameter"):
        _core.Model("bicycle", {"wheel_base": 2.0})
    with pytest.raises(ArgumentTypeError, match="wheelbase: expected a number"):
        _core.Model("bicycle", {"wheelbase": "long"})
    with pytest.raises(ArgumentTypeError, match="wheelbase: expected a number"):
        _core.Model("bicycle", {"wheelbase": True})


@pytest.mark.parametrize("name", sorted(set(config.presets()) - {"puma560"}))
def test_presets_are_read_by_both_faces(name):
    """The core reads the same preset files: a preset given as parameters builds the same
    model whether Python or the core read the numbers."""
    mf = config.load_toml(config.PRESET_DIR / f"{name}.toml")
    assert _core.model_preset(name) == {k: _flat(v) if isinstance(v, (list, tuple)) else v
                                        for k, v in config.read_toml(
                                            config.PRESET_DIR / f"{name}.toml")["params"].items()}
    assert mf.config.kind in KINDS


def test_aerosonde_numbers_live_in_the_preset():
    toml = config.read_toml(config.PRESET_DIR / "aerosonde.toml")["params"]
    core = _core.model_params("fixed_wing")
    assert core == toml
    assert config.AEROSONDE == toml
    assert config.FixedWingConfig().params() == toml
    assert math.isclose(core["C_m_0"], -0.02338)
