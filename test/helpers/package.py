# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The modules of the package, found from its source tree without importing any of them.

``pkgutil.walk_packages`` imports every subpackage to recurse into it; walking the
directories with ``pkgutil.iter_modules`` instead keeps ``rclpy`` out of the caller (the no-ROS
check imports the core in a clean subprocess, the import-graph test reads sources only).
"""
from pathlib import Path
import pkgutil

from helpers.process import REPO

PACKAGE = REPO / 'walking_mpc'


def package_modules(exclude: tuple[str, ...] = ()) -> dict[str, Path]:
    """
    Map every module of ``walking_mpc`` (packages included) to its source file.

    :param exclude: Dotted prefixes to leave out with everything below them
        (``'walking_mpc.nodes'``).
    :return: ``{'walking_mpc.qp.problem': Path(.../problem.py), 'walking_mpc.qp':
        Path(.../qp/__init__.py), ...}``, sorted by name.
    """
    found = {'walking_mpc': PACKAGE / '__init__.py'}
    stack = [('walking_mpc', PACKAGE)]
    while stack:
        prefix, directory = stack.pop()
        for info in pkgutil.iter_modules([str(directory)]):
            name = f'{prefix}.{info.name}'
            if any(name == e or name.startswith(e + '.') for e in exclude):
                continue
            if info.ispkg:
                found[name] = directory / info.name / '__init__.py'
                stack.append((name, directory / info.name))
            else:
                found[name] = directory / f'{info.name}.py'
    return dict(sorted(found.items()))
