# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m symlabel_ros.labels``: the share of each kinematic label per action folder."""

import sys

from symlabel_ros.labels.report import main

sys.exit(main())
