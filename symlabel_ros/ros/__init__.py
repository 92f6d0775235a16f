# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 layer of symlabel_ros: node, replay, bag tools and demo."""
