#!/usr/bin/env bash
# Installs every Debian package the project needs to build, test and run.
# Idempotent and non-interactive: packages already present are not touched,
# and apt-get runs only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ccache pkg-config
  # The format check (scripts/format_check.sh) and clang-tidy (scripts/tidy.sh).
  clang-format clang-tidy
  libeigen3-dev libfcl-dev libccd-dev
  liburdfdom-dev liburdfdom-headers-dev
  libassimp-dev nlohmann-json3-dev libcli11-dev libconsole-bridge-dev libtinyxml-dev
  libcgal-dev libompl-dev
  libpcl-dev libopencv-dev libyaml-cpp-dev libpng-dev liboctomap-dev
  graphviz
  # The console: its HTTP server; Chromium for its browser test, with fonts, and Mesa's EGL and
  # llvmpipe for WebGL without a GPU.
  libcpp-httplib-dev chromium fonts-liberation libgl1-mesa-dri libegl1 libegl-mesa0
  libgtest-dev libgmock-dev libbenchmark-dev
  # The real cell's ROS 1, as Debian ships it: a master (rosmaster from ros-core) for the tests,
  # roscpp/actionlib/tf2 for topics and actions, rosbag for recordings, the message packages, and
  # genmsg/gencpp to generate the messages Debian does not ship (control_msgs).
  ros-core libroscpp-dev libactionlib-dev libactionlib-msgs-dev libtf2-ros-dev libtf2-msgs-dev
  librosbag-dev librosbag-storage-dev libroslz4-dev libbz2-dev libsensor-msgs-dev libtrajectory-msgs-dev
  libgeometry-msgs-dev libstd-msgs-dev libvisualization-msgs-dev python3-genmsg python3-gencpp
  pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev
  # The message definitions genmsg reads to generate the carried ones (execution/ros_msgs), and
  # shape_msgs, which moveit_msgs/CollisionObject names.
  ros-std-msgs ros-geometry-msgs ros-trajectory-msgs ros-sensor-msgs ros-actionlib-msgs ros-shape-msgs
  libshape-msgs-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# Node.js and npm build the console's page; a machine without them gets Debian's.
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The console's npm packages (three.js for the page, esbuild to bundle it, playwright-core for its
# browser test), exactly as the lock file has them; again only when they are not there yet.
web="$(dirname "$0")/../console/web"
if [ ! -f "$web/node_modules/.package-lock.json" ] || [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  echo "setup: installing the console's npm packages"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
else
  echo "setup: the console's npm packages are present"
fi
