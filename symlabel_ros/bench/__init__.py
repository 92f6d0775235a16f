# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_bench``: latency, throughput and memory of the forecaster, beside its accuracy.

- ``cli``: the command (sections, the soak) and its options;
- ``timing``: ``Predictor.forecast`` on every path, the guard's assessment;
- ``accuracy``: the evaluation protocol through the optimised and the reference path;
- ``motion``: real CMU clips looped into crowds, with id churn for the soak;
- ``proc``: RSS and CPU of a process tree, the machine, from /proc;
- ``report``: the markdown pages and the soak's verdict.

The node's figures (a row per input rate and person count, and the soak) need ROS: they
are ``symlabel_ros.ros.node_bench``'s, which ``cli`` imports only when it runs them, so
this package stays ROS-free.
"""
