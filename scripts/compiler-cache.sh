# Sourced by scripts/build, scripts/sanitize and scripts/fuzz (with $root set): compiles
# through ccache when it works here, else directly. Sets `compiler_cache`, the CMake options.
# The cache lives outside the checkout (ccache's default, ~/.cache/ccache), and paths are
# hashed relative to the checkout (CCACHE_BASEDIR), so a fresh clone of the same sources on
# the same machine (CI) reuses what an earlier build compiled. ccache hashes the
# preprocessed source, the compiler and its flags: a hit is the object the compiler makes.
compiler_cache=()
if command -v ccache >/dev/null 2>&1 && ccache --show-stats >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$root"
  compiler_cache=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
