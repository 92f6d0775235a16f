# Source this file in bash after `make venv`, as you would a colcon workspace's
# install/setup.bash:  source setup.bash
# It activates .venv (symlabel_* and, where installed, ros2 on PATH) and sets the ROS
# environment that the Makefile's targets use: the venv as the ament prefix, Fast DDS,
# discovery on this host only. `deactivate` undoes the PATH change.

_symlabel_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ -f "$_symlabel_root/.venv/.installed" ]; then
  . "$_symlabel_root/.venv/bin/activate"
  export AMENT_PREFIX_PATH="$_symlabel_root/.venv"
  export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  command -v ros2 > /dev/null || echo "note: no ros2 command in .venv (it comes from" \
    "../shared/ros2_wheels or a ROS 2 installation); the symlabel_* commands work without it"
else
  echo "no $_symlabel_root/.venv yet: run \`make venv\` first" >&2
fi
unset _symlabel_root
