#!/usr/bin/env bash
# Installs the Debian 12 packages furnace needs to build, test and render (as root, or with sudo).
# Does nothing (and needs no network) when they are all present already.
set -euo pipefail
packages=(
    cmake make gcc g++ pkg-config
    libopenimageio-dev openimageio-tools  # EXR/PNG I/O, and oiiotool for tests
    libassimp-dev                         # mesh import
    libembree-dev                         # the Embree accelerator
    libjansson-dev                        # JSON scenes
    libssl-dev                            # SHA-256 of scene files (libcrypto)
    libcmocka-dev                         # unit tests
    libsqlite3-dev sqlite3                # the harness's results history (and a shell to query it)
    gnuplot-nox                           # the harness's plots (SVG)
    chromium                              # the test that opens a report in a headless browser
    libopenmpi-dev openmpi-bin            # renders split over MPI ranks (FURNACE_MPI), tests label mpi
    iproute2                              # ip netns: two "hosts" on one machine for the MPI tests
    jq                                    # the MPI suite test compares results.json without its timings
    valgrind                              # memcheck pass (tests/valgrind)
    clang libclang-rt-14-dev libomp-dev   # libFuzzer targets (ci/fuzz.sh)
    assimp-testmodels                     # fuzz seeds: malformed and odd OBJ/PLY files
)
missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
    exit 0
fi
echo "ci/install-deps.sh: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then
    sudo=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
