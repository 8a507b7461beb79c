#!/bin/sh
# System libraries for off-screen rendering with the vtk wheel (EGL over Mesa's llvmpipe), and
# those the gmsh wheel loads.
#
# The vtk >= 9.4 wheel links no GL library; at run time it dlopens libEGL.so.1 (glvnd), which
# loads Mesa's EGL vendor library and its software rasteriser. On Debian/Ubuntu these come from
#   libegl1          libEGL.so.1 and libGLdispatch (glvnd)
#   libegl-mesa0     libEGL_mesa.so.0 and the glvnd vendor file 50_mesa.json
#   libgl1-mesa-dri  dri/swrast_dri.so (llvmpipe, the renderer itself)
# No X server, libGL, libX11 or Xvfb is needed (viz/_render.py selects vtkEGLRenderWindow).
#
# The gmsh wheel (the optional extra `remesh`, docs/ale_remesh.md) links its GUI's libraries
# and OpenMP: loading libgmsh.so needs them even when nothing is drawn (no display needed):
#   libglu1-mesa libgl1  libGLU.so.1, libGL.so.1
#   libx11-6 libxext6 libxrender1 libxcursor1 libxfixes3 libxft2 libxinerama1  X11 client libs
#   libfontconfig1       libfontconfig.so.1
#   libgomp1             libgomp.so.1 (OpenMP)
#
# Idempotent: installs only the packages dpkg does not report as installed; as root, or
# through sudo when not root. Usage: sh viz/install_system_deps.sh
set -eu

PACKAGES="libegl1 libegl-mesa0 libgl1-mesa-dri"
GMSH_PACKAGES="libglu1-mesa libgl1 libx11-6 libxext6 libxrender1 libxcursor1 libxfixes3 libxft2 \
libxinerama1 libfontconfig1 libgomp1"
PACKAGES="$PACKAGES $GMSH_PACKAGES"

if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "install_system_deps: not a Debian-based system; install EGL + Mesa (llvmpipe) and gmsh's libraries yourself" >&2
    exit 1
fi

missing=""
for pkg in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $pkg"
    fi
done

if [ -z "$missing" ]; then
    echo "install_system_deps: all present ($PACKAGES)"
    exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
else
    echo "install_system_deps: missing$missing; run as root: apt-get install$missing" >&2
    exit 1
fi

echo "install_system_deps: installing$missing"
$SUDO apt-get update
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing
