#!/bin/bash
# The Debian packages of this build (cmake/package.cmake), as a lab machine would take them:
# cpack builds maglev-hil and maglev-hil-dev into a scratch directory; their control fields are
# checked (Depends declared, the dev package on the runtime of the same version); apt resolves
# installing both on this Debian (simulated: nothing is installed); both are unpacked into a
# scratch root, where the runtime's controller_node answers --help and loads the example
# plugin built from the dev package's copy of examples/my_controller against <root>/usr alone.
#
#   tests/sdk/test_packages.sh BUILD_DIR CMAKE CPACK
set -euo pipefail

build=$(cd "$1" && pwd)
cmake=$2
cpack=$3
scratch=$(mktemp -d /tmp/maglev-packages-XXXXXX)
# What the unpacked programs find by themselves.
unset MAGLEV_PROFILES_DIR MAGLEV_DDS_PROFILES MAGLEV_PLUGIN_PATH
trap 'rm -rf "$scratch"' EXIT

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
step() { echo "== $* ($SECONDS s)"; }

step "cpack -G DEB"
"$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/packages" >"$scratch/cpack.log" 2>&1 ||
  { cat "$scratch/cpack.log"; fail "cpack"; }
runtime=$(ls "$scratch"/packages/maglev-hil_*.deb 2>/dev/null) || fail "no maglev-hil_*.deb"
dev=$(ls "$scratch"/packages/maglev-hil-dev_*.deb 2>/dev/null) || fail "no maglev-hil-dev_*.deb"
ls -l "$runtime" "$dev"

field() { dpkg-deb -f "$1" "$2"; }
step "control fields"
for deb in "$runtime" "$dev"; do
  dpkg-deb -f "$deb"
  echo
done
[ "$(field "$runtime" Package)" = maglev-hil ] || fail "runtime package name"
[ "$(field "$dev" Package)" = maglev-hil-dev ] || fail "dev package name"
version=$(field "$runtime" Version)
depends=$(field "$runtime" Depends)
# What the programs link (checked, not assumed): the package owning each library ldd names.
owner() {
  local path
  path=$(ldd "$build/bin/controller_node" "$build/bin/supervisor" |
    awk -v l="$1." 'index($1, l) == 1 { print $3; exit }')
  [ -n "$path" ] || return 1
  # usrmerge: ldd may say /lib/..., dpkg knows /usr/lib/... (or the other way round).
  for candidate in "$path" "/usr$path" "${path#/usr}"; do
    dpkg -S "$candidate" 2>/dev/null | head -1 | cut -d: -f1 && return 0
  done
  return 1
}
for lib in libfastrtps libfastcdr libyaml-cpp libspdlog libzstd libstdc++; do
  package=$(owner "$lib") || fail "no package owns the $lib the programs link"
  # Debian's shlibs may name a virtual package the owner provides (libspdlog1.10-fmt9).
  declared=""
  for name in $package $(dpkg-query -W -f='${Provides}' "$package" | sed 's/([^)]*)//g; s/,/ /g'); do
    case ", $depends," in
    *", $name "* | *", $name,"*) declared=$name ;;
    esac
  done
  [ -n "$declared" ] || fail "maglev-hil does not depend on $package (for $lib): Depends: $depends"
  echo "$lib: $package, declared as $declared"
done
case "$(field "$dev" Depends)" in
*"maglev-hil (= $version)"*) ;;
*) fail "maglev-hil-dev does not depend on maglev-hil (= $version)" ;;
esac
# /usr, and the programs stripped (a RelWithDebInfo build is ~200 MB a program).
dpkg-deb -c "$runtime" >"$scratch/runtime.files"
dpkg-deb -c "$dev" >"$scratch/dev.files"
grep -q ' ./usr/bin/controller_node$' "$scratch/runtime.files" || fail "no /usr/bin/controller_node"
grep -q ' ./usr/lib/cmake/maglev_hil/maglev_hilConfig.cmake$' "$scratch/dev.files" ||
  fail "no /usr/lib/cmake/maglev_hil/maglev_hilConfig.cmake"
if grep -q ' ./usr/local/' "$scratch/runtime.files" "$scratch/dev.files"; then
  fail "files under /usr/local"
fi
# Nothing in both (dpkg would refuse to install the second over the first).
comm -12 <(awk '$1 !~ /^d/ { print $NF }' "$scratch/runtime.files" | sort) \
  <(awk '$1 !~ /^d/ { print $NF }' "$scratch/dev.files" | sort) >"$scratch/both.files"
[ ! -s "$scratch/both.files" ] || { cat "$scratch/both.files"; fail "files in both packages"; }

step "apt-get install --simulate"
# -s takes no lock and changes nothing; it fails when a dependency cannot be resolved.
apt-get install --simulate --no-install-recommends "$runtime" "$dev" >"$scratch/apt.log" 2>&1 ||
  { cat "$scratch/apt.log"; fail "apt cannot install the packages"; }
grep -E '^Inst maglev-hil(-dev)? ' "$scratch/apt.log" || { cat "$scratch/apt.log"; fail "apt installs neither"; }

step "unpack into a scratch root"
root=$scratch/root
dpkg-deb -x "$runtime" "$root"
dpkg-deb -x "$dev" "$root"
"$root/usr/bin/controller_node" --help >"$scratch/help.txt" || fail "controller_node --help"
grep -q -- "--config" "$scratch/help.txt" || fail "controller_node --help says nothing of --config"
for program in plant_server supervisor maglev-recorder maglev-review maglev-design; do
  "$root/usr/bin/$program" --help >/dev/null || fail "$program --help"
done

step "build the example from the dev package against <root>/usr"
example=$root/usr/share/maglev_hil/examples/my_controller
"$cmake" -S "$example" -B "$scratch/example" -DCMAKE_PREFIX_PATH="$root/usr" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF \
  -DCMAKE_CXX_FLAGS=-Werror >"$scratch/configure.log" 2>&1 ||
  { cat "$scratch/configure.log"; fail "configure the example"; }
grep -q "^maglev_hil_DIR:PATH=$root/usr/lib/cmake/maglev_hil$" "$scratch/example/CMakeCache.txt" ||
  fail "the example did not use <root>/usr's package"
"$cmake" --build "$scratch/example" >"$scratch/build.log" 2>&1 ||
  { cat "$scratch/build.log"; fail "build the example"; }

step "controller_node loads the plugin"
# The build's copy of the controller file (its rig in <root>/usr/share), the plugin found on
# MAGLEV_PLUGIN_PATH: built and its closed loop checked, nothing started on DDS.
grep -q "^rig: $root/usr/share/maglev_hil/config/rigs/ball.yaml" "$scratch/example/lead_lag.yaml" ||
  fail "the example's build/lead_lag.yaml does not name <root>'s rig"
MAGLEV_PLUGIN_PATH=$scratch/example "$root/usr/bin/controller_node" \
  --config "$scratch/example/lead_lag.yaml" --check-config >"$scratch/check.txt" 2>&1 ||
  { cat "$scratch/check.txt"; fail "--check-config"; }
cat "$scratch/check.txt"
grep -q "controller 'lead_lag': type lead_lag (kind lead_lag), plugin $scratch/example/maglev_controller_lead_lag.so" \
  "$scratch/check.txt" || fail "--check-config did not build the lead_lag plugin's law"
# And as a node, on a domain and rig partition no test uses (tests lease 100..229), so nothing
# answers it: with <root>'s profiles it has built the controller and created its participant
# once it announces itself; then SIGINT.
log=$scratch/node.log
MAGLEV_PLUGIN_PATH=$scratch/example "$root/usr/bin/controller_node" --config "$example/lead_lag.yaml" \
  --rig sdk-package-test --domain 231 --claim-listen 0 >"$log" 2>&1 &
node=$!
announced=0
for _ in $(seq 200); do
  if grep -q "controller 'lead_lag' (lead_lag" "$log"; then
    announced=1
    break
  fi
  kill -0 $node 2>/dev/null || break
  sleep 0.1
done
kill -INT $node 2>/dev/null || true
for _ in $(seq 100); do
  kill -0 $node 2>/dev/null || break
  sleep 0.1
done
kill -KILL $node 2>/dev/null || true
status=0
wait $node || status=$?
cat "$log"
[ $announced = 1 ] || fail "controller_node never built the lead_lag controller"
[ $status = 0 ] || fail "controller_node exited with $status"

step "the unpacked programs read <root>'s profiles, not the source tree's"
# A profile file in <root> that Fast DDS refuses: a node that reads it stops, naming it; one that
# read the source tree's would run.
printf '<?xml version="1.0" encoding="UTF-8"?>\n<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles/></dds>\n' \
  >"$root/usr/share/maglev_hil/profiles/qos.xml"
status=0
MAGLEV_PLUGIN_PATH=$scratch/example timeout 30 "$root/usr/bin/controller_node" \
  --config "$example/lead_lag.yaml" --rig sdk-package-test --domain 231 --claim-listen 0 \
  >"$scratch/profiles.log" 2>&1 || status=$?
cat "$scratch/profiles.log"
case $status in
0 | 124) fail "controller_node ran without <root>'s profiles (exit $status)" ;;
esac
grep -q "could not be loaded.*: $root/usr/share/maglev_hil/profiles/qos.xml" "$scratch/profiles.log" ||
  fail "controller_node failed for another reason than <root>'s profiles"
step "done"
