# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The method's network and its model file, ROS-free.

By job: ``network`` (f_L, f_F, e_L, e_P, f_G in torch: training, GPU inference),
``model_file`` (writing, reading and checking a trained model), ``reference`` (the
eager forward pass every engine is tested against). ``symlabel_ros.predictor`` runs a
model file on a person's history; ``symlabel_ros.engines`` holds the CPU engines.
"""
