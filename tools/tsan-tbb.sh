#!/usr/bin/env bash
# Builds a ThreadSanitizer-instrumented libtbb.so.12 from Debian's own onetbb source package
# into build-tsan/tbb/ (about 45 s on 2 cores), for tools/sanitize.sh tsan.
#
# Why: Debian's libtbb is not instrumented, so TSan cannot see the synchronisation at the end of
# a parallel_for and reports every write in one loop and read in the next as a race. With this
# library first on LD_LIBRARY_PATH, our code and libopenvdb both run on an instrumented TBB of
# the same version (the headers we compile against are the system's, 2021.8), and TSan sees
# every happens-before edge TBB makes.
#
# Needs: the Debian archive's source lines (added to /etc/apt/sources.list.d/ when missing; root
# or sudo), dpkg-dev (apt-get source), cmake, ninja. Prints the library folder on stdout's last line.
set -euo pipefail
cd "$(dirname "$0")/.."
out=build-tsan/tbb
lib=$(find "$out/build" -name 'libtbb.so.12' 2>/dev/null | head -n1 || true)
if [ -n "$lib" ]; then dirname "$(readlink -f "$lib")"; exit 0; fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
version=$(dpkg-query -W -f='${source:Version}' libtbb-dev 2>/dev/null || true)
[ -n "$version" ] || { echo "tsan-tbb: libtbb-dev is not installed" >&2; exit 1; }
mkdir -p "$out/src"
if ! ls "$out"/src/onetbb_*.orig.tar.* >/dev/null 2>&1; then
  if ! apt-get source --print-uris "onetbb=$version" >/dev/null 2>&1; then
    # Debian 12 images list only binary packages: add the same archive's source lines.
    src=/etc/apt/sources.list.d/sdfcloth-deb-src.sources
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm bookworm-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      | $SUDO tee "$src" >/dev/null
    $SUDO apt-get update -qq
  fi
  command -v dpkg-source >/dev/null || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends dpkg-dev
  (cd "$out/src" && apt-get source --download-only "onetbb=$version" >/dev/null 2>&1)
fi
tarball=$(ls "$out"/src/onetbb_*.orig.tar.* | head -n1)
rm -rf "$out/src/tree" && mkdir -p "$out/src/tree"
tar -xf "$tarball" -C "$out/src/tree" --strip-components=1
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
cmake -S "$out/src/tree" -B "$out/build" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_SANITIZE=thread \
  -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF >/dev/null
cmake --build "$out/build" -j "${JOBS:-$(nproc)}" --target tbb >/dev/null
lib=$(find "$out/build" -name 'libtbb.so.12' | head -n1)
[ -n "$lib" ] || { echo "tsan-tbb: build produced no libtbb.so.12" >&2; exit 1; }
dirname "$(readlink -f "$lib")"
