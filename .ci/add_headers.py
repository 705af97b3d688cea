#!/usr/bin/env python3
# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Add the copyright header to the Python sources of walking_mpc, or check that they have it.

The header (STYLE 6, the license of package.xml) is two comment lines, after the shebang and
the encoding line where a file has them, before the module docstring::

    # Copyright 2026 walking_mpc developers
    # SPDX-License-Identifier: BSD-3-Clause

``python3 .ci/add_headers.py`` adds it to every file that lacks it (idempotent; files given
as arguments, default all of :data:`ROOTS`); ``--check`` lists the files without it and exits 1
if there are any. test/test_linters.py runs the check.
"""
import argparse
from pathlib import Path
import re
import sys

REPO = Path(__file__).resolve().parents[1]
ROOTS = ('walking_mpc', 'test', 'setup.py', '.ci')
HEADER = ('# Copyright 2026 walking_mpc developers\n'
          '# SPDX-License-Identifier: BSD-3-Clause\n')
COPYRIGHT = re.compile(r'# Copyright \d{4}(-\d{4})? \S.*\n'
                       r'# SPDX-License-Identifier: BSD-3-Clause\n')
PREAMBLE = re.compile(r'(#!.*\n)?(#.*coding[:=].*\n)?')
SKIP = {'build', 'install', 'log', '__pycache__', '.git'}


def sources(roots=ROOTS) -> list[Path]:
    """Return the ``.py`` files under ``roots`` (relative to the repository), sorted."""
    files = []
    for root in roots:
        path = REPO / root
        if path.is_file():
            files.append(path)
        else:
            files.extend(p for p in path.rglob('*.py') if not SKIP & set(p.parts))
    return sorted(files)


def has_header(text: str) -> bool:
    """Tell whether the header follows the shebang/encoding lines of ``text``."""
    return COPYRIGHT.match(text, PREAMBLE.match(text).end()) is not None


def add_header(text: str) -> str:
    """Return ``text`` with the header inserted after the shebang/encoding lines (if absent)."""
    if has_header(text):
        return text
    end = PREAMBLE.match(text).end()
    return text[:end] + HEADER + text[end:]


def main(argv=None) -> int:
    """Add or check the headers; the exit status is 1 when ``--check`` finds a file without."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--check', action='store_true', help='only list files without it')
    parser.add_argument('files', nargs='*', type=Path, help='default: every source file')
    args = parser.parse_args(argv)
    files = [f.resolve() for f in args.files] or sources()
    missing = []
    for path in files:
        text = path.read_text(encoding='utf-8')
        if has_header(text):
            continue
        missing.append(path)
        if not args.check:
            path.write_text(add_header(text), encoding='utf-8')
    for path in missing:
        print(('missing header: ' if args.check else 'added header: ')
              + str(path.relative_to(REPO)))
    return 1 if args.check and missing else 0


if __name__ == '__main__':
    sys.exit(main())
