#!/usr/bin/env bash
# Makes a DDS Security keystore (the layout SROS2 uses) for a secured deployment on Fast DDS:
# one certificate authority (ECDSA P-256) for identities and permissions, and per process
# identity an enclave KEYSTORE/enclaves/NAME/ with identity_ca.cert.pem, cert.pem (CN=NAME),
# key.pem, permissions_ca.cert.pem, governance.p7s and permissions.p7s (signed S/MIME, openssl).
# Governance: no unauthenticated participants, join/read/write access control on every topic,
# discovery, liveliness and data encrypted. Permissions: each identity may subscribe to every
# topic and publish only its own (the table below: only the inference service writes chunks,
# only the operator the operator commands, the safety monitor alone the FC command).
#
# usage: deploy/security/make_keystore.sh KEYSTORE [NAME=TOPIC,TOPIC...]...
#   extra NAME=... arguments add (or replace) identities; TOPIC is a DDS topic pattern
#   (fnmatch), e.g. "rt/*/policy/action_chunk"; NAME= (empty) may publish nothing.
# Use: transport.security.keystore=KEYSTORE (or ROS_SECURITY_KEYSTORE); each process's enclave
# is its node name (transport.security.enclave overrides). Cyclone DDS (Debian) cannot join.
# exit codes: 0 made, 2 usage, 3 openssl failed
set -euo pipefail
if [[ $# -lt 1 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
  [[ $# -lt 1 ]] && exit 2 || exit 0
fi
command -v openssl > /dev/null || { echo "make_keystore: openssl is not installed" >&2; exit 3; }
KEYSTORE="$1"
shift
# Who may publish what (the node names of deploy/launch/*.yaml's processes).
declare -A PUBLISH=(
  [aeroact_sim]="rt/*/mocap/pose,rt/*/imu/data,rt/*/camera/*,rt/*/sim/*,rt/clock"
  [aeroact_estimator]="rt/*/estimator/*"
  [aeroact_safety]="rt/*/fc/command,rt/*/flight_mode,rt/*/safety/status,rt/*/operator/ack,rt/*/instruction"
  [aeroact_tracker]="rt/*/tracker/*,rt/*/latency/report"
  [aeroact_inference]="rt/*/policy/action_chunk,rt/*/offboard/heartbeat"
  [aeroact_operator]="rt/*/operator/command"
  [aeroact_faults]="rt/*/operator/command"
  [aeroact_clocksync_server]="rt/*/clock/pong"
  [aeroact_clocksync_client]="rt/*/clock/ping,rt/*/clock/offset"
  [aeroact_record]=""
  [aeroact_latency]=""
)
for extra in "$@"; do
  [[ "$extra" == *=* ]] || { echo "make_keystore: '$extra' is not NAME=TOPIC,..." >&2; exit 2; }
  PUBLISH["${extra%%=*}"]="${extra#*=}"
done

mkdir -p "$KEYSTORE/private" "$KEYSTORE/public" "$KEYSTORE/enclaves"
cd "$KEYSTORE"
run() { "$@" > /dev/null 2>> openssl.log || { echo "make_keystore: failed: $* (see $KEYSTORE/openssl.log)" >&2; exit 3; }; }
if [[ ! -f private/ca.key.pem ]]; then
  run openssl ecparam -name prime256v1 -genkey -noout -out private/ca.key.pem
  run openssl req -x509 -new -key private/ca.key.pem -out public/ca.cert.pem -days 3650 -sha256 \
    -subj "/CN=aeroact_keystore_ca"
fi
NOT_BEFORE="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
NOT_AFTER="$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)"
DOMAINS="<domains><id_range><min>0</min><max>232</max></id_range></domains>"

cat > public/governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $DOMAINS
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
run openssl smime -sign -in public/governance.xml -text -out public/governance.p7s \
  -signer public/ca.cert.pem -inkey private/ca.key.pem

for name in "${!PUBLISH[@]}"; do
  dir="enclaves/$name"
  mkdir -p "$dir"
  run openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem"
  run openssl req -new -key "$dir/key.pem" -out "$dir/cert.csr" -subj "/CN=$name"
  run openssl x509 -req -in "$dir/cert.csr" -CA public/ca.cert.pem -CAkey private/ca.key.pem -CAcreateserial \
    -out "$dir/cert.pem" -days 3650 -sha256
  rm -f "$dir/cert.csr"
  publish=""
  IFS=',' read -ra topics <<< "${PUBLISH[$name]}"
  for t in "${topics[@]}"; do [[ -n "$t" ]] && publish+="<topic>$t</topic>"; done
  [[ -n "$publish" ]] && publish="<publish><topics>$publish</topics></publish>"
  cat > "$dir/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        $DOMAINS
        $publish
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  run openssl smime -sign -in "$dir/permissions.xml" -text -out "$dir/permissions.p7s" \
    -signer public/ca.cert.pem -inkey private/ca.key.pem
  cp public/ca.cert.pem "$dir/identity_ca.cert.pem"
  cp public/ca.cert.pem "$dir/permissions_ca.cert.pem"
  cp public/governance.p7s "$dir/governance.p7s"
done
echo "keystore $KEYSTORE: ${#PUBLISH[@]} identities ($(echo "${!PUBLISH[@]}" | tr ' ' '\n' | sort | tr '\n' ' '))"
