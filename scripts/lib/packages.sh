# Sourced by the scripts that need Debian packages (scripts/setup.sh, scripts/fuzz.sh,
# bench/twofluid_work_precision.sh).
# install_missing WHO PACKAGE...: installs the packages not yet installed (apt-get, as root
# or with sudo), saying "WHO: installing ..." on stderr; does nothing when all are there.
install_missing() {
  local who="$1"; shift
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  echo "$who: installing ${missing[*]}" >&2
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >&2
}
