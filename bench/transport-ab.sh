#!/usr/bin/env bash
# A/B/C of the plant's peer isolation on one host: "shm" = Fast DDS shared memory for every
# exchange (the SHM transport, plant/sample and controller/command by data sharing: the setting
# before issue "fault isolation"), "isolated" = the shipped deploy/profiles (UDP loopback) with
# `plant_server --peer-isolation on` (the default with real rig I/O: nothing the plant exchanges
# goes through shared memory), "shared" = the same profiles with `--peer-isolation off` (the
# simulator's default: plant/sample and controller/command by data sharing).
# Runs bench/loop-bench.sh BENCH_ROWS=quick for each setting in turn, ROUNDS times, so drift on
# the machine hits all alike, and prints each figure's median (min..max) per setting.
#   bench/transport-ab.sh [build-dir] [rounds (3)] [seconds per realtime run (10)] [rate s (5)]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ROUNDS=${2:-3}
RUN_S=${3:-10}
RATE_S=${4:-5}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# "shm": the shipped QoS with the SHM transport as the only one.
cat >"$WORK/local-before.xml" <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>maglev_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="maglev_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>maglev_shm</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
XML
BEFORE="deploy/profiles/qos.xml:$WORK/local-before.xml"
AFTER="deploy/profiles/qos.xml:deploy/profiles/local.xml"

SETTINGS="shm isolated shared"
for round in $(seq "$ROUNDS"); do
  for setting in $SETTINGS; do
    echo "== round $round/$ROUNDS: $setting ==" >&2
    profiles=$AFTER
    extra="--peer-isolation off"
    [ "$setting" = shm ] && profiles=$BEFORE
    [ "$setting" = isolated ] && extra="--peer-isolation on"
    BENCH_ROWS=quick ROWS_OUT="$WORK/$setting.$round" MAGLEV_DDS_PROFILES=$profiles PLANT_EXTRA=$extra \
      bench/loop-bench.sh "$BUILD" "$RUN_S" "$RATE_S" >/dev/null 2>"$WORK/$setting.$round.log" ||
      { echo "loop-bench failed ($setting, round $round):" >&2; tail -5 "$WORK/$setting.$round.log" >&2; }
  done
done

echo
echo "plant peer isolation, $ROUNDS rounds, medians (min..max) per setting"
python3 - "$WORK" "$ROUNDS" $SETTINGS <<'PY'
import os, statistics, sys
work, rounds, settings = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
figures = {}  # name -> setting -> [values]
order = []
for setting in settings:
    for r in range(1, rounds + 1):
        path = os.path.join(work, "%s.%d" % (setting, r))
        if not os.path.exists(path):
            continue
        for line in open(path):
            f = line.rstrip("\n").split("|")
            name, value, unit, base = f[0], f[1], f[2], f[3]
            for key, v in ((name + " [" + unit + "]", value), (name + " / baseline", None)):
                if v is None:
                    try:
                        v = float(value) / float(base)
                    except (ValueError, ZeroDivisionError):
                        continue
                try:
                    v = float(v)
                except ValueError:
                    continue
                if key not in figures:
                    figures[key] = {}
                    order.append(key)
                figures[key].setdefault(setting, []).append(v)
def cell(vs):
    if not vs:
        return "n/a"
    return "%.3g (%.3g..%.3g)" % (statistics.median(vs), min(vs), max(vs))
print("%-52s" % "figure" + "".join("%24s" % name for name in settings))
for key in order:
    print("%-52s" % key + "".join("%24s" % cell(figures[key].get(name)) for name in settings))
PY
