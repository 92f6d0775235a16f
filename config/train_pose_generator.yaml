# Stage pose_generator (symlabel_ros.training, TrainConfig.stage): f_G alone (e_L, e_P and
# the pose decoder) trained again on top of a model file that went through the f_F
# stage, f_L and f_F frozen, fed the labels f_L and f_F give at inference. The label
# scheme, sizes, history and warm-up come from that file; flags override these fields.
stage: pose_generator
init: symlabel_ros/models/default.pt
data: ../shared/data/cmu_mocap
output: symlabel_ros/models/default.pt
checkpoint: checkpoints/pose_generator.pt
history: 50
future: 50
batch_size: 64
# 12 epochs at 3e-4, chosen on validation over 4 epochs at 1e-4 (docs/MODEL.md: the pose
# generator).
adam_epochs: 12
sgd_epochs: 0
steps_per_epoch: 150
adam_lr: 0.0003
sgd_lr: 0.0001
# The windows and augmentation of config/train.yaml.
speeds: [0.85, 1.0, 1.15]
mirror: true
yaw_jitter_deg: 10.0
any_heading_share: 0.5
action_balance: 0.75
body_scale_range: [0.6, 1.2]
bone_scale: 0.15
joint_offset_m: 0.025
tilt_max_deg: 5.0
jitter_max_m: 0.02
jitter_share: 0.25
idle_share: 0.1
idle_sway_m: 0.005
# f_G fed the network's own labels in every window: what it gets at inference.
predicted_label_share: 1.0
# ... as distributions (the softmax of f_L and f_F), not one-hot: chosen on validation
# over two seeds of this stage, better under every body change of the robust protocol
# (each bone +-15 %: 211.2 against 217.3 mm at 1 s; docs/MODEL.md: the pose generator).
# The ablation's f_G takes no labels: the setting changes nothing there.
soft_labels: true
train_on_validation: true
weight_average_decay: 0.999
seed: 0
threads: 1
