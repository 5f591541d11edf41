#!/usr/bin/env bash
# The one set-up path of fb: a virtual environment in .venv/ with every version pinned
# (ROS 2 Kilted from PyPI wheels, colcon, the project's libraries), the wheels' CMake exports
# repaired, and the workspace built with colcon into build/, install/, log/.
#
# Idempotent and fast when nothing changed: pip runs only when requirements.lock changed, the
# CMake repair only touches files that still name foreign paths, colcon build runs only for
# packages whose files changed since their last successful build.
#
# Usage: scripts/setup.sh            (normally called by ./run)
#        FB_SETUP_FORCE=1 scripts/setup.sh   rebuild everything
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
LOCK="$ROOT/requirements.lock"

die() { echo "fb set-up: error: $*" >&2; exit 1; }
say() { echo "fb set-up: $*" >&2; }

# --- prerequisites ---------------------------------------------------------------------------
PYTHON="${FB_PYTHON:-}"
if [ -z "$PYTHON" ]; then
  for candidate in python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      PYTHON="$(command -v "$candidate")"; break
    fi
  done
fi
[ -n "$PYTHON" ] || die "Python 3.11 is required (the ROS 2 Kilted wheels are cp311); found: $(python3 --version 2>&1 || echo none). Install Python 3.11 or set FB_PYTHON=/path/to/python3.11."
"$PYTHON" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' ||
  die "FB_PYTHON=$PYTHON is not Python 3.11."
"$PYTHON" -c 'import venv, ensurepip' 2>/dev/null ||
  die "$PYTHON lacks the venv/ensurepip modules (on Debian: apt-get install python3.11-venv)."
command -v cmake >/dev/null 2>&1 || die "cmake is required to build fb_msgs (on Debian: apt-get install cmake)."
command -v c++ >/dev/null 2>&1 || command -v g++ >/dev/null 2>&1 ||
  die "a C++ compiler is required to build fb_msgs (on Debian: apt-get install g++)."
command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 ||
  die "a C compiler is required to build fb_msgs (on Debian: apt-get install gcc)."
command -v make >/dev/null 2>&1 || die "make is required by CMake (on Debian: apt-get install make)."

# One set-up at a time in this workspace (two shells running ./run at once would collide).
mkdir -p "$ROOT/build"
exec {build_lock}>"$ROOT/build/.fb-setup.lock"
flock "$build_lock"

# --- virtual environment with pinned versions ------------------------------------------------
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c 'import sys' 2>/dev/null; then
  say "creating the virtual environment in .venv/"
  rm -rf "$VENV"
  "$PYTHON" -m venv "$VENV"
fi
lock_sha="$(sha256sum "$LOCK" | cut -d' ' -f1)"
if [ "$(cat "$VENV/.fb-lock-sha256" 2>/dev/null)" != "$lock_sha" ]; then
  say "installing the pinned packages of requirements.lock (first run: about a minute)"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$LOCK" ||
    die "pip could not install requirements.lock (see the messages above)."
  rm -f "$VENV/.fb-cmake-repaired"
  echo "$lock_sha" > "$VENV/.fb-lock-sha256"
fi

# --- repair the wheels' CMake exports ---------------------------------------------------------
# The ros-* wheels were built in a manylinux container: their exported CMake targets and ament
# index entries name /opt/python/cp311-cp311 (the Python and NumPy include dirs, the prefix).
# Point them at this interpreter and this venv, or rosidl_generate_interfaces fails to build.
if [ ! -f "$VENV/.fb-cmake-repaired" ]; then
  "$VENV/bin/python" "$ROOT/scripts/repair_cmake_exports.py" "$VENV" ||
    die "the CMake export repair failed."
  touch "$VENV/.fb-cmake-repaired"
fi

# --- environment ------------------------------------------------------------------------------
# The venv is the ROS prefix of the wheels.
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export PYTHONNOUSERSITE=1
unset PYTHONHOME

# --- colcon build of the changed packages -----------------------------------------------------
cd "$ROOT"
STAMPS="$ROOT/build/.fb-stamps"
mkdir -p "$STAMPS"
changed=()
[ -n "${FB_SETUP_FORCE:-}" ] && rm -f "$STAMPS"/*
pkg_sha() { # content hash of a package's tracked and untracked (non-ignored) files
  (cd "$ROOT" && git ls-files -co --exclude-standard -- "$1" 2>/dev/null | sort |
     xargs -r sha256sum 2>/dev/null; echo "$lock_sha") | sha256sum | cut -d' ' -f1
}
declare -A pkg_dir=([fb_msgs]=src/fb_msgs [fb_common]=src/fb_common
                    [fb_controller]=src/fb_controller [fb_sim]=src/fb_sim
                    [fb_evolution]=src/fb_evolution [fb_system_tests]=tests)
declare -A pkg_hash
for pkg in fb_msgs fb_common fb_controller fb_sim fb_evolution fb_system_tests; do
  pkg_hash[$pkg]="$(pkg_sha "${pkg_dir[$pkg]}")"
  if [ "$(cat "$STAMPS/$pkg" 2>/dev/null)" != "${pkg_hash[$pkg]}" ] || [ ! -d "install/$pkg" ]; then
    changed+=("$pkg")
  fi
done
if [ ${#changed[@]} -gt 0 ]; then
  say "colcon build: ${changed[*]}"
  # --symlink-install: edits to Python sources take effect without a rebuild.
  mkdir -p "$ROOT/log"
  if ! colcon build --symlink-install --packages-select "${changed[@]}" \
        --event-handlers console_cohesion+ summary+ >"$ROOT/log/fb-last-build.txt" 2>&1; then
    tail -n 60 "$ROOT/log/fb-last-build.txt" >&2
    die "colcon build failed (full output: log/fb-last-build.txt)."
  fi
  if [[ " ${changed[*]} " =~ " "(fb_common|fb_controller|fb_sim)" " ]]; then
    # Compile the fast engine into numba's cache now, so that no node or test pays for it.
    # Every package's cache is emptied first: numba checks a cached kernel against its own file
    # only, and the kernels inline functions of other modules and packages (an edit of
    # fb_sim/rules/ir.py or of fb_common/detmath.py would otherwise leave fast.py's kernel
    # running the old code). fb_evolution compiles nothing of its own.
    find "$ROOT/src" "$ROOT/build" -path '*/__pycache__/*' \
      \( -name '*.nbi' -o -name '*.nbc' \) -delete 2>/dev/null || true
    say "compiling the fast engine (numba cache)"
    (set +u; source "$ROOT/install/setup.bash"; set -u
     python -c "from fb_sim.fast import warm_up; warm_up()") >"$ROOT/log/fb-warm-up.txt" 2>&1 ||
      { tail -n 30 "$ROOT/log/fb-warm-up.txt" >&2; die "the fast engine does not compile."; }
  fi
  for pkg in "${changed[@]}"; do echo "${pkg_hash[$pkg]}" > "$STAMPS/$pkg"; done
fi

# --- npm packages of the Foxglove client test (tests/foxglove_client, pinned) -----------------
# Only the live-view system test uses them; without npm (or when npm ci fails) it is skipped.
CLIENT="$ROOT/tests/foxglove_client"
client_sha="$(sha256sum "$CLIENT/package-lock.json" | cut -d' ' -f1)"
if [ "$(cat "$CLIENT/node_modules/.fb-lock-sha256" 2>/dev/null)" != "$client_sha" ]; then
  if ! command -v npm >/dev/null 2>&1; then
    if [ ! -f "$ROOT/build/.fb-npm-missing" ]; then
      say "npm not found: the Foxglove client test will be skipped (install Node.js 20 and npm, then ./run setup)"
      touch "$ROOT/build/.fb-npm-missing"
    fi
  elif mkdir -p "$ROOT/log" && (cd "$CLIENT" && npm ci --no-audit --no-fund --loglevel=error >"$ROOT/log/fb-npm-ci.txt" 2>&1); then
    echo "$client_sha" > "$CLIENT/node_modules/.fb-lock-sha256"
    rm -f "$ROOT/build/.fb-npm-missing"
    say "installed the npm packages of tests/foxglove_client"
  else
    say "npm ci failed in tests/foxglove_client (log/fb-npm-ci.txt): the Foxglove client test will be skipped"
  fi
fi
flock -u "$build_lock"
exec {build_lock}>&-
