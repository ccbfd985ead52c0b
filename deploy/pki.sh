#!/usr/bin/env bash
# Makes Tendril's DDS Security files with openssl (Fast DDS 2.9's builtin
# PKI-DH authentication, Access-Permissions access control and AES-GCM-GMAC
# cryptography):
#
#   OUT_DIR/identity_ca.pem       the identity CA (ECDSA P-256, SHA-256)
#   OUT_DIR/permissions_ca.pem    a separate permissions CA (same kind)
#   OUT_DIR/governance.p7s        the domain's rules, signed by the
#                                 permissions CA: discovery and liveliness
#                                 protected; arm commands and knots
#                                 encrypted; access control on every topic
#   OUT_DIR/SERVICE/cert.pem      the service's identity, issued by the
#                                 identity CA (CN=tendril-SERVICE)
#   OUT_DIR/SERVICE/key.pem       its private key (mode 600)
#   OUT_DIR/SERVICE/permissions.p7s  what it may publish and subscribe to,
#                                 least privilege, signed by the permissions CA
#   OUT_DIR/ca/                   the CAs' keys and the unsigned XML: keep
#                                 them off the robot
#
# for SERVICE in sim perception planner executor cli recorder player, and for every
# EXTRA name given after OUT_DIR: an identity whose permissions allow it to
# join the domain and publish its own Fast DDS statistics, nothing else (tests use it as a valid identity without
# permission). Every .p7s file is `openssl smime -sign -text`, as Fast DDS
# reads it. An existing OUT_DIR/identity_ca.pem is refused (no overwrite).
#
# usage: deploy/pki.sh OUT_DIR [EXTRA...]
# Environment: TENDRIL_PKI_DAYS (validity, default 3650).
set -euo pipefail

if [ $# -lt 1 ] || [ "${1:0:1}" = "-" ]; then
  echo "usage: $0 OUT_DIR [EXTRA_IDENTITY...]" >&2
  exit 2
fi
out=$1
shift
extras=("$@")
days=${TENDRIL_PKI_DAYS:-3650}
command -v openssl >/dev/null || { echo "$0: openssl is not installed" >&2; exit 1; }
[ ! -e "$out/identity_ca.pem" ] ||
  { echo "$0: $out/identity_ca.pem exists; give an empty or new OUT_DIR" >&2; exit 1; }
for name in "${extras[@]}"; do
  [[ $name =~ ^[a-z][a-z0-9_-]*$ ]] ||
    { echo "$0: identity name '$name' must be lower-case letters, digits, - or _" >&2; exit 2; }
done
mkdir -p "$out/ca"
chmod 700 "$out/ca"
out=$(cd "$out" && pwd)
ca=$out/ca

# The topics (services/common/include/tendril/services/topics.h).
t_state=rt/tendril/arm/state
t_command=rt/tendril/arm/command
t_color=rt/tendril/tip_camera/color
t_depth=rt/tendril/tip_camera/depth
t_info=rt/tendril/tip_camera/camera_info
t_mesh=rt/tendril/perception/mesh
t_blocks=rt/tendril/perception/mesh_blocks
t_octomap=rt/tendril/perception/octomap
t_request=rt/tendril/planner/request
t_knots=rt/tendril/planner/knots
t_pstatus=rt/tendril/planner/status
t_control=rt/tendril/executor/control
t_estatus=rt/tendril/executor/status
t_contacts=rt/tendril/sim/contacts
all_topics="$t_state $t_command $t_color $t_depth $t_info $t_mesh $t_blocks $t_octomap $t_request $t_knots $t_pstatus $t_control $t_estatus $t_contacts"

# Who publishes and who subscribes to what (the services' main programs).
declare -A publish subscribe
publish[sim]="$t_state $t_color $t_depth $t_info $t_contacts"
subscribe[sim]="$t_command"
publish[perception]="$t_mesh $t_blocks $t_octomap"
subscribe[perception]="$t_state $t_color $t_depth $t_info"
publish[planner]="$t_knots $t_pstatus"
subscribe[planner]="$t_request $t_mesh $t_blocks $t_octomap $t_estatus"
publish[executor]="$t_command $t_estatus"
subscribe[executor]="$t_knots $t_state $t_control"
publish[cli]="$t_request $t_control"
subscribe[cli]="$all_topics"
publish[recorder]=""
subscribe[recorder]="$all_topics"
# The player (tendril-cli play --identity player) replays what sensors and
# perception publish, never what moves the arm or asks for a grasp.
publish[player]="$t_state $t_color $t_depth $t_info $t_contacts $t_mesh $t_blocks $t_octomap"
subscribe[player]=""
services=(sim perception planner executor cli recorder player)

# make_ca NAME CN: a self-signed CA.
make_ca() {
  openssl ecparam -name prime256v1 -genkey -noout -out "$ca/$1.key" 2>/dev/null
  chmod 600 "$ca/$1.key"
  openssl req -new -x509 -sha256 -days "$days" -key "$ca/$1.key" \
    -subj "/O=Tendril/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$out/$1.pem"
}
# sign_smime IN OUT: signs IN with the permissions CA.
sign_smime() {
  openssl smime -sign -text -in "$1" -out "$2" \
    -signer "$out/permissions_ca.pem" -inkey "$ca/permissions_ca.key"
}
# topic_list INDENT TOPICS...: <topic> elements.
topic_list() {
  local indent=$1 t
  shift
  for t in "$@"; do printf '%s<topic>%s</topic>\n' "$indent" "$t"; done
}

make_ca identity_ca "Tendril Identity CA"
make_ca permissions_ca "Tendril Permissions CA"

topic_rule() {  # topic_rule EXPRESSION PROTECTION
  cat <<XML
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>$2</data_protection_kind>
        </topic_rule>
XML
}
{
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
XML
  # The first rule that matches a topic applies.
  topic_rule "$t_command" ENCRYPT
  topic_rule "$t_knots" ENCRYPT
  topic_rule "*" NONE
  cat <<XML
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
} >"$ca/governance.xml"
sign_smime "$ca/governance.xml" "$out/governance.p7s"

not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
# make_identity NAME: key, certificate and permissions of one participant.
make_identity() {
  local name=$1 dir=$out/$1
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -sha256 -key "$dir/key.pem" -subj "/O=Tendril/CN=tendril-$name" \
    -out "$ca/$name.csr"
  openssl x509 -req -sha256 -days "$days" -in "$ca/$name.csr" \
    -CA "$out/identity_ca.pem" -CAkey "$ca/identity_ca.key" \
    -CAserial "$ca/identity_ca.srl" -CAcreateserial \
    -extfile <(printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n') \
    -out "$dir/cert.pem" 2>/dev/null
  local pub=${publish[$name]:-} sub=${subscribe[$name]:-}
  {
    cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="tendril-$name">
      <subject_name>CN=tendril-$name,O=Tendril</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
XML
    if [ -n "$pub" ]; then
      printf '      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n'
      printf '        <publish>\n          <topics>\n'
      # shellcheck disable=SC2086
      topic_list "            " $pub
      printf '          </topics>\n        </publish>\n      </allow_rule>\n'
    fi
    if [ -n "$sub" ]; then
      printf '      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n'
      printf '        <subscribe>\n          <topics>\n'
      # shellcheck disable=SC2086
      topic_list "            " $sub
      printf '          </topics>\n        </subscribe>\n      </allow_rule>\n'
    fi
    # Every participant publishes its own Fast DDS statistics (the profiles
    # turn them on for Fast DDS Monitor; without this rule Fast DDS 2.9.1
    # refuses the statistics writers and crashes). An identity without a
    # service's permissions gets only this.
    printf '      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n'
    printf '        <publish>\n          <topics>\n            <topic>_fastdds_statistics_*</topic>\n'
    printf '          </topics>\n        </publish>\n      </allow_rule>\n'
    cat <<XML
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  } >"$ca/$name.permissions.xml"
  sign_smime "$ca/$name.permissions.xml" "$dir/permissions.p7s"
}
for name in "${services[@]}" "${extras[@]}"; do
  if [ -n "${publish[$name]+x}" ] && [[ " ${extras[*]} " == *" $name "* ]]; then
    echo "$0: '$name' is a service identity already" >&2
    exit 2
  fi
  make_identity "$name"
done
rm -f "$ca"/*.csr
echo "pki: identities for ${services[*]} ${extras[*]} in $out"
