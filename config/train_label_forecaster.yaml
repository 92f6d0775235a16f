# Stage label_forecaster (symlabel_ros.training, TrainConfig.stage): f_F alone trained
# again on top of a model file, f_L, e_L, e_P and f_G frozen; the label scheme, sizes,
# history and warm-up come from that file. Flags override these fields. `make train`
# runs it after config/train.yaml; the shipped weights started from those of commit
# 54a96b7 (docs/MODEL.md). A file that went through the stage once is refused.
stage: label_forecaster
init: symlabel_ros/models/default.pt
data: ../shared/data/cmu_mocap
output: symlabel_ros/models/default.pt
checkpoint: checkpoints/label_forecaster.pt
history: 50
future: 50
batch_size: 64
adam_epochs: 4
sgd_epochs: 0
steps_per_epoch: 150
adam_lr: 0.0005
sgd_lr: 0.0001
# The windows and augmentation of config/train.yaml (the noisy observed frames f_F sees).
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
# What f_F learns from, chosen among the variants fine-tuned on the train files and
# compared on the validation files (docs/MODEL.md): f_L's labels as at inference, the
# decoder fed its own argmax in every window, windows with a label change weighted 2.
forecaster_past: labeler
forecaster_free_share: 1.0
transition_weight: 2.0
label_future: 0      # 0: the 50 frames of future (100 scored worse on validation)
# Then trained on train + validation, as the model it starts from; the last epoch is kept.
train_on_validation: true
weight_average_decay: 0.999
seed: 0
threads: 1
