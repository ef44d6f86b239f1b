#!/bin/sh
# Installs the build into a temporary prefix and renders from there, far from the source
# and build trees: the installed binary must find its modules in PREFIX/lib/lumina, and
# never look into the build folder. Then packs a Debian package and checks its Depends.
# Usage: install_test.sh BUILD_DIR
set -eu
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "install test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
cd "$tmp"
unset LUMINA_MODULE_DIR OCIO || true
lumina=$prefix/bin/lumina
scenes=$prefix/share/lumina/scenes
[ -f "$prefix/share/doc/lumina/README.md" ] || fail "README.md not installed"
[ -x "$prefix/bin/exr-compose" ] || fail "exr-compose not installed"

# The showcase as EXR (with its light passes) and a JPEG preview: the JPEG needs
# lumina-oiio.so. The installed exr-compose rebuilds the beauty from the passes.
"$lumina" render "$scenes/showcase.json" --width 160 --height 120 --aov passes -q -o "$tmp/s.exr" \
  --preview "$tmp/s.jpg" || fail "the installed lumina did not render the showcase"
[ -s "$tmp/s.exr" ] && [ -s "$tmp/s.jpg" ] || fail "outputs missing"
"$prefix/bin/exr-compose" passes "$tmp/s.exr" -o "$tmp/rebuilt.exr" > "$tmp/compose.log" 2>&1 \
  || fail "the installed exr-compose failed: $(cat "$tmp/compose.log")"
[ -s "$tmp/rebuilt.exr" ] || fail "exr-compose wrote nothing"
if [ -f "$prefix/lib/lumina/lumina-ocio.so" ]; then
  "$lumina" render "$scenes/showcase.json" --width 32 --height 24 -q -o "$tmp/f.png" --view filmic \
    || fail "the filmic view (lumina-ocio.so) failed from the prefix"
fi

# Without the installed module, the error names where it looked: the prefix only.
rm "$prefix/lib/lumina/lumina-oiio.so"
if "$lumina" render "$scenes/showcase.json" --width 16 --height 16 -q -o "$tmp/m.jpg" 2> "$tmp/err"; then
  fail "rendered a JPEG without lumina-oiio.so"
fi
grep -q "lumina-oiio.so not found (looked in $prefix/bin/lumina-oiio.so, $prefix/lib/lumina/lumina-oiio.so)" "$tmp/err" \
  || fail "unexpected message: $(cat "$tmp/err")"
grep -q "$build" "$tmp/err" && fail "the installed binary looked into the build tree: $(cat "$tmp/err")"

# The Debian package: its dependencies are the Debian packages of the libraries linked.
(cd "$build" && cpack -G DEB -B "$tmp/pack" > "$tmp/cpack.log") || fail "cpack failed: $(tail -5 "$tmp/cpack.log")"
deb=$(ls "$tmp"/pack/*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libembree3 libtbb libopenexr libpng libopenimageio; do
  echo "$depends" | grep -q "$lib" || fail "the package does not depend on $lib: $depends"
done
dpkg-deb -c "$deb" | grep -q './usr/bin/lumina$' || fail "usr/bin/lumina missing from the package"
dpkg-deb -c "$deb" | grep -q './usr/lib/.*lumina/lumina-oiio.so$' || fail "the module is missing from the package"
echo "install test: ok ($depends)"
