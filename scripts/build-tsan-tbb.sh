#!/usr/bin/env bash
# Builds oneTBB from Debian's own source package (the version the system's libtbb-dev is, with
# Debian's patches) instrumented for ThreadSanitizer (its TBB_SANITIZE=thread option), once, into a
# cache outside the build trees: ${LZ_TSAN_TBB_DIR:-$HOME/.cache/lz/onetbb-tsan-<version>}. The TSan
# stage (scripts/sanitize.sh tsan) links against it, so TSan sees oneTBB's own synchronisation and
# needs no suppression for it. Nothing is downloaded but the source package from the Debian archive
# this machine already uses (a deb-src entry in a private apt state: the system's sources stay as
# they are). Prints the install prefix on its last line.
set -euo pipefail
version="$(dpkg-query -W -f='${Version}' libtbb-dev)"   # e.g. 2021.8.0-2+deb12u1
upstream="${version%%-*}"
prefix="${LZ_TSAN_TBB_DIR:-$HOME/.cache/lz/onetbb-tsan-$version}"
if [ -f "$prefix/.complete" ]; then
  echo "build-tsan-tbb: cached: $prefix"
  echo "$prefix"
  exit 0
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The archive this machine installs from, as a deb-src entry in a private apt state.
uri="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -1)"
uri="${uri:-http://deb.debian.org/debian}"
suite="$(. /etc/os-release && echo "$VERSION_CODENAME")"
mkdir -p "$work/lists/partial"
cat >"$work/src.sources" <<SRC
Types: deb-src
URIs: $uri
Suites: $suite $suite-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
apt_opts=(-o "Dir::Etc::SourceList=$work/src.sources" -o Dir::Etc::SourceParts=/dev/null -o "Dir::State::Lists=$work/lists")
apt-get "${apt_opts[@]}" update -qq
(cd "$work" && apt-get "${apt_opts[@]}" source --download-only "onetbb=$version" >/dev/null)
(cd "$work" && dpkg-source -x --no-check ./onetbb_"$version".dsc src >/dev/null)
cmake -S "$work/src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_SANITIZE=thread \
  -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
cmake --build "$work/build" -j "${LZ_JOBS:-$(nproc)}"
cmake --install "$work/build" >/dev/null
echo "onetbb $version ($upstream) with TBB_SANITIZE=thread" >"$prefix/.complete"
echo "build-tsan-tbb: built: $prefix"
echo "$prefix"
