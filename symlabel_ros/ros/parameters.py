# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Parameter descriptors with ranges, shared by the nodes (``ros2 param describe``)."""

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


def descriptor(description: str, read_only: bool = False, span=None) -> ParameterDescriptor:
    """Describe a parameter; ``span`` (low, high) becomes a float or an integer range."""
    out = ParameterDescriptor(description=description, read_only=read_only)
    if span and isinstance(span[0], float):
        out.floating_point_range = [
            FloatingPointRange(from_value=span[0], to_value=span[1], step=0.0)]
    elif span:
        out.integer_range = [IntegerRange(from_value=span[0], to_value=span[1], step=1)]
    return out
