# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Packaging: the pinned versions, the CI command, and the data files of a wheel.

``constraints.txt`` pins the solver stack so that CI and a fresh clone resolve the same wheels
(REVIEW §3.8: a ProxQP path of the IK was non-deterministic across unpinned installs).
"""
from importlib import metadata
from pathlib import Path
import re

REPO = Path(__file__).resolve().parents[1]


def pins() -> dict[str, str]:
    out = {}
    for line in (REPO / 'constraints.txt').read_text(encoding='utf-8').splitlines():
        line = line.split('#', 1)[0].strip()
        if line:
            name, version = line.split('==')
            out[name.strip()] = version.strip()
    return out


def test_ci_runs_the_readme_test_command_word_for_word():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    command = next(ln for ln in readme.splitlines()
                   if ln.startswith('python3 -m pip install') and "'.[test]'" in ln)
    assert '-c constraints.txt' in command
    assert command in (REPO / '.ci' / 'run').read_text(encoding='utf-8').splitlines()


def test_every_pin_is_a_requirement_and_installed_at_its_version():
    setup = (REPO / 'setup.py').read_text(encoding='utf-8')
    assert pins()
    for name, version in pins().items():
        assert re.search(rf"'{re.escape(name)}(['>=<~!\[])", setup), name
        assert metadata.version(name) == version, (name, metadata.version(name), version)


def setup_kwargs(monkeypatch) -> dict:
    """The keyword arguments setup.py passes to ``setup()`` (run in the repository)."""
    import setuptools
    got = {}
    monkeypatch.setattr(setuptools, 'setup', lambda **kw: got.update(kw))
    monkeypatch.chdir(REPO)
    exec(compile((REPO / 'setup.py').read_text(encoding='utf-8'), 'setup.py', 'exec'),
         {'__name__': '__main__'})
    return got


def test_data_files_hold_every_config_and_plan_file(monkeypatch):
    """`plan_file: plans/forward.yaml` resolves in an install: share/walking_mpc/config/plans."""
    installed = {f'{target}/{Path(f).name}' for target, files in
                 setup_kwargs(monkeypatch)['data_files'] for f in files}
    config = [p for p in sorted((REPO / 'config').rglob('*')) if p.is_file()]
    assert any(p.parent.name == 'plans' for p in config)
    for path in config:
        rel = path.relative_to(REPO / 'config').as_posix()
        assert f'share/walking_mpc/config/{rel}' in installed, rel
    assert 'share/walking_mpc/package.xml' in installed
