# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one Markdown table writer."""

import pytest

from symlabel_ros.tables import markdown_table


def test_a_table_has_a_head_a_rule_by_alignment_and_a_row_each():
    lines = markdown_table(['method', 'mm'], [['zero velocity', '12.5'], ['model', 3]], 'lr')
    assert lines == ['| method | mm |', '| --- | ---: |', '| zero velocity | 12.5 |',
                     '| model | 3 |']


def test_alignment_must_name_every_column():
    with pytest.raises(ValueError, match='2 columns'):
        markdown_table(['a', 'b'], [], 'l')
    with pytest.raises(ValueError):
        markdown_table(['a'], [], 'c')
