# Defaults of the guard node (ros2 launch symlabel_ros symlabel.launch.py guard:=true
# guard_config:=...). Geometry in the frame of the forecast (the skeletons' frame_id):
# spheres x y z r, capsules x1 y1 z1 x2 y2 z2 r, metres; [0.0] means none. Every
# parameter changes at run time (ros2 param set /symlabel_guard stop_distance 0.5).
/**:
  ros__parameters:
    frame_id: ''                 # empty: the first forecast's frame
    spheres: [0.0, 0.0, 0.8, 0.3]  # an example: a robot base 0.8 m up at the origin
    capsules: [0.0]
    link_radius: 0.05            # m, capsules between the points of robot_links
    stop_distance: 0.3           # m
    slow_distance: 1.0           # m
    lookahead: 1.0               # s of the forecast that count (<= the forecast horizon)
    reaction_time: 0.25          # s: contact predicted this soon stops
    stale_timeout: 0.3           # s without a usable forecast: stale
    stale_speed_scale: 0.0       # speed scale while stale
    publish_rate: 20.0           # Hz
