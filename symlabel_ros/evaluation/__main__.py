# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m symlabel_ros.evaluation``: symlabel_eval."""

import sys

from symlabel_ros.evaluation.cli import main

sys.exit(main())
