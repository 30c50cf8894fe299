"""The CMA-ES walk tuner: parameter scaling and a tiny end-to-end run that writes a YAML."""

import numpy as np
import pytest

from soccer_marl.walking.params import WalkParams, load_walk_params
from soccer_marl.walking.tuning import BOUNDS, TuneConfig, from_unit, to_unit, tune


def test_unit_scaling_round_trips_and_clips():
    base = from_unit(np.linspace(0.1, 0.9, len(BOUNDS)), load_walk_params())
    np.testing.assert_allclose(to_unit(base), np.linspace(0.1, 0.9, len(BOUNDS)))
    back = from_unit(to_unit(base), base)
    assert back == pytest.approx(base) or all(
        getattr(back, k) == pytest.approx(getattr(base, k)) for k in BOUNDS)
    low = from_unit(np.full(len(BOUNDS), -5.0), base)
    assert all(getattr(low, k) == pytest.approx(lo) for k, (lo, _) in BOUNDS.items())


def test_bounds_name_real_parameters():
    fields = set(WalkParams.__dataclass_fields__)
    assert set(BOUNDS) <= fields
    assert all(lo < hi for lo, hi in BOUNDS.values())


def test_tiny_tuning_run_writes_loadable_parameters(tmp_path):
    out = tmp_path / "tuned.yaml"
    seen = []
    params, score = tune(load_walk_params(), out,
                         TuneConfig(generations=1, popsize=2, workers=1, final_seeds=1),
                         progress=lambda gen, median, best: seen.append(gen))
    assert seen == [0]
    assert np.isfinite(score)
    loaded = load_walk_params(str(out))
    assert loaded == params
    assert out.read_text().startswith("# CMA-ES tuned walk")
    assert not list(tmp_path.glob("*.tmp"))
