# Training of the bundled model (symlabel_ros/models/default.pt): `make train`.
# Fields are those of symlabel_ros.training.TrainConfig; flags override them.
data: ../shared/data/cmu_mocap
output: symlabel_ros/models/default.pt
checkpoint: checkpoints/default.pt
# Kinematic labels with the gait phase (walking and running split by the foot ahead),
# chosen over the kinematic labels on validation (docs/MODEL.md: labels worth forecasting).
label_scheme: gait
use_labels: true
history: 50          # observed frames t (1 s at 50 Hz)
future: 50           # forecast frames trained on (1 s)
warmup: 24           # w
batch_size: 64       # the paper uses 16; 64 trains faster per sample on 2 CPU cores
adam_epochs: 36
sgd_epochs: 4
steps_per_epoch: 150
adam_lr: 0.0005
sgd_lr: 0.0001
speeds: [0.85, 1.0, 1.15]
mirror: true
yaw_jitter_deg: 10.0
# Windows seen from a random heading (any walking direction), although the node always
# shows the person facing +x: chosen on validation over 0.0 and 1.0 (docs/MODEL.md).
any_heading_share: 0.5
action_balance: 0.75    # 0: windows uniformly, 1: actions uniformly
# f_G is fed the network's own labels (f_L, then f_F free-running) in this share of the
# windows, the ground truth in the others; the paper feeds the ground truth only (0.0).
# 0.5 closes the gap between training and inference: 314 -> 264 mm world MPJPE at 1 s
# (train split only; docs/MODEL.md).
predicted_label_share: 0.5
# People and trackers CMU does not hold (symlabel_ros/augment.py): every CMU file shares
# one body, one floor and clean markers. Bodies 0.6-1.2 times the size (exact by the
# person frame), each bone +-15 %, hip / shoulder / spine / head points moved by about
# 2.5 cm as other trackers place them, tilts up to 5 degrees, tracker noise up to 20 mm
# on the observed frames of a quarter of the windows (half: 216.6 against 211.0 mm at 1 s
# on validation, docs/MODEL.md, "Tried on the validation files"), and 10 % of windows people
# standing idle.
body_scale_range: [0.6, 1.2]
bone_scale: 0.15
joint_offset_m: 0.025
tilt_max_deg: 5.0
jitter_max_m: 0.02
jitter_share: 0.25
idle_share: 0.1
idle_sway_m: 0.005
# The schedule above was chosen with the validation files held out; the bundled weights
# were then trained on train + validation (the last epoch is kept).
train_on_validation: true
# An exponential moving average of the weights is validated and shipped instead of the
# last step's weights: validation mean 97.5 vs 98.2 mm at the last epoch, 97.3 vs 97.7 at the
# best ones (train files only; docs/MODEL.md).
weight_average_decay: 0.999
seed: 0
threads: 1           # two runs (with and without labels) share the 2 cores
tcn_channels: 64
forecaster_hidden: 128
label_encoder_hidden: 32
pose_encoder_hidden: 128
