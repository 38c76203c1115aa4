# Sourced by the scripts: UOS_CACHE, where downloads and venvs are kept between runs
# (default /var/cache/uos, or ~/.cache/uos when that is not writable).
UOS_CACHE=${UOS_CACHE:-/var/cache/uos}
if ! { mkdir -p "$UOS_CACHE" 2>/dev/null && [ -w "$UOS_CACHE" ]; }; then UOS_CACHE=$HOME/.cache/uos; fi
mkdir -p "$UOS_CACHE"
