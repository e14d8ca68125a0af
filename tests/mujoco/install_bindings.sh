#!/usr/bin/env bash
# Builds and installs MuJoCo's official Python bindings, pip `mujoco==2.2.2`,
# against Debian's libmujoco 2.2.2, so that the cross-check's reference side
# (tests/mujoco/replay.py) runs the very library gaitlab's MuJoCo world links.
#
# pip has no 2.2.2 wheel for this Python (3.11), only the source
# distribution. Its build fetches abseil, Eigen and pybind11 from GitHub;
# here Debian's packages stand in (tests/mujoco/system_deps.cmake). One line
# of the bindings is patched: Debian's abseil is built with its own
# string_view (ABSL_OPTION_USE_STD_STRING_VIEW 0), so the name lookups of
# indexers.cc find `std::string(name)` instead of a std::string_view (the
# same exact-key lookup). The wheel is cached under ~/.cache/gaitlab, so a
# second run installs in seconds.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
version=2.2.2
cache="${XDG_CACHE_HOME:-$HOME/.cache}/gaitlab/mujoco-$version"
mkdir -p "$cache"
wheel=$(ls "$cache"/mujoco-$version-*.whl 2>/dev/null | head -1 || true)
if [ -z "$wheel" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  python3 -m pip download -q --no-deps --no-binary :all: "mujoco==$version" -d "$work"
  tar xzf "$work/mujoco-$version.tar.gz" -C "$work"
  src="$work/mujoco-$version"
  sed -i 's/name_to_id_\.field\.find(name)/name_to_id_.field.find(std::string(name))/' \
    "$src/mujoco/indexers.cc"
  [ "$(grep -c 'find(std::string(name))' "$src/mujoco/indexers.cc")" = 2 ] \
    || { echo "install_bindings: the indexers.cc patch did not apply" >&2; exit 1; }
  # The package looks for the library and headers under MUJOCO_PATH and
  # copies the library into itself: Debian's file, unchanged.
  root="$work/root"
  mkdir -p "$root/lib" "$root/include"
  cp "$(readlink -f /usr/lib/x86_64-linux-gnu/libmujoco.so.$version)" "$root/lib/libmujoco.so.$version"
  cp -r /usr/include/mujoco "$root/include/"
  python3 -m pip install -q wheel
  MUJOCO_PATH="$root" MUJOCO_CMAKE_ARGS="-DCMAKE_PROJECT_INCLUDE=$here/system_deps.cmake" \
    python3 -m pip wheel -q --no-deps --no-build-isolation -w "$cache" "$src"
  wheel=$(ls "$cache"/mujoco-$version-*.whl | head -1)
fi
python3 -m pip install -q "$wheel" "numpy<2"
