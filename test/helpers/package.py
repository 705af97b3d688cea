# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The modules of the package and the imports between them, read from the source tree.

Nothing is imported: ``pkgutil.walk_packages`` imports every subpackage to recurse into it;
walking the directories with ``pkgutil.iter_modules`` instead keeps ``rclpy`` out of the caller
(the no-ROS check imports the core in a clean subprocess), and the import graph is read with
``ast``.
"""
import ast
from pathlib import Path
import pkgutil

from helpers.process import REPO

PACKAGE = REPO / 'walking_mpc'


def package_modules(exclude: tuple[str, ...] = ()) -> dict[str, Path]:
    """
    Map every module of ``walking_mpc`` (packages included) to its source file.

    :param exclude: Dotted prefixes to leave out with everything below them
        (``'walking_mpc.nodes'``).
    :return: ``{'walking_mpc.qp.objective': Path(.../objective.py), 'walking_mpc.qp':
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


def import_graph(lazy: bool = False) -> dict[str, set[str]]:
    """
    Read the imports between the modules of walking_mpc with ``ast`` (nothing runs).

    Without ``lazy``, only the imports that run at import time (the module body's, not those
    inside functions nor under ``if TYPE_CHECKING``); with ``lazy``, every import statement.
    ``from pkg import mod`` is an edge to ``pkg.mod`` when that is a module, to ``pkg``
    otherwise. The implicit import
    of a module's parent package is no edge: Python runs the parent's ``__init__`` first, so a
    package importing its own submodules forms no cycle.
    """
    paths = package_modules()
    modules = set(paths)
    graph = {}
    for name, path in paths.items():
        package = name if path.name == '__init__.py' else name.rpartition('.')[0]
        edges = set()
        tree = ast.parse(path.read_text(encoding='utf-8'))
        statements = (n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)))
        for node in statements if lazy else _top_level(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ''
                if node.level:
                    parts = package.split('.')
                    parent = '.'.join(parts[:len(parts) - node.level + 1])
                    base = f'{parent}.{base}' if base else parent
                targets = [f'{base}.{a.name}' if f'{base}.{a.name}' in modules else base
                           for a in node.names]
            for target in targets:
                while target and target not in modules:    # 'walking_mpc.x.Name' -> module
                    target = target.rpartition('.')[0]
                if target:
                    edges.add(target)
        edges.discard(name)
        graph[name] = edges
    return graph


def _top_level(tree: ast.Module):
    """Yield the import statements run at import time: body, try/except, non-typing ifs."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.Try):
            stack.extend(node.body + node.orelse + node.finalbody
                         + [n for h in node.handlers for n in h.body])
        elif isinstance(node, ast.If) and 'TYPE_CHECKING' not in ast.unparse(node.test):
            stack.extend(node.body + node.orelse)


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one import cycle of ``graph`` (depth-first search), or None."""
    state, path = {}, []

    def visit(name):
        state[name] = 'open'
        path.append(name)
        for dep in sorted(graph.get(name, ())):
            if state.get(dep) == 'open':
                return path[path.index(dep):] + [dep]
            if dep not in state:
                cycle = visit(dep)
                if cycle:
                    return cycle
        state[name] = 'done'
        path.pop()
        return None

    for name in sorted(graph):
        if name not in state:
            cycle = visit(name)
            if cycle:
                return cycle
    return None
