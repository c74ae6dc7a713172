#!/usr/bin/env bash
# A lab's DDS Security material (Fast DDS built-in plugins: PKI-DH, Access-Permissions,
# AES-GCM-GMAC), made with openssl: a lab CA, one identity per process or client, the signed
# governance and one signed permissions file per identity. A process uses an identity with
#   MAGLEV_DDS_IDENTITY=DIR/NAME   (DIR/NAME.pem, DIR/NAME.key, DIR/permissions_NAME.p7s,
#                                   DIR/ca.pem, DIR/governance.p7s)
#
#   deploy/security/make-lab-pki.sh DIR [--rig NAME]... [--loop-protection none|sign|encrypt]
#                                       [--days N] [NAME:ROLE]...
#   deploy/security/make-lab-pki.sh DIR --enrol NAME:ROLE [--rig NAME]...   (DIR's CA signs it)
#
# Roles and what their permissions allow (partition rig/<name> of each --rig only):
#   plant       publishes plant/*; subscribes controller/command, controller/status,
#               supervisor/directive, supervisor/state
#   supervisor  publishes supervisor/directive, supervisor/state, supervisor/event,
#               recorder/control; subscribes everything
#   recorder    publishes recorder/status; subscribes everything
#   controller  publishes controller/*, supervisor/request (the role table lets it e-stop only);
#               subscribes plant/*, supervisor/*, controller/*
#   operator    publishes supervisor/request; subscribes everything (the supervisor's role table
#               decides which requests it accepts)
#   viewer      subscribes everything, publishes nothing
# Default identities: plant supervisor recorder servo pd (controllers) operator viewer gateway
# (operator). --loop-protection: what plant/sample and controller/command carry (default sign:
# GMAC origin authentication of each message, readable payload; rtps-sign: every RTPS message
# of every topic signed once instead, the loop topics' own messages unprotected); every other
# topic is encrypted, discovery and liveliness too. Unauthenticated participants are not allowed.
set -euo pipefail

usage() { awk 'NR > 1 && /^set -euo/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit "${1:-2}"; }
[ $# -ge 1 ] || usage
case $1 in -h | --help) usage 0 ;; esac
DIR=$1
shift
RIGS=()
LOOP=sign
DAYS=365
ENROL=""
IDS=()
while [ $# -gt 0 ]; do
  case $1 in
    --rig) RIGS+=("$2"); shift 2 ;;
    --loop-protection) LOOP=$2; shift 2 ;;
    --days) DAYS=$2; shift 2 ;;
    --enrol) ENROL=$2; shift 2 ;;
    -h | --help) usage 0 ;;
    *:*) IDS+=("$1"); shift ;;
    *) echo "make-lab-pki: unknown argument '$1' (identities are NAME:ROLE)" >&2; exit 2 ;;
  esac
done
[ ${#RIGS[@]} -gt 0 ] || RIGS=(ball)
RTPS_KIND=NONE
case $LOOP in
  none) LOOP_KIND=NONE ;;
  sign) LOOP_KIND=SIGN ;;
  encrypt) LOOP_KIND=ENCRYPT ;;
  rtps-sign) LOOP_KIND=NONE RTPS_KIND=SIGN ;;
  *) echo "make-lab-pki: --loop-protection is none, sign, encrypt or rtps-sign, not '$LOOP'" >&2; exit 2 ;;
esac
command -v openssl >/dev/null || { echo "make-lab-pki: openssl is not installed" >&2; exit 1; }
mkdir -p "$DIR"
cd "$DIR"
umask 077

partitions() {
  local r
  echo "<partitions>"
  for r in "${RIGS[@]}"; do echo "  <partition>rig/$r</partition>"; done
  echo "</partitions>"
}
topics() {
  local t
  echo "<topics>"
  for t in "$@"; do echo "  <topic>$t</topic>"; done
  echo "</topics>"
}

make_ca() {
  [ -f ca.key ] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out ca.key
  openssl req -x509 -new -key ca.key -sha256 -days $((DAYS * 10)) \
    -subj "/O=maglev-lab/CN=maglev-hil lab CA" -out ca.pem 2>/dev/null
  echo "made the lab CA: $DIR/ca.pem (keep $DIR/ca.key off the lab network)"
}

topic_rule() {  # EXPRESSION METADATA_PROTECTION DATA_PROTECTION
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>$3</data_protection_kind>
        </topic_rule>
EOF
}

make_governance() {
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>$RTPS_KIND</rtps_protection_kind>
      <topic_access_rules>
EOF
    # The first matching rule applies: the two loop topics before everything else.
    topic_rule plant/sample "$LOOP_KIND" NONE
    topic_rule controller/command "$LOOP_KIND" NONE
    topic_rule '*' ENCRYPT ENCRYPT
    cat <<EOF
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  } >governance.xml
  openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.pem -inkey ca.key
}

# publish/subscribe topic lists of a role
role_rules() {
  case $1 in
    plant) PUB=("plant/*") SUB=("controller/command" "controller/status" "supervisor/directive" "supervisor/state") ;;
    supervisor) PUB=("supervisor/directive" "supervisor/state" "supervisor/event" "recorder/control") SUB=("*") ;;
    recorder) PUB=("recorder/status") SUB=("*") ;;
    controller) PUB=("controller/*" "supervisor/request") SUB=("plant/*" "supervisor/*" "controller/*") ;;
    operator) PUB=("supervisor/request") SUB=("*") ;;
    viewer) PUB=() SUB=("*") ;;
    *) echo "make-lab-pki: unknown role '$1' (plant, supervisor, recorder, controller, operator, viewer)" >&2; exit 2 ;;
  esac
}

make_identity() {
  local name=${1%%:*} role=${1#*:}
  role_rules "$role"
  case $name in *[!A-Za-z0-9_-]* | "") echo "make-lab-pki: bad identity name '$name'" >&2; exit 2 ;; esac
  openssl ecparam -name prime256v1 -genkey -noout -out "$name.key"
  openssl req -new -key "$name.key" -subj "/O=maglev-lab/OU=$role/CN=$name" -out "$name.csr" 2>/dev/null
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -days "$DAYS" \
    -sha256 -out "$name.pem" 2>/dev/null
  rm -f "$name.csr"
  local now until
  now=$(date -u +%Y-%m-%dT%H:%M:%S)
  until=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,OU=$role,O=maglev-lab</subject_name>
      <validity><not_before>$now</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
    if [ ${#PUB[@]} -gt 0 ]; then
      echo "        <publish>"
      topics "${PUB[@]}" | sed 's/^/          /'
      partitions | sed 's/^/          /'
      echo "        </publish>"
    fi
    echo "        <subscribe>"
    topics "${SUB[@]}" | sed 's/^/          /'
    partitions | sed 's/^/          /'
    echo "        </subscribe>"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"permissions_$name.xml"
  openssl smime -sign -in "permissions_$name.xml" -text -out "permissions_$name.p7s" \
    -signer ca.pem -inkey ca.key
  echo "identity $name ($role, rigs: ${RIGS[*]}): MAGLEV_DDS_IDENTITY=$DIR/$name"
}

if [ -n "$ENROL" ]; then
  [ -f ca.key ] && [ -f governance.p7s ] || {
    echo "make-lab-pki: $DIR has no lab CA and governance yet: make them first" >&2
    exit 1
  }
  make_identity "$ENROL"
  exit 0
fi
[ ${#IDS[@]} -gt 0 ] || IDS=(plant:plant supervisor:supervisor recorder:recorder servo:controller
  pd:controller operator:operator viewer:viewer gateway:operator)
make_ca
make_governance
for id in "${IDS[@]}"; do make_identity "$id"; done
