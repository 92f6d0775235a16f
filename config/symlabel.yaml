# Defaults of the symlabel node (ros2 launch symlabel_ros symlabel.launch.py config:=...).
# history and label_names are read-only and come from the model file; warmup defaults to
# the model's own value (set it here to override: 0 .. history - 1 frames).
# /** applies them whatever the node's name or namespace (a remapped __node or __ns).
/**:
  ros__parameters:
    input_format: k4a_markers      # k4a_markers (Azure Kinect / Orbbec) or pose_array
    joint_names: [pelvis, r_hip, r_knee, r_ankle, l_hip, l_knee, l_ankle, spine, thorax,
                  neck, head, l_shoulder, l_elbow, l_wrist, r_shoulder, r_elbow, r_wrist]
    joint_layout: ''               # a tracker's joints instead: k4abt, femto, zed18, zed34,
                                   # zed38, coco17 (empty: k4abt marker ids, joint_names poses)
    model_path: ''                 # empty: the bundled weights
    device: cpu                    # cpu or cuda
    engine: process                # CPU inference: process (numpy in a child process), numpy, torch
    threads: 1                     # CPU threads of inference
    horizon: 1.0                   # s forecast ahead (0.1 .. 4.0; changeable at run time)
    predict_every: 1               # forecast every n-th new 50 Hz frame (run time)
    max_persons: 8
    track_timeout: 1.0             # s unseen before a person is dropped
    max_gap: 0.25                  # s between frames above which a history restarts
    publish_markers: true          # RViz markers on ~/markers (run time)
    stamp_tolerance: 1.0           # s a stamp may jump from the ones before (unless the next
                                   # message confirms it) or lie ahead of the node's clock
    max_range: 50.0                # m from the input frame's origin beyond which joints are
                                   # implausible (a map frame of a large hall may need more)
    up_axis: z                     # the input frame's up: z (REP 103: map, odom, base_link)
                                   # or auto (the people's torsos and feet tell: a camera's frame)
