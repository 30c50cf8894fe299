"""The policy interface, the simple policies and the scripted dribbler."""

from __future__ import annotations

import numpy as np
import pytest

import policies
import soccer_marl
from policies import (
    BUILT_IN,
    Blocker,
    Frozen,
    GoStraight,
    RandomActions,
    ScriptedConfig,
    ScriptedDribbler,
    load_scripted_config,
    make_policy,
    policy_entry,
    policy_names,
    register_policy,
)
from policies.shipped import SHIPPED
from soccer_marl.config import read_yaml, to_dict
from soccer_marl.envs.infos import outcome_name
from soccer_marl.tasks.observations import DRIBBLE


def _obs(**values: float) -> np.ndarray:
    obs = np.zeros(DRIBBLE.size, dtype=np.float32)
    for name, value in values.items():
        obs[DRIBBLE.index(name)] = value
    return obs


def test_simple_policies_and_batches():
    assert Frozen().act(_obs()).tolist() == [0.0, 0.0, 0.0]
    assert GoStraight(0.4).act(np.zeros(7)).tolist() == pytest.approx([0.4, 0.0, 0.0])
    a, b = RandomActions(seed=3), RandomActions(seed=3)
    assert np.array_equal(a.act(None), b.act(None))
    batch = ScriptedDribbler().act_batch(np.stack([_obs(ball_x=0.3), _obs(ball_x=-1.0)]))
    assert batch.shape == (2, 3)
    assert Frozen().act_batch(np.zeros((0, DRIBBLE.size))).shape == (0, 3)
    with pytest.raises(ValueError, match="observations"):
        Frozen().act_batch(np.zeros(3))


@pytest.fixture
def registry(monkeypatch):
    """A scratch copy of the registry: registrations made in a test end with it."""
    monkeypatch.setattr(policies, "_REGISTRY", dict(policies._REGISTRY))


def test_make_policy():
    for name in BUILT_IN:
        assert callable(make_policy(name).act)
    assert isinstance(make_policy("policies:Frozen"), Frozen)
    with pytest.raises(ValueError, match="unknown policy 'wizard'"):
        make_policy("wizard")
    with pytest.raises(ValueError, match="cannot load"):
        make_policy("policies:Nothing")
    with pytest.raises(ValueError, match="not a policy"):
        make_policy(3)


def test_the_registry_holds_every_built_in():
    assert ("frozen", "scripted", "blocker", "pursuer", "guard", "scripted-player", "striker",
            "keeper", "straight", "go-straight", "random", *SHIPPED) == BUILT_IN
    assert policy_names()[:len(BUILT_IN)] == BUILT_IN
    kinds = {"frozen": Frozen, "scripted": ScriptedDribbler, "blocker": Blocker,
             "straight": GoStraight, "go-straight": GoStraight, "random": RandomActions}
    for name, kind in kinds.items():
        assert type(make_policy(name, seed=1, task="dribble")) is kind, name
        assert policy_entry(name).built_in
    assert policy_entry("scripted").tasks == policy_entry("blocker").tasks == ("dribble",)
    assert policy_entry("go-straight=0.7").name == "go-straight"
    a, b = make_policy("random", seed=4), make_policy("random", seed=4)
    assert np.array_equal(a.act(_obs()), b.act(_obs()))  # the seed reaches the factory


def test_shipped_learned_policies_load_by_name_for_their_task_only():
    from soccer_marl.tasks import ACTION_SIZES, POLICY_LAYOUTS

    for name, (task, _) in SHIPPED.items():
        policy = make_policy(name, task=task)
        action = policy.act(np.zeros(POLICY_LAYOUTS[task].size, dtype=np.float32))
        assert action.shape == (ACTION_SIZES[task],) and np.all(np.isfinite(action))
        other = "dribble" if task != "dribble" else "racing"
        with pytest.raises(ValueError, match=f"plays {task}, not {other}"):
            make_policy(name, task=other)


def test_a_typo_lists_the_names_and_suggests_the_closest():
    with pytest.raises(ValueError) as err:
        make_policy("scriptd")
    message = str(err.value)
    assert "did you mean 'scripted'?" in message and "\n" not in message
    assert all(name in message for name in BUILT_IN)
    with pytest.raises(ValueError, match="did you mean 'blocker'"):
        policy_entry("blocer")
    with pytest.raises(ValueError) as err:
        make_policy("zzzz")
    assert "did you mean" not in str(err.value)


@pytest.mark.parametrize("spec, message", [
    ("math:pi", r"'math:pi' names a float, not a factory"),
    ("math:sqrt", r"'math:sqrt': its factory cannot be called with no arguments"),
    ("json:dumps", r"'json:dumps': its factory cannot be called"),
    ("collections:OrderedDict", r"did not make a policy .*OrderedDict"),
    ("no_such_module_here:make", r"cannot load policy 'no_such_module_here:make'"),
    ("frozen=3", r"policy 'frozen' takes no '=value'"),
    ("go-straight=fast", r"must be a number"),
    ("go-straight=nan", r"must be a finite number"),
    ("go-straight=-inf", r"must be a finite number"),
])
def test_bad_specs_are_clear_value_errors(spec, message):
    with pytest.raises(ValueError, match=message):
        make_policy(spec)


def test_a_policy_is_refused_for_a_task_it_does_not_play():
    with pytest.raises(ValueError, match="'scripted' plays dribble, not racing"):
        make_policy("scripted", task="racing")
    with pytest.raises(ValueError, match="'blocker' plays dribble, not racing"):
        make_policy("blocker", task="racing")
    with pytest.raises(ValueError, match="unknown task 'soccer'"):
        make_policy("frozen", task="soccer")
    assert isinstance(make_policy("frozen", task="racing"), Frozen)


def test_register_policy(registry):
    made = []

    def factory(seed=None, arg=None):
        made.append((seed, arg))
        return GoStraight(float(arg or 0.3))

    register_policy("walker", factory, tasks=("racing",), description="walks")
    assert policy_names()[-1] == "walker" and not policy_entry("walker").built_in
    assert make_policy("walker", seed=5).speed == pytest.approx(0.3)
    assert make_policy("walker=0.6").speed == pytest.approx(0.6)
    assert made == [(5, None), (None, "0.6")]
    with pytest.raises(ValueError, match="plays racing, not dribble"):
        make_policy("walker", task="dribble")
    with pytest.raises(ValueError, match="already registered; pass replace=True"):
        register_policy("walker", Frozen)
    register_policy("walker", Frozen, replace=True)
    assert isinstance(make_policy("walker"), Frozen)
    register_policy("anything", lambda **kw: Frozen())  # **kwargs takes every keyword
    assert isinstance(make_policy("anything=1", seed=2, task="dribble"), Frozen)


def test_register_policy_refuses_bad_registrations(registry):
    with pytest.raises(ValueError, match="'scripted' is a built-in and cannot be replaced"):
        register_policy("scripted", Frozen, replace=True)
    for name in ("", " spaced", "a:b", "x=1", "dir/name", "model.pt"):
        with pytest.raises(ValueError, match="policy name"):
            register_policy(name, Frozen)
    with pytest.raises(ValueError, match="not callable"):
        register_policy("pi", 3.14)
    with pytest.raises(ValueError, match="tasks must be some of"):
        register_policy("chess", Frozen, tasks=("chess",))
    register_policy("broken", lambda: object())
    with pytest.raises(ValueError, match="'broken' did not make a policy"):
        make_policy("broken")
    assert "pi" not in policy_names() and "chess" not in policy_names()


def test_scripted_config_file_matches_the_code_defaults():
    assert to_dict(load_scripted_config()) == to_dict(ScriptedConfig())
    assert set(read_yaml("policies/scripted.yaml")) == set(to_dict(ScriptedConfig()))  # all


def test_scripted_dribbler_scores_against_a_frozen_opponent():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", max_steps=500)
    p = ScriptedDribbler()
    outcomes = []
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        p.reset()
        while env.agents:
            obs, _, _, _, infos = env.step({"blue": p.act(obs["blue"])})
        outcomes.append(outcome_name(infos["blue"]))
    env.close()
    assert "dribbled" in outcomes, outcomes


def test_scripted_dribbler_gets_past_the_blocker():
    """The blocker stands between the ball and the line the dribbler attacks; without kept
    decisions the dribbler faced it from alternating sides until the time limit."""
    from league.episodes import EpisodeRunner, EpisodeSpec

    runner = EpisodeRunner({"max_steps": 600})  # 60 s
    try:  # before: 2 dribbles and 6 time-outs in these 8 episodes
        ends = [runner.play(EpisodeSpec(0, seed, "scripted", "blocker", side))
                for seed in range(4) for side in ("blue", "red")]
    finally:
        runner.close()
    dribbles = sum(r.winner == "a" for r in ends)
    time_outs = sum(r.end == "time_limit" for r in ends)
    assert dribbles >= 4 and time_outs <= 1, [(r.end, r.winner) for r in ends]


def test_the_dribbler_benchmark_checks_its_aims_and_its_output_first(tmp_path, capsys,
                                                                     benchmark_script):
    bench = benchmark_script("scripted_dribbler")
    aims = bench.check_aims({"dribble_rate": 0.49, "time_out_rate": 0.3, "m": None},
                            [("dribble_rate", 0.5, 1.0), ("time_out_rate", 0.0, 0.3),
                             ("m", 0.4, 0.6)])
    assert [a["met"] for a in aims.values()] == [False, True, False]
    (tmp_path / "file").write_text("")
    assert bench.main(["--json", str(tmp_path / "file" / "out.json")]) == 2  # before any run
    assert "file is not a directory" in capsys.readouterr().err
    assert bench.main(["--json", str(tmp_path)]) == 2
    assert bench.RESULTS.name == "scripted_dribbler.json" and bench.RESULTS.parent.name == "results"
