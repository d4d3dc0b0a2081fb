# SPDX-License-Identifier: BSD-3-Clause
#
# Sourced by tools/knowrob-tests and tools/knowrob-load-times:
#   knowrob_stage DIR STAGE [OWL_DIR...]
# stages the ROS packages of DIR (<pkg>/prolog, <pkg>/owl) into STAGE as
# symlinks, adds the OWL files of each OWL_DIR that a package lacks (KnowRob
# keeps some elsewhere), and writes STAGE/packages.pl with one
# '$ros_package'(Name, Dir) fact per package for tools/knowrob/ros.pl.
knowrob_stage() {
  local dir=$1 stage=$2 pkgdir pkg f d
  shift 2
  : >"$stage/packages.pl"
  for pkgdir in "$dir"/*/; do
    pkg=$(basename "$pkgdir")
    [ -d "$pkgdir/prolog" ] || [ -d "$pkgdir/owl" ] || continue
    mkdir -p "$stage/$pkg/owl"
    [ -d "$pkgdir/prolog" ] && ln -s "$pkgdir/prolog" "$stage/$pkg/prolog"
    for f in "$pkgdir"/owl/*; do [ -e "$f" ] && ln -s "$f" "$stage/$pkg/owl/"; done
    for d in "$@"; do
      for f in "$d"/*.owl; do
        [ -e "$f" ] && [ ! -e "$stage/$pkg/owl/$(basename "$f")" ] && ln -s "$f" "$stage/$pkg/owl/"
      done
    done
    printf "'\$ros_package'('%s', '%s').\n" "$pkg" "$stage/$pkg" >>"$stage/packages.pl"
  done
}
