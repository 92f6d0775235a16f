# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The model file: a trained SymLabelNet with what it was trained for, written and checked.

A model file holds the weights (with their SHA-256), the network's sizes, the label
scheme and names, the history length and warm-up, the skeleton, rate, units and the
reference body of the person frame. ``read_model_file`` refuses, with the file's name
and what is wrong, anything else: another format version, missing keys, weights that
do not match their checksum, values that make no sense.
"""

import hashlib
from pathlib import Path

import numpy as np
import torch

from symlabel_ros.body import REFERENCE_BONES
from symlabel_ros.labels import LabelScheme
from symlabel_ros.model.network import NetConfig, SymLabelNet
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_NAMES


# Version 2: the person frame (floor from the person, the reference body of body.py).
MODEL_FORMAT = 'symlabel_ros.model/2'
BUNDLED_MODEL = Path(__file__).resolve().parents[1] / 'models' / 'default.pt'
MODEL_FRAME = ('person frame: origin under the last observed pelvis on the floor '
               'estimated from the ankles, +x the facing direction, z up; bodies '
               'retargeted onto the reference bones, paths scaled by reference size / '
               'person size')


class ModelFileError(RuntimeError):
    """A model file that is missing, unreadable or made for something else."""


def _to_storable(value):
    """Turn numpy arrays into tensors (or lists of str) for torch.load(weights_only=True)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in 'US':
            return value.tolist()
        # np.ascontiguousarray makes 0-d arrays 1-d; the cluster state's k must stay a scalar.
        return torch.from_numpy(np.ascontiguousarray(value).reshape(value.shape))
    if isinstance(value, dict):
        return {k: _to_storable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_storable(v) for v in value]
    return value


def from_storable(value):
    """Turn a model file's tensors back into numpy arrays (the inverse of saving)."""
    if isinstance(value, torch.Tensor):
        return value.numpy()
    if isinstance(value, dict):
        return {k: from_storable(v) for k, v in value.items()}
    return value


def stored_label_scheme(data: dict) -> LabelScheme:
    """Return the label scheme a model file's contents hold (the inverse of saving it)."""
    return LabelScheme.from_state(from_storable(data['label_scheme']))


def weights_checksum(state_dict: dict) -> str:
    """SHA-256 of the weights (names, shapes and float32 bytes, in name order)."""
    digest = hashlib.sha256()
    for name in sorted(state_dict):
        tensor = state_dict[name].detach().cpu().contiguous()
        digest.update(f'{name}:{tuple(tensor.shape)}:{tensor.dtype};'.encode())
        digest.update(tensor.numpy().tobytes())
    return digest.hexdigest()


def save_model(path, net: SymLabelNet, scheme, history_frames: int, warmup: int,
               training: dict) -> None:
    """Write a model file: weights, label vocabulary, skeleton and frame conventions."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    state = net.state_dict()
    torch.save({
        'format': MODEL_FORMAT,
        'net_config': net.cfg.to_dict(),
        'state_dict': state,
        'weights_sha256': weights_checksum(state),
        'label_scheme': _to_storable(scheme.state_dict()),
        'label_names': list(scheme.label_names),
        'history_frames': history_frames,
        'default_warmup': warmup,
        'rate_hz': RATE_HZ,
        'joint_names': list(JOINT_NAMES),
        'units': 'metres, REP 103 axes (x forward, y left, z up)',
        'model_frame': MODEL_FRAME,
        'reference_bones': REFERENCE_BONES.tolist(),
        'training': _to_storable(training),
    }, path)


REQUIRED_KEYS = ('format', 'net_config', 'state_dict', 'weights_sha256', 'label_scheme',
                 'label_names', 'history_frames', 'default_warmup', 'rate_hz',
                 'joint_names', 'reference_bones')


def read_model_file(path: Path) -> dict:
    """Read and check a model file; every refusal names the file and what is wrong."""
    if not path.is_file():
        raise ModelFileError(f'model file not found: {path}')
    try:
        data = torch.load(path, map_location='cpu', weights_only=True)
    except Exception as error:  # torch raises many kinds for a bad file
        raise ModelFileError(f'cannot read model file {path} (truncated, corrupted or not '
                             f'a torch file): {error}') from None
    if not isinstance(data, dict) or not str(data.get('format', '')).startswith(
            'symlabel_ros.model/'):
        raise ModelFileError(f'{path} is not a {MODEL_FORMAT} model file')
    if data['format'] != MODEL_FORMAT:
        raise ModelFileError(f'{path} has format {data["format"]}, this version reads '
                             f'{MODEL_FORMAT}: retrain it (symlabel_train) or use the '
                             'version that wrote it')
    missing = [key for key in REQUIRED_KEYS if key not in data]
    if missing:
        raise ModelFileError(f'{path} is incomplete: no {", ".join(missing)}')
    if weights_checksum(data['state_dict']) != data['weights_sha256']:
        raise ModelFileError(f'{path} is corrupted: its weights do not match their '
                             'checksum')
    _check_values(path, data)
    return data


def _check_values(path: Path, data: dict) -> None:
    """Refuse model values that make no sense, before anything uses them."""
    if list(data['joint_names']) != list(JOINT_NAMES) or data['rate_hz'] != RATE_HZ:
        raise ModelFileError(f'{path} was trained for another skeleton or frame rate')
    if not np.allclose(data['reference_bones'], REFERENCE_BONES):
        raise ModelFileError(f'{path} was trained on another reference body')
    history = data['history_frames']
    if not isinstance(history, int) or history < 2:
        raise ModelFileError(f'{path}: history_frames must be an integer >= 2, '
                             f'got {history!r}')
    warmup = data['default_warmup']
    if not isinstance(warmup, int) or not 0 <= warmup < history:
        raise ModelFileError(f'{path}: default_warmup must be in 0..{history - 1}, '
                             f'got {warmup!r}')
    labels = data['label_names']
    if not labels or len(labels) != data['net_config'].get('num_labels'):
        raise ModelFileError(f'{path}: {len(labels)} label names for a network of '
                             f'{data["net_config"].get("num_labels")} labels')


def load_network(path: Path):
    """Read and check a model file; return its network (CPU, eval mode) and its data."""
    data = read_model_file(path)
    try:
        net = SymLabelNet(NetConfig(**data['net_config']))
        net.load_state_dict(data['state_dict'])
    except (TypeError, RuntimeError, KeyError) as error:
        raise ModelFileError(f"{path} does not match this version's network: "
                             f'{error}') from None
    return net.eval(), data
