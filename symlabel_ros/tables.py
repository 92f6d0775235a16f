# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one Markdown table writer of every report (eval, model card, bag report, labels)."""

from typing import Iterable, List, Sequence

_RULES = {'l': ' --- |', 'r': ' ---: |'}


def markdown_table(heads: Sequence[str], rows: Iterable[Sequence], align: str) -> List[str]:
    """
    Return the lines of a Markdown table; ``align`` has 'l' or 'r' for each column.

    Cells are written as they are (format numbers before).
    """
    if len(align) != len(heads) or set(align) - set(_RULES):
        raise ValueError(f'align needs l or r for each of {len(heads)} columns, got {align!r}')
    lines = ['| ' + ' | '.join(heads) + ' |', '|' + ''.join(_RULES[a] for a in align)]
    lines += ['| ' + ' | '.join(str(cell) for cell in row) + ' |' for row in rows]
    return lines
