#!/usr/bin/env bash
# Installs Mitsuba 3 (PyPI wheel) into a venv and a libLLVM for Dr.Jit's LLVM
# (CPU) backend, without root: the Debian package is unpacked with `dpkg -x`
# into $VENV/llvm. Idempotent: a second run only checks and prints.
#
#   bash bench/mitsuba/install.sh            # venv at ${LUMO_MITSUBA_VENV:-/tmp/lumo-mitsuba}
#   export DRJIT_LIBLLVM_PATH=...            # the line it prints at the end
#
# Environment: LUMO_MITSUBA_VENV (venv folder), LUMO_LLVM_PKG (Debian package,
# default libllvm19), PYTHON (interpreter for the venv, default python3).
set -euo pipefail

VENV="${LUMO_MITSUBA_VENV:-/tmp/lumo-mitsuba}"
PKG="${LUMO_LLVM_PKG:-libllvm19}"
PY="${PYTHON:-python3}"

if [ ! -x "$VENV/bin/python" ]; then
    echo "creating venv $VENV" >&2
    "$PY" -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c 'import mitsuba, numpy' 2>/dev/null; then
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet mitsuba numpy
fi
"$VENV/bin/python" -c 'import mitsuba, drjit; print("mitsuba", mitsuba.__version__, "drjit", drjit.__version__)'

# --- libLLVM: apt-get download needs no root; dpkg -x unpacks without installing.
LLVM_DIR="$VENV/llvm"
find_so() { find "$LLVM_DIR" -name 'libLLVM*.so*' -type f 2>/dev/null | sort | head -n 1; }
SO="$(find_so || true)"
if [ -z "$SO" ]; then
    mkdir -p "$LLVM_DIR/debs"
    (
        cd "$LLVM_DIR/debs"
        if ! apt-get download "$PKG" >/dev/null 2>&1; then
            echo "apt-get download $PKG failed; running apt-get update first" >&2
            apt-get update >/dev/null
            apt-get download "$PKG"
        fi
    )
    for deb in "$LLVM_DIR"/debs/*.deb; do dpkg -x "$deb" "$LLVM_DIR"; done
    SO="$(find_so)"
fi
[ -n "$SO" ] || { echo "no libLLVM*.so found under $LLVM_DIR" >&2; exit 1; }

# Dependencies of the .so that this machine lacks (a slim image may miss
# libz3-4, libedit2, ...): each Depends of $PKG not installed is fetched and
# unpacked the same way, and its library folder goes on LD_LIBRARY_PATH.
LIBDIR="$(dirname "$SO")"
ldd_missing() { LD_LIBRARY_PATH="$LIBDIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ldd "$SO" | awk '/not found/ {print $1}'; }
if [ -n "$(ldd_missing)" ]; then
    for dep in $(apt-cache depends "$PKG" | awk '$1 == "Depends:" {print $2}' | tr -d '<>'); do
        dpkg -s "$dep" >/dev/null 2>&1 && continue
        ls "$LLVM_DIR"/debs/"${dep}"_*.deb >/dev/null 2>&1 && continue
        echo "fetching missing dependency $dep" >&2
        (cd "$LLVM_DIR/debs" && apt-get download "$dep")
        dpkg -x "$LLVM_DIR"/debs/"${dep}"_*.deb "$LLVM_DIR"
    done
    # Their libraries may sit in lib/ rather than usr/lib/: link them beside libLLVM.
    find "$LLVM_DIR" -path "$LLVM_DIR/debs" -prune -o -name '*.so.*' -print | while read -r f; do
        [ -e "$LIBDIR/$(basename "$f")" ] || ln -s "$f" "$LIBDIR/$(basename "$f")"
    done
fi
missing="$(ldd_missing)"
[ -z "$missing" ] || { echo "libLLVM still lacks: $missing" >&2; exit 1; }

# Check the backend really comes up.
DRJIT_LIBLLVM_PATH="$SO" LD_LIBRARY_PATH="$LIBDIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
    "$VENV/bin/python" -c 'import mitsuba as mi; mi.set_variant("llvm_ad_rgb"); print("variant", mi.variant(), "ok")'

echo "export DRJIT_LIBLLVM_PATH=$SO"
if LD_LIBRARY_PATH= ldd "$SO" | grep -q 'not found'; then
    echo "export LD_LIBRARY_PATH=$LIBDIR\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
fi
