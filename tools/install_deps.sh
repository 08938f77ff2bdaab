#!/bin/sh
# Installs the Debian 12 packages depthsim needs that are not installed yet.
# Run as root (or with sudo available). Installs nothing when all are present.
set -eu

# Build tools and libraries (every dependency is a Debian package; nothing is
# downloaded at build or test time).
PACKAGES="
cmake ninja-build g++ pkg-config
libembree-dev libtbb-dev libeigen3-dev
libopenexr-dev libimath-dev python3-imath
libopenimageio-dev openimageio-tools libopencv-core-dev
libtinygltf-dev nlohmann-json3-dev libcli11-dev libfmt-dev
libgtest-dev libgmock-dev
clang-format-14
clang-14 libclang-rt-14-dev libfuzzer-14-dev
libopencv-dev
python3 python3-jsonschema
chromium
"
# Notes: OpenImageIO's CMake package needs libopencv-core-dev and the
# openimageio-tools binaries present, and Imath's needs python3-imath, or their
# imported targets fail. libopencv-dev is used by tests only, as a reference
# implementation; python3-jsonschema checks scene files against the schema; chromium
# (headless) is used by the score report's browser test only.
# clang-format-14 checks the formatting in .ci/run (tools/check_format.sh).
# clang-14 builds the sanitizer suites and the fuzz targets (tools/sanitize.sh,
# tools/fuzz.sh): libclang-rt-14-dev has the ASan, UBSan, LSan and TSan runtimes,
# libfuzzer-14-dev libFuzzer.

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    echo "install_deps: all packages present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" != "0" ]; then
    SUDO="sudo"
fi
echo "install_deps: installing:$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing
