# The ablation without labels (symlabel_ros/models/no_labels.pt), trained the same way.
# Fields are those of symlabel_ros.training.TrainConfig; flags override them.
data: ../shared/data/cmu_mocap
output: symlabel_ros/models/no_labels.pt
checkpoint: checkpoints/no_labels.pt
label_scheme: kinematic
use_labels: false   # the ablation: f_G without labels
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
any_heading_share: 0.5   # windows seen from a random heading (any walking direction)
action_balance: 0.75    # 0: windows uniformly, 1: actions uniformly
predicted_label_share: 0.0  # f_G sees no labels here: the share would change nothing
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
# last step's weights: validation mean 105.9 vs 106.2 mm at the last epoch, 105.5 vs 106.2 at the
# best ones (train files only; docs/MODEL.md).
weight_average_decay: 0.999
seed: 0
threads: 1           # two runs (with and without labels) share the 2 cores
tcn_channels: 64
forecaster_hidden: 128
label_encoder_hidden: 32
pose_encoder_hidden: 128
