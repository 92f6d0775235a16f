# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The shipped numbers: results/eval.json comes from the bundled weights, the card from it."""

import json
from pathlib import Path

import pytest

from symlabel_ros import evaluation, model_card
from symlabel_ros.predictor import BUNDLED_MODEL

RESULTS = Path(__file__).resolve().parents[1] / 'results' / 'eval.json'


def test_shipped_evaluation_is_what_the_bundled_weights_give(cmu_root, tmp_path):
    shipped = json.loads(RESULTS.read_text())
    fresh = tmp_path / 'eval.json'
    assert evaluation.main(['--data', str(cmu_root), '--split', 'test', '--json', str(fresh),
                            '--model', str(BUNDLED_MODEL), '--ablation',
                            str(BUNDLED_MODEL.with_name('no_labels.pt'))]) == 0
    fresh = json.loads(fresh.read_text())
    assert fresh['windows'] == shipped['windows'] == 363
    for method in ('symlabel', 'symlabel_no_labels', 'zero_velocity', 'constant_velocity'):
        for frame in ('world', 'local'):
            assert fresh['methods'][method][frame] == pytest.approx(
                shipped['methods'][method][frame], abs=0.1), (method, frame)


def test_card_quotes_the_report_and_checks_the_targets(cmu_root, tmp_path):
    card = model_card.model_card(BUNDLED_MODEL, RESULTS, cmu_root)
    report = json.loads(RESULTS.read_text())
    world = report['methods']['symlabel']['world']
    assert '| symlabel | world | ' + ' | '.join(f'{v:.1f}' for v in world) + ' |' in card
    assert 'Targets of the issue, checked:' in card
    assert 'mocap.cs.cmu.edu' in card
    assert card.count('beats both baselines from 160 ms on') == 2


def test_a_target_line_says_the_closest_margin_or_every_miss():
    assert model_card._check('beats x', [50.0, 90.0], [80.0, 95.0], [160, 320], 'world') == (
        '- beats x, world: met (closest: 320 ms, 90.0 vs 95.0)')
    assert model_card._check('beats x', [50.0, 96.0], [80.0, 95.0], [160, 320], 'local') == (
        '- beats x, local: missed (320 ms: 96.0 > 95.0)')


def test_card_gives_the_verdict_over_seeds(cmu_root):
    """Issue 13: labels against no labels over the seeds' reports, with the verdict."""
    runs = [RESULTS, RESULTS.with_name('eval_long.json')] + sorted(
        (RESULTS.parent / 'seeds').glob('*.json'))
    card = model_card.model_card(BUNDLED_MODEL, RESULTS, cmu_root, seed_jsons=runs)
    section = card.split('## Labels against no labels over seeds')[1].split('\n## ')[0]
    seeds = 1 + len(list((RESULTS.parent / 'seeds').glob('*_strided.json')))
    for ms in (560, 1000):
        assert f'| {ms} ms (strided, {seeds} seeds) | World frame |' in section
    for ms in (2000, 4000):
        assert f'| {ms} ms (long, {seeds} seeds) | Pelvis-relative |' in section
    assert section.count('labels ahead') + section.count('ablation ahead') + section.count(
        'within the seed spread') == 8


def test_card_gives_the_warm_up_and_cluster_sweeps_over_seeds(cmu_root):
    """Issue 13: each trained w and k over its seeds, the bundled model's w among them."""
    sweep = sorted((RESULTS.parent / 'warmup').glob('w*.json'))
    clusters = sorted((RESULTS.parent / 'clusters').glob('k*.json'))
    card = model_card.model_card(BUNDLED_MODEL, RESULTS, cmu_root, warmup_jsons=sweep,
                                 cluster_jsons=clusters)
    section = card.split("## The paper's warm-up and clusters over seeds")[1]
    bundled = model_card.Predictor.load(BUNDLED_MODEL).training_info['config']['warmup']
    trained = {model_card.seeds.setting_of(p) for p in sweep}
    assert f'w = {bundled}' in trained
    for setting in trained:
        assert f'| {setting} | 3 |' in section, setting
    assert 'World frame at 1000 ms (test): best w = ' in section
    clusters_part = section.split('Label clusters k')[1]
    for setting in {model_card.seeds.setting_of(p) for p in clusters}:
        assert f'| {setting} | 3 |' in clusters_part, setting
    assert 'Pelvis-relative at 1000 ms (test): best k = ' in clusters_part
