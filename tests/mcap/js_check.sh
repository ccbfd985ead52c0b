# Sourced by the recorder tests after tests/multiprocess/common.sh, with
# $src and $js_dir set.
#
# js_check DESCRIPTION FILE...: the MCAP project's reader (@mcap/core) and
# the schema checks of conformance.mjs (ajv, @foxglove/schemas) read the
# files, one check named DESCRIPTION; skipped with a note when node or the
# npm packages (installed by the conformance test) are missing.
js_check() {
  local what=$1
  shift
  local pkg
  for pkg in @mcap/core ajv @foxglove/schemas; do
    if [ ! -d "$js_dir/node_modules/$pkg" ]; then
      echo "note: $js_dir has no $pkg (the conformance test installs the npm packages); the JS check is skipped"
      return 0
    fi
  done
  if ! command -v node >/dev/null; then
    echo "note: no node; the JS check is skipped"
    return 0
  fi
  cp "$src/tests/mcap/conformance.mjs" "$js_dir/"
  node "$js_dir/conformance.mjs" check "$@"
  check "$what" [ $? -eq 0 ]
}
