# Sourced by check-arm64.sh and check-old-libs.sh: an apt configuration of their own, so Debian
# packages of another architecture or release can be fetched without touching the host's apt or
# dpkg state (nothing is installed; the caller unpacks the .deb files itself).
#
# private_apt_init DIR ARCH RELEASE
#   Writes DIR/sources.list with the host's Debian sites (as the host's apt lists them) for
#   RELEASE and its -updates and -security suites, ARCH only; resolves against an empty package
#   database; runs `apt-get update` into DIR. Sets the array `private_apt` (apt-get with these
#   options) for the caller.
private_apt_init() {
  local dir="$1" arch="$2" release="$3" codename site suite
  codename="$(. /etc/os-release && echo "${VERSION_CODENAME}")"
  mkdir -p "${dir}/lists/partial" "${dir}/cache/archives/partial"
  : > "${dir}/status"
  : > "${dir}/sources.list"
  while read -r site suite; do
    [[ "${suite}" == "${codename}" || "${suite}" == "${codename}"-* ]] || continue
    echo "deb [arch=${arch} signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] ${site}" \
      "${release}${suite#"${codename}"} main" >> "${dir}/sources.list"
  done < <(apt-get indextargets --format '$(SITE) $(RELEASE)' | sort -u)
  if [[ ! -s "${dir}/sources.list" ]]; then
    echo "no Debian ${codename} source in the host's apt configuration (run apt-get update first)" >&2
    return 1
  fi
  private_apt=(apt-get -qq -o "Dir::Etc::sourcelist=${dir}/sources.list" -o Dir::Etc::sourceparts=/dev/null
    -o "Dir::State::Lists=${dir}/lists" -o "Dir::State::status=${dir}/status" -o "Dir::Cache=${dir}/cache"
    -o "APT::Architecture=${arch}" -o "APT::Architectures::=${arch}" -o APT::Install-Recommends=false
    -o Debug::NoLocking=true)
  "${private_apt[@]}" update
}
