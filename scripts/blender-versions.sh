# Sourced by the Blender test scripts: the Blenders the add-on supports and how to run a
# script in each. Debian's Blender 3.4.1 runs it headless; 4.5 LTS and 5.0 are bpy wheels in
# venvs under the cache folder (scripts/install-bpy.sh installs them; failures are the caller's).
source scripts/cache-dir.sh
export UOS_BUILD_DIR=$(realpath "${UOS_BUILD_DIR:-build}")
BLENDER_VERSIONS=(3.4 4.5 5.0)
BPY_VERSIONS=(4.5 5.0)

# run_in_blender VERSION SCRIPT [ARGS...]: SCRIPT in that Blender, ARGS after "--".
run_in_blender() {
  local version=$1 script=$2
  shift 2
  if [ "$version" = 3.4 ]; then
    blender -b --factory-startup --python-exit-code 1 --python "$script" -- "$@"
  else
    "$UOS_CACHE/bpy-$version/bin/python" "$script" -- "$@"
  fi
}
