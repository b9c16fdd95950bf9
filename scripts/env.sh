# Environment for working on ROSStuhl.  Source it, do not run it:
#     source scripts/env.sh
# It strips pyenv from PATH (ROS code runs on Debian's /usr/bin/python3,
# which is the only Python that sees Debian's rospy), points ROS at
# localhost and sources the workspace's devel space if it has been built.
#
# Build and devel space default to build/ and devel/ in the repository;
# ROSSTUHL_BUILD_DIR / ROSSTUHL_DEVEL_DIR move them (e.g. to keep two
# checkouts' builds apart).

ROSSTUHL_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ROSSTUHL_ROOT
export ROSSTUHL_BUILD_DIR="${ROSSTUHL_BUILD_DIR:-$ROSSTUHL_ROOT/build}"
export ROSSTUHL_DEVEL_DIR="${ROSSTUHL_DEVEL_DIR:-$ROSSTUHL_ROOT/devel}"

_rosstuhl_path=""
IFS=: read -r -a _rosstuhl_parts <<< "$PATH"
for _p in "${_rosstuhl_parts[@]}"; do
  case "$_p" in *"/.pyenv/"*|*"/.pyenv") ;; *) _rosstuhl_path="${_rosstuhl_path:+$_rosstuhl_path:}$_p" ;; esac
done
export PATH="$_rosstuhl_path"
unset _rosstuhl_path _rosstuhl_parts _p PYENV_VERSION PYTHONHOME

export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
export ROS_PYTHON_VERSION=3

if [ -f "$ROSSTUHL_DEVEL_DIR/setup.bash" ]; then
  # catkin's setup files read unset variables: allow that even under `set -u`.
  case $- in *u*) _rosstuhl_u=1; set +u ;; *) _rosstuhl_u= ;; esac
  # shellcheck disable=SC1091
  source "$ROSSTUHL_DEVEL_DIR/setup.bash"
  [ -n "$_rosstuhl_u" ] && set -u
  unset _rosstuhl_u
fi
