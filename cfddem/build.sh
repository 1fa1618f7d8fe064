#!/usr/bin/env bash
# Build the cfddem solver (cfddemFoam): an OpenFOAM v1912 application linked in-process with LIGGGHTS.
#
# Idempotent and fast when up to date:
#   1. installs the Debian packages if missing (needs root; CI runs as root),
#   2. adds a deb-src entry and downloads the openfoam source package into cfddem/build/src-cache
#      (Debian ships the OpenFOAM libraries but no headers or wmake),
#   3. extracts only the headers we compile against and makes the lnInclude folders,
#   4. compiles cfddem/src/*.C with Debian's settings (linux64 Gcc DP label-32 Opt SYSTEMOPENMPI)
#      against /usr/lib/lib*.so and libliggghts.so.3.
# Output: cfddem/build/bin/cfddemFoam, cfddem/build/BUILD_OK (stamp with versions).
# Usage: bash cfddem/build.sh [-j N]     (default -j 2)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD="$HERE/build"
JOBS=2
if [[ "${1:-}" == "-j" ]]; then JOBS="$2"; fi
OF_VERSION=1912.200626
OF_TOP="openfoam-OpenFOAM-v${OF_VERSION}"
SRC_CACHE="$BUILD/src-cache"
OF_SRC="$BUILD/openfoam-src"          # extracted subset of the OpenFOAM source tree
PKGS=(openfoam liggghts libliggghts-dev libopenmpi-dev openmpi-bin g++ pkg-config)
log() { echo "[cfddem/build] $*"; }
die() { echo "[cfddem/build] ERROR: $*" >&2; rm -f "$BUILD/BUILD_OK"; exit 1; }

# ---- 1. Debian packages --------------------------------------------------------------------------
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SRC_LIST=/etc/apt/sources.list.d/slugflow-cfddem-src.sources
need_update=0
if [[ ! -f "$SRC_LIST" ]]; then
  [[ $EUID -eq 0 ]] || die "need root to add $SRC_LIST (deb-src for bookworm main)"
  cat > "$SRC_LIST" <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  need_update=1
fi
if ((${#missing[@]})) || ! command -v dpkg-source >/dev/null; then
  [[ $EUID -eq 0 ]] || die "missing packages ${missing[*]} (run as root: apt-get install -y ${PKGS[*]} dpkg-dev)"
  need_update=1
fi
if ((need_update)); then
  log "apt-get update"
  apt-get update -q >/dev/null || die "apt-get update failed"
fi
if ((${#missing[@]})) || ! command -v dpkg-source >/dev/null; then
  log "installing ${missing[*]} dpkg-dev"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${PKGS[@]}" dpkg-dev >/dev/null \
    || die "apt-get install failed"
fi

# ---- 2. source package -----------------------------------------------------------------------------
mkdir -p "$SRC_CACHE"
ORIG="$SRC_CACHE/openfoam_${OF_VERSION}.orig.tar.bz2"
if [[ ! -s "$ORIG" ]]; then
  log "downloading the openfoam source package (45 MB)"
  (cd "$SRC_CACHE" && apt-get source --download-only -q "openfoam=${OF_VERSION}-1" >/dev/null 2>&1) \
    || (cd "$SRC_CACHE" && apt-get source --download-only -q openfoam >/dev/null 2>&1) \
    || die "apt-get source --download-only openfoam failed (is the deb-src entry in $SRC_LIST usable?)"
  [[ -s "$ORIG" ]] || die "expected $ORIG after download"
fi

# ---- 3. headers + lnInclude -------------------------------------------------------------------------
PARTS=(src/OpenFOAM src/OSspecific/POSIX src/finiteVolume src/meshTools src/fileFormats src/surfMesh)
if [[ ! -f "$OF_SRC/.extracted" ]]; then
  log "extracting ${PARTS[*]}"
  rm -rf "$OF_SRC" && mkdir -p "$OF_SRC"
  tar xjf "$ORIG" -C "$OF_SRC" --strip-components=1 "${PARTS[@]/#/$OF_TOP/}" "$OF_TOP/wmake/rules" \
    || die "extracting the source package failed"
  for part in "${PARTS[@]}"; do
    d="$OF_SRC/$part"; mkdir -p "$d/lnInclude"
    # same as wmakeLnInclude: a flat folder of links to every header/template source below
    (cd "$d/lnInclude" && find .. -path ../lnInclude -prune -o \
        \( -name '*.[CHh]' -o -name '*.hxx' -o -name '*.cxx' -o -name '*.type' \) -type f -print \
      | while read -r f; do ln -sf "$f" .; done)
  done
  touch "$OF_SRC/.extracted"
fi

# ---- 4. compile ------------------------------------------------------------------------------------
mkdir -p "$BUILD/obj" "$BUILD/bin"
MPI_INC="$(pkg-config --cflags-only-I ompi-c 2>/dev/null || echo -I/usr/lib/x86_64-linux-gnu/openmpi/include)"
CXXFLAGS=(-std=c++11 -m64 -DOPENFOAM=1912 -DWM_DP -DWM_LABEL_SIZE=32 -O3 -DNoRepository
          -ftemplate-depth-100 -fPIC -Wno-old-style-cast -Wno-unused-parameter -Wno-deprecated-copy
          -DOMPI_SKIP_MPICXX $MPI_INC -I/usr/include/liggghts -I"$HERE/src"
          -I"$OF_SRC/src/finiteVolume/lnInclude" -I"$OF_SRC/src/meshTools/lnInclude"
          -I"$OF_SRC/src/OpenFOAM/lnInclude" -I"$OF_SRC/src/OSspecific/POSIX/lnInclude")
LDFLAGS=(-Xlinker --add-needed -Xlinker --no-as-needed -L/usr/lib
         -lfiniteVolume -lmeshTools -lOpenFOAM -lPstream -l:libliggghts.so.3 -l:libmpi.so.40 -ldl -lm)
BIN="$BUILD/bin/cfddemFoam"
SRCS=("$HERE"/src/*.C)
HDRS=("$HERE"/src/*.H)
objs=(); stale=0
flags_sig="$(echo "${CXXFLAGS[*]}" | md5sum | cut -c1-12)"
[[ -f "$BUILD/obj/flags" && "$(cat "$BUILD/obj/flags")" == "$flags_sig" ]] || { rm -f "$BUILD"/obj/*.o; echo "$flags_sig" > "$BUILD/obj/flags"; }
newest_hdr=0
for h in "${HDRS[@]}"; do [[ -f "$h" ]] && { t=$(stat -c %Y "$h"); ((t > newest_hdr)) && newest_hdr=$t; }; done
pids=()
for s in "${SRCS[@]}"; do
  o="$BUILD/obj/$(basename "${s%.C}").o"; objs+=("$o")
  if [[ ! -f "$o" || "$s" -nt "$o" || $(stat -c %Y "$o") -lt $newest_hdr ]]; then
    stale=1
    log "compiling $(basename "$s")"
    g++ "${CXXFLAGS[@]}" -c "$s" -o "$o.tmp" && mv "$o.tmp" "$o" &
    pids+=($!)
    if ((${#pids[@]} >= JOBS)); then wait "${pids[0]}" || die "compiling failed"; pids=("${pids[@]:1}"); fi
  fi
done
for p in "${pids[@]}"; do wait "$p" || die "compiling failed"; done
if ((stale)) || [[ ! -x "$BIN" ]]; then
  log "linking $BIN"
  g++ -o "$BIN.tmp" "${objs[@]}" "${LDFLAGS[@]}" && mv "$BIN.tmp" "$BIN" || die "linking failed"
fi
{
  echo "cfddemFoam=$BIN"
  # the sum cfddem/build_info.py:sources_sha256 recomputes (run.json records it as versions.cfddemFoam)
  echo "sources_sha256=$(cd "$HERE/src" && LC_ALL=C; for f in *.[CH]; do sha256sum "$f"; done | sha256sum | cut -d' ' -f1)"
  echo "openfoam=$(dpkg-query -W -f='${Version}' openfoam)"
  echo "liggghts=$(dpkg-query -W -f='${Version}' libliggghts3 2>/dev/null || dpkg-query -W -f='${Version}' liggghts)"
  echo "openmpi=$(dpkg-query -W -f='${Version}' libopenmpi3 2>/dev/null || echo unknown)"
} > "$BUILD/BUILD_OK.tmp" && mv "$BUILD/BUILD_OK.tmp" "$BUILD/BUILD_OK"
log "up to date: $BIN"
