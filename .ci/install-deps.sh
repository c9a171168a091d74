# Sourced by tests/run and bench/run: installs the Debian packages raypick builds with, if any
# is missing. Nothing is installed by hand anywhere else.
raypick_packages="build-essential meson ninja-build pkg-config cmake libembree-dev libtbb-dev libglm-dev
  libtinygltf-dev nlohmann-json3-dev libmeshoptimizer-dev libdraco-dev libstb-dev libgtest-dev libgmock-dev
  binutils gnuplot-nox clang libclang-rt-14-dev valgrind python3-venv gltfpack nodejs
  libopenscenegraph-dev libirrlicht-dev libbullet-dev"

raypick_install_deps() { raypick_install_packages $raypick_packages; }

# Installs those of the given Debian packages that are missing.
raypick_install_packages() {
  local missing="" package
  for package in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
      missing="$missing $package"
    fi
  done
  [ -z "$missing" ] && return 0
  echo "installing Debian packages:$missing" >&2
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq >&2 && $sudo apt-get install -y -qq --no-install-recommends $missing >&2
}

# glTF-Transform's command-line tool (npm), which the compressed-glTF tests and the benchmark run
# to write Draco and meshopt files: installed under build/node, pinned.
raypick_install_node_tools() {
  local root=$1
  [ -x "$root/build/node/node_modules/.bin/gltf-transform" ] && return 0
  if ! command -v npm >/dev/null 2>&1; then
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "installing Debian package: npm" >&2
    export DEBIAN_FRONTEND=noninteractive
    { $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends npm; } >&2 || return 1
  fi
  mkdir -p "$root/build/node"
  echo "installing @gltf-transform/cli with npm" >&2
  npm install --prefix "$root/build/node" --no-audit --no-fund --loglevel=error @gltf-transform/cli@4.5.1 >&2
}

# three.js and three-mesh-bvh for the benchmark's peer rows (bench/threejs.cpp), in a folder of
# their own; prints that folder's node_modules.
raypick_install_bench_node_packages() {
  local root=$1 prefix="$1/build/node-bench"
  if [ ! -d "$prefix/node_modules/three-mesh-bvh" ]; then
    raypick_install_node_tools "$root" >/dev/null || return 1  # npm itself
    mkdir -p "$prefix"
    echo "installing three and three-mesh-bvh with npm" >&2
    npm install --prefix "$prefix" --no-audit --no-fund --loglevel=error three@0.187.0 three-mesh-bvh@0.10.0 >&2 ||
      return 1
  fi
  echo "$prefix/node_modules"
}
