"""Learned policies from files (rsl-rl checkpoints, TorchScript, ONNX) and the policy interface
on every built-in and loaded policy.

The files are made by rsl-rl itself: an ``OnPolicyRunner`` on a tiny random vectorised
environment learns one iteration (so the observation normaliser holds real statistics), then
``save`` writes the checkpoint and ``export_policy_to_jit`` / ``export_policy_to_onnx`` the
exports, exactly as a training run would.
"""

from __future__ import annotations

import json
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from policies import BUILT_IN, Policy, load_policy, make_policy, policy_entry, policy_names
from policies.loading import METADATA_FILE, PolicyFileError, detect_format, write_metadata
from soccer_marl.tasks.game import game_layout
from soccer_marl.tasks.observations import DRIBBLE, RACING
from soccer_marl.walking.params import REQUEST_LIMITS

ACTIVATION = "tanh"  # not rsl-rl's default, so a loader that ignores metadata gets it wrong


class RandomVecEnv(VecEnv):
    """rsl-rl's environment interface over random observations (no simulation)."""

    def __init__(self, obs_size: int, num_actions: int = 3, num_envs: int = 4) -> None:
        self.num_envs, self.num_actions, self.max_episode_length = num_envs, num_actions, 8
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.device, self.cfg = "cpu", {}
        self.obs_size = obs_size
        self.generator = torch.Generator().manual_seed(0)
        self.obs = self._draw()

    def _draw(self) -> torch.Tensor:  # offset and scaled, so the normaliser matters
        return 3.0 * torch.randn(self.num_envs, self.obs_size, generator=self.generator) + 1.0

    def get_observations(self) -> TensorDict:
        return TensorDict({"policy": self.obs}, batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor):
        self.obs = self._draw()
        zeros = torch.zeros(self.num_envs)
        return (self.get_observations(), torch.randn(self.num_envs, generator=self.generator),
                zeros, {"time_outs": zeros})


def train_cfg(std_type: str = "scalar") -> dict:
    """A small PPO configuration in rsl-rl 5.x's layout."""
    net = {"class_name": "MLPModel", "hidden_dims": [16, 16], "activation": ACTIVATION,
           "obs_normalization": True}
    return {"num_steps_per_env": 4, "save_interval": 10,
            "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
            "algorithm": {"class_name": "PPO", "learning_rate": 3e-4, "num_learning_epochs": 1,
                          "num_mini_batches": 1, "schedule": "fixed", "entropy_coef": 0.0},
            "actor": {**net, "distribution_cfg": {"class_name": "GaussianDistribution",
                                                  "init_std": 0.5, "std_type": std_type}},
            "critic": net}


def make_runner(obs_size: int, num_actions: int = 3, std_type: str = "scalar"
                ) -> OnPolicyRunner:
    runner = OnPolicyRunner(RandomVecEnv(obs_size, num_actions), train_cfg(std_type), None,
                            "cpu")
    runner.learn(1)
    return runner


def reference(runner: OnPolicyRunner, obs: np.ndarray) -> np.ndarray:
    """The actions of rsl-rl's own inference policy (the Gaussian's mean)."""
    policy = runner.get_inference_policy("cpu")
    with torch.inference_mode():
        return policy(TensorDict({"policy": torch.from_numpy(obs)},
                                 batch_size=[len(obs)])).numpy()


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A racing actor's checkpoint (with and without metadata) and its two exports."""
    root = tmp_path_factory.mktemp("policies")
    runner = make_runner(RACING.size)
    out = {"runner": runner, "root": root}
    with_meta = root / "meta"
    with_meta.mkdir()
    runner.save(str(with_meta / "model_1.pt"), infos={"soccer_marl": {
        "task": "racing", "normalized_actions": True, "activation": ACTIVATION}})
    plain = root / "plain"
    plain.mkdir()
    runner.save(str(plain / "model_1.pt"))
    runner.export_policy_to_jit(str(root / "exported"), "policy.pt")
    runner.export_policy_to_onnx(str(root / "exported"), "policy.onnx")
    out.update(checkpoint=with_meta / "model_1.pt", plain=plain / "model_1.pt",
               jit=root / "exported" / "policy.pt", onnx=root / "exported" / "policy.onnx")
    return out


def observations(n: int = 5, size: int = RACING.size, seed: int = 1) -> np.ndarray:
    return (3.0 * np.random.default_rng(seed).standard_normal((n, size)) + 1.0).astype(
        np.float32)


@pytest.mark.parametrize("kind, fmt", [("checkpoint", "checkpoint"), ("jit", "torchscript"),
                                       ("onnx", "onnx")])
def test_each_format_acts_like_the_source_network(files, kind, fmt):
    policy = load_policy(files[kind], task="racing")
    assert policy.format == fmt and detect_format(files[kind]) == fmt
    assert policy.input_size == RACING.size and policy.normalized and policy.deterministic
    obs = observations()
    expected = reference(files["runner"], obs)
    assert not np.allclose(expected, expected[0])  # the sample is not degenerate
    batch = policy.act_batch(obs)
    assert batch.shape == (5, 3) and batch.dtype == np.float32
    np.testing.assert_allclose(batch, expected, atol=1e-5)
    np.testing.assert_allclose(policy.act(obs[2]), expected[2], atol=1e-5)
    assert policy.act_batch(obs[:0]).shape == (0, 3)


def test_activation_comes_from_metadata_else_a_warning(files):
    obs = observations()
    expected = reference(files["runner"], obs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_policy(files["checkpoint"])  # metadata embedded in the checkpoint's infos
    np.testing.assert_allclose(load_policy(files["plain"], activation=ACTIVATION)
                               .act_batch(obs), expected, atol=1e-5)
    with pytest.warns(UserWarning, match="records no activation"):
        guessed = load_policy(files["plain"])
    assert not np.allclose(guessed.act_batch(obs), expected, atol=1e-3)


def test_sidecar_metadata_and_overrides(files, tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "model_1.pt").write_bytes(files["plain"].read_bytes())
    write_metadata(folder, task="racing", normalized_actions=False, activation=ACTIVATION)
    policy = load_policy(folder / "model_1.pt")
    assert policy.normalized is False and policy.task == "racing"
    assert load_policy(folder / "model_1.pt", normalized=True).normalized is True
    with pytest.raises(PolicyFileError, match="racing policy"):
        load_policy(folder / "model_1.pt", task="dribble")
    (folder / METADATA_FILE).write_text(json.dumps({"activaton": "tanh"}))
    with pytest.raises(PolicyFileError, match="unknown policy metadata"):
        load_policy(folder / "model_1.pt")
    (folder / METADATA_FILE).write_text(json.dumps({"normalized_actions": "false"}))
    with pytest.raises(PolicyFileError, match="must be a bool"):
        load_policy(folder / "model_1.pt")


@pytest.mark.parametrize("kind", ["checkpoint", "jit", "onnx"])
def test_wrong_observation_size_is_a_clear_error(files, kind):
    with pytest.raises(PolicyFileError) as err:
        load_policy(files[kind], task="dribble", normalized=True,
                    **({"activation": ACTIVATION} if kind == "checkpoint" else {}))
    message = str(err.value)
    if kind == "checkpoint":  # its metadata says racing
        assert "racing policy" in message
    else:
        assert str(files[kind]) in message and "size 7" in message and "expected 17" in message
    policy = load_policy(files[kind], task="racing")
    with pytest.raises(ValueError, match=r"shape \(7,\)"):
        policy.act(np.zeros(DRIBBLE.size))


def test_observation_space_and_action_space_checks(files):
    from gymnasium import spaces

    with pytest.raises(PolicyFileError, match="expected 9"):
        load_policy(files["jit"], observation_space=spaces.Box(-1, 1, (9,)))
    with pytest.raises(ValueError, match="action space"):
        load_policy(files["jit"], task="racing", action_space=spaces.Box(-1, 1, (2,)))


def test_wrong_action_size_is_a_clear_error(tmp_path):
    runner = make_runner(RACING.size, num_actions=2)
    runner.save(str(tmp_path / "model.pt"))
    runner.export_policy_to_jit(str(tmp_path), "policy.pt")
    for name in ("model.pt", "policy.pt"):
        with pytest.raises(PolicyFileError, match="outputs 2 values, expected 3"):
            load_policy(tmp_path / name, task="racing", activation=ACTIVATION)


def test_files_that_are_not_policies(tmp_path, files):
    cases = {
        "random.pt": np.random.default_rng(0).bytes(4096),
        "notes.onnx": b"a text file, not a network\n" * 20,
        "empty.pt": b"",
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
    torch.save({"weights": torch.zeros(3), "epoch": 2}, tmp_path / "unrelated.pt")
    torch.save(torch.zeros(4, 4), tmp_path / "tensor.pt")
    with zipfile.ZipFile(tmp_path / "archive.pt", "w") as z:
        z.writestr("readme.txt", "hello")
    for name in [*cases, "unrelated.pt", "tensor.pt", "archive.pt"]:
        with pytest.raises(PolicyFileError) as err:
            load_policy(tmp_path / name, task="racing")
        assert str(tmp_path / name) in str(err.value), name
        assert "expected" in str(err.value), name
    with pytest.raises(PolicyFileError, match="directory"):
        load_policy(tmp_path, task="racing")


def test_missing_file(tmp_path):
    missing = tmp_path / "nowhere" / "model_9.pt"
    with pytest.raises(FileNotFoundError, match="nowhere/model_9.pt"):
        load_policy(missing)
    with pytest.raises(FileNotFoundError, match="model_9.pt"):
        make_policy(str(missing), task="racing")


def test_sampling_from_a_checkpoint(files):
    obs = observations(200)
    mean = reference(files["runner"], obs)
    a = load_policy(files["checkpoint"], deterministic=False, seed=3)
    b = load_policy(files["checkpoint"], deterministic=False, seed=3)
    sample = a.act_batch(obs)
    np.testing.assert_array_equal(sample, b.act_batch(obs))
    std = files["runner"].alg.get_policy().distribution.std_param.detach().numpy()
    np.testing.assert_allclose((sample - mean).std(axis=0), std, rtol=0.25)
    with pytest.raises(ValueError, match="mean action"):
        load_policy(files["onnx"], task="racing", deterministic=False)


def test_older_rsl_rl_checkpoint_layout(files, tmp_path):
    """rsl-rl 2.x: ``model_state_dict`` of ActorCritic (``actor.<i>``, ``std``) and the
    normaliser in ``obs_norm_state_dict``."""
    actor = torch.load(files["checkpoint"], weights_only=True)["actor_state_dict"]
    state = {k.replace("mlp.", "actor."): v for k, v in actor.items() if k.startswith("mlp.")}
    state["std"] = actor["distribution.std_param"]
    norm = {k.removeprefix("obs_normalizer."): v for k, v in actor.items()
            if k.startswith("obs_normalizer.")}
    torch.save({"model_state_dict": state, "obs_norm_state_dict": norm, "iter": 1,
                "infos": None}, tmp_path / "model_1.pt")
    obs = observations()
    policy = load_policy(tmp_path / "model_1.pt", task="racing", activation=ACTIVATION)
    np.testing.assert_allclose(policy.act_batch(obs), reference(files["runner"], obs),
                               atol=1e-5)


def test_make_policy_takes_files_and_speeds(files):
    loaded = make_policy(str(files["onnx"]), task="racing")
    assert loaded.format == "onnx"
    assert make_policy("go-straight").speed == make_policy("straight").speed == 0.5
    assert make_policy("go-straight=0.7").act(np.zeros(7))[0] == pytest.approx(0.7)
    with pytest.raises(ValueError, match="must be a number"):
        make_policy("go-straight=fast")


def _all_policies(files) -> list[tuple[str, Policy, int]]:
    sizes = {"dribble": DRIBBLE.size, "racing": RACING.size, "game": game_layout(1).size}
    policies = [(name, make_policy(name, seed=0), sizes[policy_entry(name).tasks[-1]])
                for name in BUILT_IN]
    policies += [(kind, load_policy(files[kind], task="racing"), RACING.size)
                 for kind in ("checkpoint", "jit", "onnx")]
    return policies


def test_policy_interface_on_every_policy(files):
    for name, policy, size in _all_policies(files):
        obs = observations(4, size)
        obs[:, DRIBBLE.index("z") if size == DRIBBLE.size else RACING.index("z")] = 0.3
        policy.reset()
        action = np.asarray(policy.act(obs[0]))
        # the game's actions carry a kick
        n = 5 if name in policy_names() and policy_entry(name).tasks == ("game",) else 3
        assert action.shape == (n,) and np.isfinite(action).all(), name
        batch = policy.act_batch(obs)
        assert batch.shape == (4, n) and np.isfinite(batch).all(), name
        assert isinstance(getattr(policy, "normalized", False), bool), name
        if name != "random":  # deterministic: one batch equals the rows one at a time
            policy.reset()
            rows = np.stack([policy.act(o) for o in obs])
            np.testing.assert_allclose(batch, rows, atol=1e-6, err_msg=name)


def test_loaded_policy_drives_the_racing_environment(files):
    import soccer_marl

    policy = load_policy(files["jit"], task="racing")
    env = soccer_marl.parallel_env(task="racing", normalized_actions=policy.normalized,
                                   max_steps=3)
    obs, _ = env.reset(seed=0)
    policy.reset()
    while env.agents:
        obs, *_ = env.step({"racer": policy.act(obs["racer"])})
    env.close()
    assert Path(policy.path).name == "policy.pt"


def test_metadata_embedded_in_exports(files, tmp_path):
    import onnx

    module = torch.jit.load(str(files["jit"]))
    meta = json.dumps({"task": "racing", "normalized_actions": False})
    torch.jit.save(module, str(tmp_path / "policy.pt"),
                   _extra_files={"soccer_marl.json": meta})
    model = onnx.load(str(files["onnx"]))  # its external weights are read in and saved inline
    model.metadata_props.add(key="soccer_marl", value=meta)
    onnx.save(model, str(tmp_path / "policy.onnx"))
    for name in ("policy.pt", "policy.onnx"):
        policy = load_policy(tmp_path / name)
        assert policy.normalized is False and policy.task == "racing", name
    with pytest.raises(PolicyFileError, match="racing policy"):
        load_policy(tmp_path / "policy.onnx", task="dribble")
    (tmp_path / "alone").mkdir()
    (tmp_path / "alone" / "policy.onnx").write_bytes(files["onnx"].read_bytes())
    with pytest.raises(PolicyFileError, match="ONNX Runtime cannot load"):  # no .onnx.data
        load_policy(tmp_path / "alone" / "policy.onnx", task="racing")


# -- broken files are refused at load time, not in act() ---------------------------------------
def _broken_checkpoint(source: Path, path: Path, change) -> Path:
    """``source`` with ``change`` applied to its actor's state dict, saved at ``path``."""
    data = torch.load(source, weights_only=True)
    change(data["actor_state_dict"])
    torch.save(data, path)
    return path


def _set(key: str, value) -> object:
    def change(state: dict) -> None:
        state[key] = value(state[key]) if callable(value) else value
    return change


def _nan_at(key: str) -> object:
    def change(state: dict) -> None:
        state[key] = state[key].clone()
        state[key].view(-1)[0] = float("nan")
    return change


@pytest.mark.parametrize("change, message", [
    (_set("mlp.0.weight", lambda w: w.tolist()), r"mlp\.0\.weight is a list, not a tensor"),
    (_set("mlp.4.bias", [0.0, 0.0, 0.0]), r"mlp\.4\.bias is a list, not a tensor"),
    (_set("obs_normalizer._mean", torch.zeros(1, 5)),
     r"normaliser's obs_normalizer\._mean has 5 values .*expected 7"),
    (_set("obs_normalizer._std", torch.ones(9)),
     r"normaliser's obs_normalizer\._std has 9 values .*expected 7"),
    (_set("obs_normalizer._std", -torch.ones(1, 7)), r"_std has negative values"),
    (_set("distribution.std_param", torch.ones(2)),
     r"distribution\.std_param has 2 values .*expected 3"),
    (_set("distribution.std_param", torch.zeros(3)), r"expected positive, finite values"),
    (_set("mlp.0.bias", torch.zeros(15)), r"mlp\.0\.bias has 15 values .*expected 16"),
    (_nan_at("mlp.2.weight"), r"mlp\.2\.weight holds NaN or infinite values"),
    (_nan_at("obs_normalizer._mean"), r"obs_normalizer\._mean holds NaN"),
], ids=["list-weight", "list-bias", "normaliser-mean-size", "normaliser-std-size",
        "normaliser-std-negative", "std-size", "std-zero", "bias-size", "nan-weight",
        "nan-normaliser"])
def test_broken_checkpoint_is_refused_at_load(files, tmp_path, change, message):
    path = _broken_checkpoint(files["checkpoint"], tmp_path / "model_1.pt", change)
    with pytest.raises(PolicyFileError, match=message) as err:
        load_policy(path, task="racing")
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)


def _onnx_file(path: Path, weight: np.ndarray, obs_size: int | str = "obs") -> Path:
    """A one-layer ONNX policy ``actions = obs @ weight`` with a dynamic batch; ``obs_size``
    a number or a symbolic name."""
    from onnx import TensorProto, helper, numpy_helper, save

    graph = helper.make_graph(
        [helper.make_node("MatMul", ["obs", "weight"], ["actions"])], "policy",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["batch", obs_size])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, ["batch", 3])],
        [numpy_helper.from_array(weight.astype(np.float32), "weight")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 9  # what ONNX Runtime reads
    save(model, str(path))
    return path


def test_onnx_with_a_symbolic_input_size_is_tried_at_load(tmp_path):
    weight = np.random.default_rng(0).standard_normal((RACING.size, 3))
    good = load_policy(_onnx_file(tmp_path / "good.onnx", weight), task="racing")
    obs = observations()
    limits = np.ones(3) if good.normalized else np.asarray(REQUEST_LIMITS)
    np.testing.assert_allclose(good.act_batch(obs), np.clip(obs @ weight, -limits, limits),
                               rtol=1e-5, atol=1e-5)  # clipped into the action box
    assert good.fixed_batch is None and good.input_size == RACING.size
    wrong = _onnx_file(tmp_path / "wrong.onnx", np.ones((DRIBBLE.size, 3)))
    with pytest.raises(PolicyFileError, match=r"does not run on observations\[1, 7\] \(the "
                                              r"racing task's observation size\)") as err:
        load_policy(wrong, task="racing")
    assert str(wrong) in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(PolicyFileError, match="cannot tell the observation size"):
        load_policy(wrong)  # neither the file nor the caller says the size


def test_nan_weights_in_exports_are_refused_at_load(files, tmp_path):
    weight = np.ones((RACING.size, 3))
    weight[2, 1] = np.nan
    with pytest.raises(PolicyFileError, match="ONNX weight 'weight' holds NaN"):
        load_policy(_onnx_file(tmp_path / "nan.onnx", weight), task="racing")
    module = torch.jit.load(str(files["jit"]))
    with torch.no_grad():
        next(p for p in module.parameters() if p.ndim == 2).view(-1)[3] = float("inf")
    torch.jit.save(module, str(tmp_path / "policy.pt"))
    with pytest.raises(PolicyFileError, match=r"holds NaN or infinite values") as err:
        load_policy(tmp_path / "policy.pt", task="racing")
    assert str(tmp_path / "policy.pt") in str(err.value)


def test_rsl_rl_vec_env_exits_cleanly():
    """Closed, or left for the garbage collector at interpreter exit: nothing on stderr (no
    "Exception ignored in ... __del__")."""
    import subprocess
    import sys

    code = ("from soccer_marl.adapters.rsl_rl import RslRlVecEnv\n"
            "env = RslRlVecEnv('racing', num_envs=1)\n"
            "env.close()\n"
            "left_open = RslRlVecEnv('racing', num_envs=1)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
