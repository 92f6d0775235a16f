# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The benchmark's and the soak's markdown pages, and the soak's verdict.

``markdown`` renders what ``symlabel_bench`` measured (results/benchmark.md);
``soak_markdown`` the soak's samples over time and its verdict against issue 16's
targets (results/soak.md). Missing figures (a node that does not report a value, a
section not run) show as '-'.
"""

from pathlib import Path
from typing import Dict, List

from symlabel_ros.bench.timing import find_row, PATHS, TARGETS_MS
from symlabel_ros.tables import markdown_table

NODE_P99_TARGETS_MS = {8: 20.0, 4: 12.0}  # stamp to publication, 50 Hz, every output
NODE_RSS_TARGET_MB = 600.0
SOAK_RSS_GROWTH_MB = 5.0   # after the first minute
SOAK_SETTLED_S = 60.0


def _value(value, digits: int = 1, unit: str = '') -> str:
    if value is None:
        return '-'
    if isinstance(value, float):
        return f'{value:.{digits}f}{unit}'
    return f'{value}{unit}'


def _pair(first, second, digits: int = 1) -> str:
    if first is None and second is None:
        return '-'
    return f'{_value(first, digits)} / {_value(second, digits)}'


def _cell(row, key='p99_ms'):
    return '-' if row is None else f'{row["median_ms"]:.2f} / {row[key]:.2f}'


def markdown(results: Dict) -> str:
    """Render the results as markdown tables."""
    m = results['machine']
    out = ['# symlabel_bench', '',
           f'Measured {m["time_utc"]} UTC on {m["cpus"]} CPUs ({m["cpu"]}), torch '
           f'{m["torch"]}, load average {m["load_average_1_5_15"]} at the end.', '']
    if results.get('note'):
        out += [results['note'], '']
    section = results.get('predictor')
    if section:
        rows = section['rows']
        out += ['## Predictor: milliseconds per forecast, median / p99', '',
                "'after': the shipped path, the numpy engine (`engines.numpy_net.NumpyNet`) "
                "with its GRU loops compiled (`engines/gru_loops.c`); 'numpy': the same "
                'engine with the loops in numpy (the shipped path before the compiled loops); '
                "'torch': `SymLabelNet.forecast` (torch.gru_cell loops, the engine of "
                "GPUs and of training's validation); 'before': "
                '`reference.reference_forecast`, the eager path it all started from (same '
                'weights, one `nn.GRU` call per step). Wall time of `Predictor.forecast` '
                '(model frame in and out included) after warm-up; the paths are timed '
                'call by call in turn, so that all see the same machine. Threads: of '
                "torch and of numpy's BLAS.", '']
        keys = sorted({(r['model'], r['threads']) for r in rows},
                      key=lambda k: (k[0] != 'default', k[1]))
        persons = sorted({r['persons'] for r in rows})
        horizons = sorted({r['horizon_s'] for r in rows})
        heads = [f'{p} person{"s" if p > 1 else ""}, {h:g} s' for h in horizons
                 for p in persons]
        table = []
        for model, n_threads in keys:
            for path in PATHS:
                table.append([model, n_threads, path] + [
                    _cell(find_row(rows, model=model, threads=n_threads, path=path,
                                   persons=p, horizon_s=h))
                    for h in horizons for p in persons])
            ratios = []
            for h in horizons:
                for p in persons:
                    a = find_row(rows, model=model, threads=n_threads, path='after',
                                 persons=p, horizon_s=h)
                    b = find_row(rows, model=model, threads=n_threads, path='before',
                                 persons=p, horizon_s=h)
                    ratios.append('-' if not (a and b) else
                                  f'{b["median_ms"] / a["median_ms"]:.1f}x / '
                                  f'{b["p99_ms"] / a["p99_ms"]:.1f}x')
            table.append([model, n_threads, 'speed-up'] + ratios)
        out += markdown_table(['model', 'threads', 'path'] + heads, table,
                              'lrl' + 'r' * len(heads)) + ['']
        targets = []
        for count, target in TARGETS_MS.items():
            best = [r for r in rows if r['model'] == 'default' and r['path'] == 'after'
                    and r['persons'] == count and r['horizon_s'] == 1.0]
            if best:
                row = min(best, key=lambda r: r['p99_ms'])
                verdict = 'met' if row['p99_ms'] <= target else 'NOT met'
                targets.append(f'- {count} person{"s" if count > 1 else ""}, 1 s: p99 '
                               f'{row["p99_ms"]:.2f} ms at {row["threads"]} thread(s), '
                               f'target {target:g} ms: {verdict}')
        if targets:
            out += ['Targets (default model):', ''] + targets + ['']
        table = []
        for name, entry in section['models'].items():
            cfg = entry['config']
            sizes = (f'TCN {cfg["tcn_channels"]}, f_F {cfg["forecaster_hidden"]}, e_L '
                     f'{cfg["label_encoder_hidden"]}, e_P {cfg["pose_encoder_hidden"]}')
            table.append([name, Path(entry['weights']).name, f'{entry["parameters"]:,}',
                          entry['parameter_mb'], entry['load_ms'], sizes,
                          'yes' if entry.get('compiled_loops') else 'no'])
        out += markdown_table(['model', 'weights', 'parameters', 'MB', 'load ms', 'config',
                               'compiled loops'], table, 'llrrrll') + ['']
        same = ', '.join(f'{k}: max |after - before| {v["max_abs_pose_difference_m"]:.2e} m, '
                         f'labels {"equal" if v["labels_equal"] else "DIFFER"}'
                         for k, v in section['same_function'].items())
        mem = section['memory']
        out += [f'Same function: {same}.', '',
                f'Memory of the benchmark process after the predictor runs: RSS '
                f'{mem.get("rss_mb")} MB, peak {mem.get("max_rss_mb")} MB (torch, all '
                'models, CMU data).', '']
    node = results.get('node')
    if node:
        out += _node_markdown(node)
    guard = results.get('guard')
    if guard:
        out += ['## Guard: milliseconds per forecast cloud (`collision.assess`)', '',
                'The current pose and 1 s of forecast frames per person against 10 robot '
                'parts (5 spheres, 5 capsules). Target: p99 at most 1 ms for 8 persons.', '']
        out += markdown_table(['persons', 'robot parts', 'median', 'p99'], [
            [r['persons'], r['robot_parts'], f'{r["median_ms"]:.3f}', f'{r["p99_ms"]:.3f}']
            for r in guard['rows']], 'rrrr') + ['']
    accuracy = results.get('accuracy')
    if accuracy:
        report = accuracy['report']
        horizons = report['horizons_ms'] or []
        out += ['## Accuracy beside the speed (MPJPE mm, world / local)', '',
                f'Source: {accuracy["source"]}; {report["windows"]} windows.', '']
        out += markdown_table(['method'] + [f'{h} ms' for h in horizons], [
            [name] + [f'{w:.1f} / {loc:.1f}' for w, loc in zip(entry['world'], entry['local'])]
            for name, entry in report['methods'].items()], 'l' + 'r' * len(horizons))
        if 'max_abs_pose_difference_m' in report:
            out += ['', 'Largest pose difference between the optimised and the reference '
                    f'path over these windows: {report["max_abs_pose_difference_m"]:.2e} m.']
        if report.get('skipped'):
            out += ['', 'Skipped: ' + '; '.join(f'{k} ({v})'
                                                for k, v in report['skipped'].items())]
        out.append('')
    return '\n'.join(out)


def _node_markdown(node: Dict) -> List[str]:
    out = ['## Node end to end, every output subscribed (k4a markers, real CMU walking)', '',
           'Every output subscribed, as an RViz session does: ~/forecast/points, '
           '~/forecast/trajectory, ~/labels, ~/markers and /diagnostics (raw '
           'subscriptions: the node builds and sends every message). Inputs are stamped '
           'with their tick on a steady clock and published at it; latency from that stamp '
           "to the forecast cloud's arrival here (receipt) and to its publication (its DDS "
           'source timestamp). Forecasts/s: point clouds of measured inputs per second, '
           "against the input rate. From the node's /diagnostics: skipped (inputs left "
           'unforecast because newer input overtook them), forecast age (median of its '
           "1 s windows' medians / worst window p99) and inference restarts; '-' where the "
           "node does not report them. CPU (% of one core) and RSS of the node's process "
           'tree (with its inference process). '
           f'{node.get("warmup_s", 3):g} s of warm-up before each row\'s '
           f'{node.get("seconds", "-")} s.', '']
    table = []
    for run in node['runs']:
        rec = run.get('latency_to_receipt') or {}
        pub = run.get('latency_to_publication') or {}
        rates = run.get('output_messages_per_s', {})
        table.append([
            run.get('omp_num_threads', '-'), f'{run["rate_hz"]:g}', run['persons'],
            run.get('inputs_published'),
            f'{_value(run.get("forecasts_per_s"), 1)} of {run["rate_hz"]:g}',
            _value(run.get('skipped_forecasts')),
            _pair(rec.get('median_ms'), rec.get('p99_ms')),
            _pair(pub.get('median_ms'), pub.get('p99_ms')),
            _pair(run.get('forecast_age_median_ms'), run.get('forecast_age_p99_ms')),
            _value(run.get('inference_restarts')), _value(run.get('node_cpu_percent')),
            _value(run.get('node_rss_mb')), _pair(rates.get('trajectory'), rates.get('markers')),
            (run.get('diagnostics_last') or {}).get('message', '-')])
    out += markdown_table(
        ['OMP threads', 'input Hz', 'persons', 'inputs', 'forecasts/s', 'skipped',
         'receipt latency median / p99 ms', 'publication latency median / p99 ms',
         'forecast age median / p99 ms', 'restarts', 'node CPU %', 'node RSS MB',
         'trajectory / markers msgs/s', 'diagnostics'], table, 'l' + 'r' * 12 + 'l')
    out += [''] + ['Targets (issue 17, every output subscribed, 50 Hz):', '']
    for persons, target in NODE_P99_TARGETS_MS.items():
        out.append('- ' + _node_target(node['runs'], persons, target))
    rss = [r['node_rss_mb'] for r in node['runs'] if r.get('node_rss_mb')]
    if rss:
        out.append(f'- node RSS at most {max(rss):.1f} MB, target under '
                   f'{NODE_RSS_TARGET_MB:g} MB: '
                   f'{"met" if max(rss) < NODE_RSS_TARGET_MB else "NOT met"}')
    return out + ['']


def _node_target(runs: List[Dict], persons: int, target: float) -> str:
    """Say whether the 50 Hz row of ``persons`` met its target (each OMP setting)."""
    rows = [r for r in runs if r['persons'] == persons and r['rate_hz'] == 50]
    if not rows:
        return f'{persons} persons at 50 Hz: not measured'
    verdicts = []
    for row in rows:
        p99 = (row.get('latency_to_publication') or {}).get('p99_ms')
        every = row.get('forecast_messages') == row.get('inputs_published')
        met = p99 is not None and p99 <= target and (persons != 8 or every)
        verdicts.append(f'p99 {_value(p99, 2)} ms (target {target:g})'
                        + (f', {row["forecast_messages"]} of {row["inputs_published"]} inputs '
                           'forecast (target all)' if persons == 8 else '')
                        + f': {"met" if met else "NOT met"}')
    return f'{persons} persons at 50 Hz: ' + '; '.join(verdicts)


def soak_verdict(result: Dict, growth_limit_mb: float = SOAK_RSS_GROWTH_MB,
                 settled_s: float = SOAK_SETTLED_S) -> Dict:
    """
    Judge a soak against issue 16: RSS growth after the first minute, phantom persons.

    Growth: the largest RSS of the samples from ``settled_s`` on, less the first of them
    (judged where the soak ran at least twice ``settled_s``). Phantoms: the most persons
    the node tracked beyond those present (never more than 0 to pass).
    """
    samples = result['samples']
    later = [s for s in samples if s['t_s'] >= settled_s and s.get('rss_mb')]
    verdict: Dict = {}
    if result['config']['seconds'] >= 2 * settled_s and len(later) >= 2:
        base = later[0]['rss_mb']
        growth = round(max(s['rss_mb'] for s in later) - base, 1)
        verdict['rss'] = {'judged': True, 'from_s': later[0]['t_s'], 'from_mb': base,
                          'max_growth_mb': growth,
                          'end_growth_mb': round(later[-1]['rss_mb'] - base, 1),
                          'limit_mb': growth_limit_mb, 'met': growth < growth_limit_mb}
    else:
        verdict['rss'] = {'judged': False,
                          'reason': f'the soak is shorter than {2 * settled_s:g} s'}
    excess = [s['phantom_persons_max'] for s in samples
              if s.get('phantom_persons_max') is not None]
    verdict['phantoms'] = {'max_excess': max(excess) if excess else None,
                           'met': bool(excess) and max(excess) <= 0}
    restarts = [s['inference_restarts'] for s in samples
                if s.get('inference_restarts') is not None]
    verdict['inference_restarts'] = restarts[-1] if restarts else None
    verdict['node_alive_at_end'] = result.get('node_alive_at_end')
    verdict['met'] = bool(verdict['phantoms']['met'] and result.get('node_alive_at_end')
                          and verdict['rss'].get('met', True))
    return verdict


def soak_markdown(result: Dict) -> str:
    """Render a soak: its set-up, a row per sample, the verdict."""
    config, verdict, m = result['config'], result['verdict'], result['machine']
    latency = result.get('latency_to_receipt') or {}
    out = ['# symlabel_bench --soak', '',
           f'Measured {m["time_utc"]} UTC on {m["cpus"]} CPUs ({m["cpu"]}), load average '
           f'{m["load_average_1_5_15"]} at the end.', '']
    if result.get('note'):
        out += [result['note'], '']
    out += [f'{config["persons"]} persons at once as k4a markers at {config["rate_hz"]:g} Hz '
            f'for {config["seconds"]:g} s, one id replaced every {config["churn_every_s"]:g} s '
            f'({result["ids_published"]} ids in all; motion: {result.get("motion", "-")}), '
            'every output subscribed; node parameters '
            f'{config["parameters"]}. A sample every {config["sample_every_s"]:g} s covers the '
            'time since the last one. Present persons: the ids in the input within the '
            f'node\'s track_timeout ({config["track_timeout_s"]:g} s) + '
            f'{config["present_slack_s"]:g} s before a /diagnostics report; phantoms: persons '
            'the node reported tracked beyond them. RSS and CPU (% of one core): the '
            'node with its inference process.', '']
    out += markdown_table(
        ['t s', 'RSS MB', 'CPU %', 'forecasts/s', 'latency median / p99 ms',
         'forecast age median / p99 ms', 'tracked / present (max)', 'phantoms',
         'skipped (total)', 'restarts (total)', 'worst level'],
        [[f'{s["t_s"]:g}', _value(s.get('rss_mb')), _value(s.get('cpu_percent')),
          _value(s.get('forecasts_per_s')),
          _pair(s.get('latency_median_ms'), s.get('latency_p99_ms')),
          _pair(s.get('forecast_age_median_ms'), s.get('forecast_age_p99_ms')),
          _pair(s.get('tracked_persons_max'), s.get('present_persons_max')),
          _value(s.get('phantom_persons_max')), _value(s.get('skipped_forecasts')),
          _value(s.get('inference_restarts')), _value(s.get('diagnostics_level_max'))]
         for s in result['samples']], 'r' * 11)
    rss = verdict['rss']
    out += ['', '## Verdict (issue 16: RSS growth < 5 MB after the first minute, no phantom '
            'persons)', '']
    if rss['judged']:
        out.append(f'- RSS: {rss["from_mb"]:.1f} MB at {rss["from_s"]:g} s, at most '
                   f'+{rss["max_growth_mb"]:.1f} MB after it (+{rss["end_growth_mb"]:.1f} MB '
                   f'at the end), limit {rss["limit_mb"]:g} MB: '
                   f'{"met" if rss["met"] else "NOT met"}')
    else:
        out.append(f'- RSS growth not judged: {rss["reason"]}')
    phantoms = verdict['phantoms']
    out.append(f'- phantom persons: at most {_value(phantoms["max_excess"])} tracked beyond '
               f'those present: {"none" if phantoms["met"] else "FOUND (or no report)"}')
    out.append(f'- inference restarts: {_value(verdict["inference_restarts"])}; node alive '
               f'at the end: {"yes" if verdict["node_alive_at_end"] else "NO"}')
    if latency:
        out.append(f'- latency over the soak (stamp to receipt): median '
                   f'{latency["median_ms"]:.1f} ms, p99 {latency["p99_ms"]:.1f} ms over '
                   f'{latency["n"]} forecast clouds')
    out.append(f'- overall: {"met" if verdict["met"] else "NOT met"}')
    return '\n'.join(out) + '\n'
