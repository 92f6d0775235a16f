# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Human motion forecasting with symbolic labels (ROS-free core)."""
