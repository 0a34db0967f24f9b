#!/usr/bin/env bash
# Build Powerlifted (Corrêa et al., ICAPS 2020/2021; https://github.com/abcorrea/powerlifted) for
# benchmarks/planners.py --planners powerlifted.
#
#   benchmarks/peers/build_powerlifted.sh [SOURCE]
#
# SOURCE: a Powerlifted source folder or a bare git directory of it (default: the mirror
# $POWERLIFTED_MIRROR, /work/.mirror/abcorrea+powerlifted/repo). The source is copied to
# $ADA_POWERLIFTED_CACHE/src (default ~/.cache/ada/peers/powerlifted/src), patched with
# benchmarks/peers/powerlifted-rule-base.patch (a heap-buffer-overflow in the Datalog rule
# normalisation that crashes every delete-relaxation heuristic on Mini Minecraft), and built
# Release the way its build.py does -- but with cmake and `make -j1` run here (build.py hard-codes
# `make -j5`) under `nice -n 19`. The translator is pure Python (standard library only): nothing to
# install. Last line of output: the path of the driver, $ADA_POWERLIFTED_CACHE/src/powerlifted.py.
# A build that is already there for the same source commit and patch is reused (FORCE=1 rebuilds).
# Without cmake, make or a C++ compiler: prints "skip: ..." and exits 0.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PATCH="$HERE/powerlifted-rule-base.patch"
CACHE="${ADA_POWERLIFTED_CACHE:-$HOME/.cache/ada/peers/powerlifted}"
MIRROR="${POWERLIFTED_MIRROR:-/work/.mirror/abcorrea+powerlifted/repo}"
SOURCE="${1:-$MIRROR}"
JOBS="${JOBS:-1}"

for tool in cmake make; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "skip: $tool not found (Powerlifted needs CMake >= 3.14, make and a C++17 compiler)"
        exit 0
    fi
done
CXX_BIN="${CXX:-}"
if [ -z "$CXX_BIN" ]; then
    for c in g++ c++ clang++; do
        if command -v "$c" >/dev/null 2>&1; then CXX_BIN="$c"; break; fi
    done
fi
if [ -z "$CXX_BIN" ] || ! command -v "$CXX_BIN" >/dev/null 2>&1; then
    echo "skip: no C++ compiler found (g++, c++ or clang++; Powerlifted needs C++17)"
    exit 0
fi

if [ ! -e "$SOURCE" ]; then
    if [ $# -eq 0 ]; then
        echo "skip: no Powerlifted source (no mirror at $MIRROR; pass a source folder: $0 SOURCE)"
        exit 0
    fi
    echo "error: no such source: $SOURCE" >&2
    exit 2
fi

# the commit of the source, when it is known
# (a git directory without a work tree: HEAD and objects/ at its top; the mirror has no config, so
# `git rev-parse --is-bare-repository` cannot tell)
if [ -f "$SOURCE/HEAD" ] && [ -d "$SOURCE/objects" ] && git --git-dir="$SOURCE" rev-parse HEAD >/dev/null 2>&1; then
    KIND=bare
    COMMIT="$(git --git-dir="$SOURCE" rev-parse HEAD)"
elif git -C "$SOURCE" rev-parse HEAD >/dev/null 2>&1; then
    KIND=tree
    COMMIT="$(git -C "$SOURCE" rev-parse HEAD)"
    if [ -n "$(git -C "$SOURCE" status --porcelain 2>/dev/null)" ]; then COMMIT="$COMMIT+local-changes"; fi
else
    KIND=tree
    COMMIT=unknown
fi
[ "$KIND" = bare ] || [ -f "$SOURCE/powerlifted.py" ] || { echo "error: $SOURCE has no powerlifted.py" >&2; exit 2; }

PATCH_SUM="$(sha256sum "$PATCH" | cut -c1-16)"
STAMP="commit $COMMIT patch $PATCH_SUM"
SRC="$CACHE/src"
BIN="$SRC/builds/release/search/search"
if [ "${FORCE:-0}" != 1 ] && [ -x "$BIN" ] && [ -f "$CACHE/STAMP" ] && [ "$(cat "$CACHE/STAMP")" = "$STAMP" ] \
        && [ "$COMMIT" != unknown ]; then
    echo "up to date: Powerlifted $COMMIT, patched ($PATCH_SUM), in $SRC" >&2
    echo "$SRC/powerlifted.py"
    exit 0
fi

echo "building Powerlifted $COMMIT from $SOURCE into $SRC" >&2
rm -rf "$SRC" "$CACHE/STAMP"
mkdir -p "$SRC"
if [ "$KIND" = bare ]; then
    git --git-dir="$SOURCE" archive HEAD | tar -x -C "$SRC"
else
    (cd "$SOURCE" && tar -c --exclude=./builds --exclude=./.git .) | tar -x -C "$SRC"
fi

echo "applying $PATCH" >&2
if command -v patch >/dev/null 2>&1; then
    patch -p1 -d "$SRC" --forward --no-backup-if-mismatch < "$PATCH" >&2
else
    git -C "$SRC" apply -p1 "$PATCH" 2>/dev/null || (cd "$SRC" && git apply -p1 "$PATCH")
fi

# what build.py does, with our job count
BUILD="$SRC/builds/release"
mkdir -p "$BUILD/search"
cp -r "$SRC/src/translator" "$BUILD/translator"
nice -n 19 cmake -S "$SRC/src/search" -B "$BUILD/search" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$(command -v "$CXX_BIN")" >&2
nice -n 19 make -C "$BUILD/search" -j"$JOBS" >&2
[ -x "$BIN" ] || { echo "error: the build did not produce $BIN" >&2; exit 1; }
echo "$STAMP" > "$CACHE/STAMP"
echo "built: $BIN (Powerlifted $COMMIT, patched with $(basename "$PATCH"))" >&2
echo "$SRC/powerlifted.py"
