"""The package as a user installs it: a wheel in a fresh venv outside the checkout, and an
editable install.

The sources the wheel needs (pyproject.toml, README.md, LICENSE, the packages and ``configs/``)
are copied to a temporary folder and built there, so the checkout gets no ``build/`` and the
wheel cannot lean on anything else in the tree. The venvs are made ``--without-pip`` and see
the site-packages folders of the interpreter that runs pytest, a venv or not, through a ``.pth``
file of plain paths (torch, MuJoCo and the other dependencies are not installed again; that
interpreter's pip and setuptools install into them). ``--system-site-packages`` would not do:
it gives the base interpreter's packages, not those of the venv pytest runs in. The ``.pth``
files in those folders are not run, so the checkout's own editable install (``pip install -e``)
is not seen there. The builds use that interpreter's setuptools (``--no-build-isolation``): the
``test`` extra asks for one with ``bdist_wheel`` built in. Everything runs from a working
directory outside the checkout with ``PYTHONPATH`` unset.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ("soccer_marl", "policies", "league")
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "configs", *PACKAGES)
TYPED = [f"{package}/py.typed" for package in PACKAGES]
#: Files a shipped policy brings (policies/shipped/): the package-data globs must take them.
SHIPPED = ("wheel-test.pt", "wheel-test.onnx", "wheel-test.onnx.data", "wheel-test.yaml",
           "policy_meta.json")


def _run(args: list[str | Path], cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1", MUJOCO_GL="egl")
    done = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)
    assert done.returncode == 0, (f"{' '.join(map(str, args))} exited {done.returncode}:\n"
                                  f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    return done


def _copy_sources(target: Path) -> Path:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    target.mkdir()
    for name in SOURCES:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, target / name, ignore=ignore)
        else:
            shutil.copy2(source, target / name)
    return target


def _site_dirs() -> list[str]:
    """The site-packages folders of the interpreter running the tests: a venv's own (and its
    base's where it was made with ``--system-site-packages``), the base's where it is no venv,
    and the user's site where that is on."""
    dirs = [*getattr(site, "getsitepackages", list)(),
            sysconfig.get_path("purelib"), sysconfig.get_path("platlib")]
    if site.ENABLE_USER_SITE:
        dirs.append(site.getusersitepackages())
    return [d for i, d in enumerate(dirs) if d not in dirs[:i] and Path(d).is_dir()]


def _venv(path: Path) -> Path:
    """A fresh venv that sees the running interpreter's packages, but not what their ``.pth``
    files add (the checkout's editable install of soccer_marl, policies and league)."""
    _run([sys.executable, "-m", "venv", "--without-pip", path], cwd=path.parent)
    python = path / "bin" / "python"
    purelib = _run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                   cwd=path.parent).stdout.strip()
    (Path(purelib) / "_outer_site_packages.pth").write_text("".join(
        f"{d}\n" for d in _site_dirs()))
    return python


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The sources' copy and the wheel built from it."""
    root = tmp_path_factory.mktemp("wheel")
    source = _copy_sources(root / "src")
    shipped = source / "policies" / "shipped"  # stand-ins for shipped policies and run cards
    shipped.mkdir(exist_ok=True)
    for name in SHIPPED:
        (shipped / name).write_bytes(b"stand-in\n")
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "--wheel-dir", root / "dist", source], cwd=root, timeout=180)
    (wheel,) = (root / "dist").glob("soccer_marl-*.whl")
    return {"root": root, "source": source, "wheel": wheel}


@pytest.fixture(scope="module")
def installed(built: dict[str, Path]) -> dict[str, Path]:
    """The wheel installed into a fresh venv, and a working directory outside the checkout."""
    python = _venv(built["root"] / "venv")
    _run([python, "-m", "pip", "install", "--no-deps", "--no-index", "--force-reinstall",
          built["wheel"]], cwd=built["root"])
    elsewhere = built["root"] / "elsewhere"
    elsewhere.mkdir()
    return {"python": python, "venv": built["root"] / "venv", "cwd": elsewhere}


def test_venv_sees_the_dependencies_but_not_the_checkout(tmp_path):
    """The venvs below see the packages of the interpreter running pytest (a venv's too), and
    not the checkout's editable install: the wheel and the editable install are tested alone."""
    python = _venv(tmp_path / "venv")
    code = ("import importlib.util as u, sys\n"
            "import gymnasium, mujoco, numpy, pip, setuptools, torch\n"
            "print(sys.prefix, *(u.find_spec(p) for p in ('soccer_marl', 'policies', 'league')))\n")
    out = _run([python, "-c", code], cwd=tmp_path).stdout.split()
    assert out == [str(tmp_path / "venv"), "None", "None", "None"], out


def test_pyproject_lists_every_package():
    """``packages`` is listed in pyproject.toml (``configs/`` is mapped in as
    ``soccer_marl.configs``, which discovery cannot find), data folders included (setuptools
    warns about unlisted ones): a new sub-package or data folder must be added."""
    from setuptools import find_namespace_packages
    from setuptools.config.pyprojecttoml import read_configuration

    listed = set(read_configuration(REPO / "pyproject.toml")["tool"]["setuptools"]["packages"])
    found = set(find_namespace_packages(str(REPO), include=[f"{p}*" for p in PACKAGES],
                                        exclude=["*__pycache__*", "*.egg-info*"]))
    found |= {"soccer_marl.configs"} | {
        "soccer_marl.configs." + ".".join(d.relative_to(REPO / "configs").parts)
        for d in (REPO / "configs").rglob("*") if d.is_dir() and d.name != "__pycache__"}
    assert found - listed == set(), "add these to [tool.setuptools] packages in pyproject.toml"
    assert listed - found == set(), "these packages in pyproject.toml are not in the tree"


def test_wheel_ships_every_module_config_and_marker(built):
    names = set(zipfile.ZipFile(built["wheel"]).namelist())
    source = built["source"]
    modules = {p.relative_to(source).as_posix() for package in PACKAGES
               for p in (source / package).rglob("*.py")}
    configs = {"soccer_marl/configs/" + p.relative_to(source / "configs").as_posix()
               for p in (source / "configs").rglob("*.yaml")}
    assert "soccer_marl/configs/env/dribble.yaml" in configs
    assert modules - names == set(), "modules missing from the wheel"
    assert configs - names == set(), "configs missing from the wheel"
    assert set(TYPED) - names == set(), "py.typed markers missing from the wheel"
    assert {f"policies/shipped/{n}" for n in SHIPPED} - names == set(), \
        "shipped policy files missing from the wheel"
    assert any(n.endswith(".dist-info/licenses/LICENSE") or n.endswith(".dist-info/LICENSE")
               for n in names), "LICENSE missing from the wheel"


def test_installed_wheel_runs_an_episode_outside_the_checkout(installed):
    code = """
import sys
from pathlib import Path
import league, policies, soccer_marl
from soccer_marl.config import CONFIG_DIR, load
from soccer_marl.physics_config import PhysicsConfig

venv = Path(sys.prefix).resolve()
for module in (soccer_marl, policies, league):
    assert venv in Path(module.__file__).resolve().parents, module.__file__
assert venv in Path(str(CONFIG_DIR / "physics.yaml")).resolve().parents, CONFIG_DIR
assert load(PhysicsConfig, "physics.yaml") == PhysicsConfig()

env = soccer_marl.parallel_env(task="dribble", opponent="scripted", max_steps=20)
obs, infos = env.reset(seed=0)
steps = 0
while env.agents:
    obs, rewards, terminations, truncations, infos = env.step({"blue": [0.3, 0.0, 0.0]})
    steps += 1
env.close()
assert 0 < steps <= 20, steps
print("episode", steps)
"""
    done = _run([installed["python"], "-c", code], cwd=installed["cwd"])
    assert "episode" in done.stdout


def test_installed_command_plays_a_tournament(installed):
    command = installed["venv"] / "bin" / "soccer-marl"
    done = _run([command, "tournament", "scripted", "scripted", "--episodes", "2", "--no-db"],
                cwd=installed["cwd"], timeout=180)
    assert "2 episodes" in done.stdout
    assert list(installed["cwd"].iterdir()) == [], "the command wrote into the working directory"


def test_editable_install_finds_the_configs(built, tmp_path):
    """``pip install -e`` (setuptools' editable finder): configs come from the source's
    ``configs/``, the code from the source's packages."""
    python = _venv(tmp_path / "venv")
    _run([python, "-m", "pip", "install", "--no-deps", "--no-build-isolation", "-e",
          built["source"]], cwd=tmp_path, timeout=180)
    code = ("import soccer_marl.config as c, policies\n"
            "print(c.__file__, policies.__file__, c.CONFIG_DIR)\n"
            "print(sorted(c.read_yaml('env/racing.yaml'))[:1])\n")
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    out = _run([python, "-c", code], cwd=cwd).stdout.split()
    source = str(built["source"])
    assert out[0].startswith(source) and out[1].startswith(source), out
    assert out[2] == str(built["source"] / "configs"), out
