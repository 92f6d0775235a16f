# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Check that every Python file starts with the project's copyright header.

ament_copyright has no PyPI wheel, so this is a small stand-in for it. The header is the
two lines of HEADER below, optionally preceded by a shebang line.
"""

from pathlib import Path

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
HEADER = [
    '# Copyright 2026 The symlabel_ros Authors',
    '# SPDX-License-Identifier: Apache-2.0',
]
CHECKED = ['setup.py', 'symlabel_ros', 'test', 'launch']


def python_files():
    """Yield the .py files to check, skipping folders that start with '.' or '_'."""
    for name in CHECKED:
        path = PACKAGE_ROOT / name
        if path.is_file():
            yield path
        elif path.is_dir():
            for file in sorted(path.rglob('*.py')):
                parts = file.relative_to(PACKAGE_ROOT).parts[:-1]
                if not any(part[0] in '._' for part in parts):
                    yield file


def has_header(path):
    """Return whether the file starts with HEADER (after an optional shebang)."""
    lines = path.read_text(encoding='utf-8').splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    return lines[:len(HEADER)] == HEADER


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    files = list(python_files())
    assert files, 'no Python files found under %s' % PACKAGE_ROOT
    offenders = [str(f.relative_to(PACKAGE_ROOT)) for f in files if not has_header(f)]
    assert not offenders, \
        'These files do not start with the header\n%s\n:\n%s' % (
            '\n'.join(HEADER), '\n'.join(offenders))
