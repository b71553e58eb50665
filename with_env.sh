#!/usr/bin/env bash
# Runs a command with the package's venv and catkin workspace active (after ./setup.sh).
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -f "$root/.ws/devel/setup.bash" ]; then
  echo "with_env.sh: no workspace at .ws/devel; run ./setup.sh first" >&2
  exit 1
fi
command=("$@")
# 'source' hands the script our own arguments, and catkin's setup reads them as its options
# (a command with --help would print catkin's usage): source with none.
set --
# shellcheck disable=SC1091
source "$root/.venv/bin/activate"
# devel/setup.bash reads unset variables, so it must not run under 'set -u'.
set +u
# shellcheck disable=SC1091
source "$root/.ws/devel/setup.bash"
export ROS_HOME="${ROS_HOME:-$root/.ws/ros_home}"
exec "${command[@]}"
