# Sourced by the scripts in scripts/: one place for paths and the environment.
# Debian's Python must come first: catkin, roslaunch and rostest live there, and a pyenv
# python3 earlier on PATH lacks catkin_pkg.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"
RCBC_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
# Everything generated lives outside git's view, keyed by the clone's path so two clones
# never share a build.
RCBC_CACHE="${RCBC_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/rcbc}"
RCBC_WS="${RCBC_WS:-$RCBC_CACHE/ws-$(printf '%s' "$RCBC_REPO" | sha1sum | cut -c1-10)}"
RCBC_TORCS_SRC="$RCBC_CACHE/torcs-src"
export RCBC_REPO RCBC_CACHE RCBC_WS RCBC_TORCS_SRC
export ROS_HOME="${ROS_HOME:-$RCBC_CACHE/ros_home}"
rcbc_log() { printf '\033[1m[rcbc]\033[0m %s\n' "$*"; }
rcbc_source_ws() {
  # setup.bash reads unset variables; relax nounset while sourcing it.
  set +u
  # shellcheck disable=SC1091
  source "$RCBC_WS/devel/setup.bash"
  set -u
}
