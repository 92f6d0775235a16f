# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Markdown reports of an evaluation and of the robust protocol."""

import math
from typing import Dict, List, Sequence, Tuple


from symlabel_ros import metrics
from symlabel_ros.tables import markdown_table


def robust_markdown(report: Dict) -> str:
    """Render the robust report: a summary at 1 s, then every horizon of every change."""
    horizons = [f'{h} ms' for h in report['horizons_ms']]
    rows = report['changes']
    names = list(rows['none']['methods'])
    out = [f'# symlabel_eval: protocol robust, {report["windows"]} windows per change', '',
           f'{report["description"]}; {report["scale"]}. Errors of scaled bodies are '
           f'scaled back. MPJPE in mm, mean over actions. Random changes of draw '
           f'{report["draw"]} (`--draw`).', '',
           '## At 1 s: error and its ratio to the unchanged split', '']
    heads = ['change', 'kind'] + [f'{n} {f}' for n in names for f in metrics.FRAMES]
    table = []
    for change, row in rows.items():
        cells = [change, row['kind']]
        for name in names:
            for frame in metrics.FRAMES:
                value = row['methods'][name][frame][-1]
                ratio = report['ratios_1s'][name][frame].get(change)
                cells.append(f'{value:.1f}' + ('' if ratio is None else f' ({ratio:.3f})'))
        table.append(cells)
    out += markdown_table(heads, table, 'll' + 'r' * (len(heads) - 2)) + ['']
    titles = {'world': 'World frame', 'local': 'Pelvis-relative (local)'}
    for frame in metrics.FRAMES:
        out += [f'## Every horizon, {titles[frame]}', '']
        out += _table([((change, name), row['methods'][name][frame])
                       for change, row in rows.items() for name in names],
                      ['change', 'method'], horizons)
        out.append('')
    out += ['## Valid bodies under each change (bone-length error % at 1 s, deepest '
            'ankle below the floor in mm)', '']
    out += _table([((change, name), [row['methods'][name]['body']['bone_length_error_pct'][-1],
                                     row['methods'][name]['body']['below_floor_max_mm']])
                   for change, row in rows.items() for name in names],
                  ['change', 'method'], ['bones % at 1 s', 'below floor mm'], digits=2)
    out.append('')
    out += _robust_labels(rows, names)
    if report.get('skipped'):
        out += ['Skipped: ' + '; '.join(f'{n} ({why})'
                                        for n, why in report['skipped'].items()), '']
    return '\n'.join(out)


LABEL_COLUMNS = ['observed', 'forecast 0-1 s', 'repeat last', 'windows changing', 'recall',
                 'precision', 'false alarms']


def _label_cells(scores: Dict, lead: bool = False) -> List[float]:
    """Cells of LABEL_COLUMNS (after 'repeat last' the forecast's lead over it if ``lead``)."""
    change = scores['transitions_1s']
    accuracy = [scores['observed_accuracy'], scores['forecast_accuracy_1s'],
                scores['repeat_last_accuracy_1s']]
    if lead:
        accuracy.append(scores['forecast_accuracy_1s'] - scores['repeat_last_accuracy_1s'])
    return accuracy + [_or_nan(change.get(key)) for key in
                       ('windows_changing', 'recall', 'precision', 'false_alarms')]


def _labels_per_action(labelled: Dict) -> List[str]:
    """Tabulate the label scores over each action's windows (reports that have them)."""
    rows = sorted(((action, name), _label_cells(v)) for name, scores in labelled.items()
                  for action, v in scores.get('per_action', {}).items())
    if not rows:
        return []
    return ['## Labels per action', ''] + _table(rows, ['action', 'method'], LABEL_COLUMNS,
                                                 digits=3) + ['']


def _robust_labels(rows: Dict, names: Sequence[str]) -> List[str]:
    """Tabulate the label forecaster under each change: does it beat repeating the last label."""
    table = [((change, name), _label_cells(row['methods'][name]['labels'], lead=True))
             for change, row in rows.items() for name in names
             if 'labels' in row['methods'][name]]
    if not table:
        return []
    return ['## The labels under each change', '',
            'Frame accuracy of the observed labels and of the forecast over 0-1 s, beside '
            "repeating the method's last observed label, and the forecast's lead; recall and "
            'precision of the changes the forecast announces within 1 s, and the share of the '
            'windows without a change that announce one (false alarms). The truth is the '
            'label of the unchanged motion; where the change alters the motion (idle, '
            'onset), what the scheme reads in the changed window.', ''] + _table(
        table, ['change', 'method'], LABEL_COLUMNS[:3] + ['lead'] + LABEL_COLUMNS[3:],
        digits=3) + ['']


def _table(rows: Sequence[Tuple[Sequence[str], Sequence[float]]], heads: Sequence[str],
           columns: Sequence[str], digits: int = 1) -> List[str]:
    """Tabulate rows of (keys, values); a value with nothing to score (NaN) shows as '-'."""
    def cell(value: float) -> str:
        return '-' if math.isnan(value) else f'{value:.{digits}f}'
    return markdown_table(list(heads) + list(columns),
                          [list(keys) + [cell(v) for v in values] for keys, values in rows],
                          'l' * len(heads) + 'r' * len(columns))


def _or_nan(value) -> float:
    return float('nan') if value is None else value


def markdown(report: Dict) -> str:
    """Render the report as markdown tables (methods as rows, horizons as columns)."""
    horizons = [f'{h} ms' for h in report['horizons_ms']]
    methods = report['methods']
    out = [f'# symlabel_eval: protocol {report["protocol"]}, {report["windows"]} windows',
           '', f'{report["description"]}; {report["scale"]}.',
           "MPJPE in mm at the horizon's frame, the mean over actions of the per-action "
           'means (' + ', '.join(f'{a} {n}' for a, n in report['windows_per_action'].items())
           + ').', '']
    titles = {'world': 'World frame (global translation included)',
              'local': 'Pelvis-relative (local)'}
    for frame in metrics.FRAMES:
        out += [f'## MPJPE, {titles[frame]}', '']
        out += _table([((name,), entry[frame]) for name, entry in methods.items()],
                      ['method'], horizons)
        out.append('')
    for frame in metrics.FRAMES:
        out += [f'## MPJPE per action, {titles[frame]}', '']
        rows = [((action, name), entry['per_action'][action][frame])
                for action in report['windows_per_action']
                for name, entry in methods.items()]
        out += _table(rows, ['action', 'method'], horizons)
        out.append('')
    ranges = [f'{lo:g}-{hi:g} s' for lo, hi in report['npss_ranges_s']]
    out += ['## NPSS (lower is better)', '']
    out += _table([((name, frame), entry['npss'][frame])
                   for name, entry in methods.items() for frame in metrics.FRAMES],
                  ['method', 'joints'], ranges, digits=4)
    out.append('')
    out += ['## Valid bodies', '',
            'Mean bone-length error (%) against the observed person at each horizon; '
            'the deepest ankle below the lowest observed ankle (mm); every value finite.',
            '']
    out += _table([((name, f'{entry["body"]["below_floor_max_mm"]:.1f}',
                     'yes' if entry['body']['finite'] else 'NO'),
                    entry['body']['bone_length_error_pct'])
                   for name, entry in methods.items()],
                  ['method', 'below floor (mm)', 'finite'], horizons, digits=2)
    out.append('')
    labelled = {n: e['labels'] for n, e in methods.items() if 'labels' in e}
    if labelled:
        out += ['## Labels', '',
                'Frame accuracy of the observed labels and of the forecast over 0-1 s, '
                "beside repeating the method's last observed label; changes of the true "
                'label within 1 s: how many windows change, recall and precision of the '
                'changes the forecast announces, the share of the windows without a change '
                'that announce one (false alarms), the median timing error of the first '
                'change and the edit distance of the collapsed label sequences.', '']
        rows = [((name,), _label_cells(v) + [_or_nan(v['transitions_1s'][key]) for key in
                                             ('timing_error_s', 'edit_distance')])
                for name, v in labelled.items()]
        out += _table(rows, ['method'], LABEL_COLUMNS + ['timing error (s)', 'edit distance'],
                      digits=3)
        out.append('')
        out += _labels_per_action(labelled)
    if report.get('skipped'):
        out += ['Skipped: ' + '; '.join(f'{n} ({why})'
                                        for n, why in report['skipped'].items()), '']
    return '\n'.join(out)
