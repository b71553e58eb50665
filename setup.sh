#!/usr/bin/env bash
# One-command set-up on Debian 12: Debian's ROS 1 and PCL, a venv on /usr/bin/python3 that also sees
# them, pinned pip packages and a catkin workspace in .ws/.  Idempotent: every step is skipped when
# what it produces is already up to date.  With --demo it then starts the main demo.
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$root"

demo=0
for arg in "$@"; do
  case "$arg" in
    --demo) demo=1 ;;
    *) echo "setup.sh: unknown argument '$arg' (only --demo is known)" >&2; exit 2 ;;
  esac
done

stamp_ok() {  # stamp_ok NAME FILE...: true when .setup-stamp-NAME is newer than every FILE
  local stamp=".setup-stamp-$1"; shift
  [ -f "$stamp" ] || return 1
  for f in "$@"; do [ "$f" -nt "$stamp" ] && return 1; done
  return 0
}

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

mapfile -t debian_packages < <(grep -vE '^\s*(#|$)' config/debian-packages.txt)
if ! stamp_ok debian config/debian-packages.txt; then
  missing=$(dpkg-query -W -f='${db:Status-Abbrev} ${Package}\n' "${debian_packages[@]}" 2>/dev/null \
            | awk '$1 != "ii" {print $2}'; \
            for p in "${debian_packages[@]}"; do dpkg-query -W "$p" >/dev/null 2>&1 || echo "$p"; done)
  if [ -n "$missing" ]; then
    echo "setup.sh: installing Debian packages: $(echo $missing | tr '\n' ' ')"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      "${debian_packages[@]}" >/dev/null
  fi
  touch .setup-stamp-debian
fi

if [ ! -x .venv/bin/python3 ]; then
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
if ! stamp_ok pip config/pip-requirements.txt config/pip-constraints.txt; then
  echo "setup.sh: installing pip packages into .venv"
  .venv/bin/python3 -m pip install -q -c config/pip-constraints.txt -r config/pip-requirements.txt \
    >.venv/pip-install.log 2>&1 || { grep -v "is ignored" .venv/pip-install.log | tail -30 >&2; exit 1; }
  touch .setup-stamp-pip
fi

# The workspace's package is a folder of links to the repository's entries, so edits need no
# rebuild except for messages and CMake changes, which the stamp below watches.  It is not one link
# to the whole repository: that holds .ws itself, and rosrun's `find -L` then walks the loop and
# prints "File system loop detected" on every run.
package_dir=.ws/src/semantic_map_navigation
mkdir -p .ws/src
[ -L "$package_dir" ] && rm "$package_dir"
mkdir -p "$package_dir"
for entry in *; do  # the repository's entries; dot-folders (.ws, .venv, .git) are left out
  [ "$entry" = test-results ] && continue
  [ -e "$package_dir/$entry" ] || ln -s "../../../$entry" "$package_dir/$entry"
done
for link in "$package_dir"/*; do  # entries the repository no longer has
  if [ -L "$link" ] && [ ! -e "$link" ]; then rm "$link"; fi
done
build_inputs=(CMakeLists.txt package.xml setup.py msg/*.msg srv/*.srv env-hooks/*)
if ! stamp_ok catkin "${build_inputs[@]}" || [ ! -f .ws/devel/setup.bash ]; then
  echo "setup.sh: building the catkin workspace"
  (
    # shellcheck disable=SC1091
    source .venv/bin/activate
    # --force-cmake: a message or service that gains a dependency (a new field type) needs cmake again.
    cd .ws && catkin_make --force-cmake -DPYTHON_EXECUTABLE="$root/.venv/bin/python3" >/tmp/semantic_map_navigation_build.log 2>&1 \
      || { tail -40 /tmp/semantic_map_navigation_build.log >&2; exit 1; }
  )
  touch .setup-stamp-catkin
fi

if [ "$demo" -eq 1 ]; then
  exec "$root/with_env.sh" roslaunch semantic_map_navigation demo.launch
fi
echo "setup.sh: ready (run ./run_tests.sh, or ./setup.sh --demo)"
