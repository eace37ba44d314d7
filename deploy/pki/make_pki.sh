#!/usr/bin/env bash
# Makes a mission PKI for DDS Security (DESIGN.md, Security): a mission CA, an identity per
# process, a signed governance file and signed permissions per role.
#
#   deploy/pki/make_pki.sh OUT_DIR [AGENTS] [--protect data|full] [--ca-name NAME] [--domain D] [--new-ca]
#                          [--revoke NAME]...
#
# OUT_DIR/ca.pem, ca.key          the mission CA (identity CA and permissions CA: ECDSA P-256)
# OUT_DIR/governance.p7s          domain D (--domain; default 0..230, the widest range Cyclone DDS
#                                 accepts, so another vendor can use the same PKI): only
#                                 authenticated participants may join;
#                                 discovery, liveliness and data encrypted with AES-GCM-GMAC
#                                 (--protect full: every RTPS message as well, ~2x slower)
# OUT_DIR/identities/NAME.pem/.key  coordinator, simulator, launcher, viewer, agent_1 .. agent_AGENTS
# OUT_DIR/permissions/NAME.p7s    what each may publish and read (default DENY):
#   coordinator  publishes mission, importance_map, metrics, waypoint, and every drone's
#                importance_patch and coverage_terms; reads observation, clock, image, every
#                drone's agent_state and pose
#   simulator    publishes clock, observation, image and every drone's pose; reads mission, waypoint,
#                every drone's agent_state and velocity_cmd
#   agent_N      publishes agent_state and velocity_cmd in partition drone_N only; reads
#                mission, waypoint, clock, its own drone's pose, importance_patch and
#                coverage_terms and agent_state (partition drone_N: no other drone's)
#   launcher     reads metrics and clock
#   viewer       reads mission, metrics, importance_map, observation and drone 1's pose (vantage-view)
# OUT_DIR/bundles/NAME/           what process NAME needs and nothing else: ca.pem,
#                                 governance.p7s, its own certificate and key, its permissions
#                                 (vantage-launch --secure OUT_DIR hands each process its bundle;
#                                 on other machines copy only bundles/NAME there)
# OUT_DIR/crl.pem                 the CA's certificate revocation list (in every bundle too):
#                                 every process checks each peer's certificate, and its own,
#                                 against it (Fast DDS's PKI-DH identity_crl)
# Permissions are valid exactly as long as their identity's certificate (10 years).
# Keep ca.key off the drones: only this script needs it. Run it again to add agents (it
# keeps an existing CA unless --new-ca is given). Revocation: --revoke NAME (repeatable) puts
# NAME's certificate on the CRL and issues NAME a new identity; hand out the new bundles (every
# one: each carries the CRL). A copy of the old bundle then authenticates with no process that
# has the new CRL. --new-ca re-issues everything under a new CA (and starts a new CRL).
set -euo pipefail
usage() { echo "usage: $0 OUT_DIR [AGENTS] [--protect data|full] [--ca-name NAME] [--domain D] [--new-ca] [--revoke NAME]..." >&2; exit 2; }
[ $# -ge 1 ] || usage
out=$1; shift
agents=3
if [ $# -ge 1 ] && [[ $1 != --* ]]; then agents=$1; shift; fi
protect=data
ca_name="vantage mission CA"
new_ca=0
dmin=0
dmax=230
revoke=()
while [ $# -gt 0 ]; do
  case $1 in
    --domain) [[ ${2:-} =~ ^[0-9]+$ ]] && [ "$2" -le 232 ] || { echo "$0: --domain: ${2:-}: must be 0..232" >&2; exit 2; }
              dmin=$2; dmax=$2; shift 2 ;;
    --protect) protect=${2:-}; shift 2 || usage ;;
    --ca-name) ca_name=${2:-}; shift 2 || usage ;;
    --new-ca) new_ca=1; shift ;;
    --revoke) [[ ${2:-} =~ ^[A-Za-z0-9_]+$ ]] || { echo "$0: --revoke: ${2:-}: an identity name (agent_2, simulator, ...)" >&2; exit 2; }
              revoke+=("$2"); shift 2 ;;
    *) usage ;;
  esac
done
[[ $agents =~ ^[0-9]+$ ]] && [ "$agents" -ge 1 ] && [ "$agents" -le 1000 ] || { echo "$0: AGENTS: $agents: must be 1..1000" >&2; exit 2; }
case $protect in data|full) ;; *) echo "$0: --protect: $protect: must be data or full" >&2; exit 2 ;; esac
command -v openssl >/dev/null || { echo "$0: openssl is needed (apt-get install openssl)" >&2; exit 1; }

mkdir -p "$out/identities" "$out/permissions"
umask 077
if [ "$new_ca" = 1 ] || [ ! -f "$out/ca.key" ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca.key"
  openssl req -new -x509 -sha256 -key "$out/ca.key" -out "$out/ca.pem" -days 3650 \
    -subj "/C=ZZ/O=vantage/CN=$ca_name" 2>/dev/null
fi

# The CRL's database (openssl ca): a new CA starts a new one.
if [ "$new_ca" = 1 ]; then rm -rf "$out/crl"; fi
mkdir -p "$out/crl"
[ -f "$out/crl/index.txt" ] || : > "$out/crl/index.txt"
[ -f "$out/crl/crlnumber" ] || echo 01 > "$out/crl/crlnumber"
cat > "$out/crl/openssl.cnf" <<CNF
[ ca ]
default_ca = mission
[ mission ]
database = $out/crl/index.txt
crlnumber = $out/crl/crlnumber
default_md = sha256
default_crl_days = 3650
CNF
for name in "${revoke[@]}"; do
  [ -f "$out/identities/$name.pem" ] || { echo "$0: --revoke: $name: no such identity in $out/identities" >&2; exit 2; }
  openssl ca -config "$out/crl/openssl.cnf" -revoke "$out/identities/$name.pem" -keyfile "$out/ca.key" \
    -cert "$out/ca.pem" 2>/dev/null
  serial=$(openssl x509 -in "$out/identities/$name.pem" -noout -serial | cut -d= -f2)
  rm -f "$out/identities/$name.pem" "$out/identities/$name.key"  # issued anew below
  echo "revoked $name (certificate serial $serial); it gets a new identity"
done

sign() {  # sign FILE.xml → FILE.p7s with the mission CA
  openssl smime -sign -in "$1" -text -out "${1%.xml}.p7s" -signer "$out/ca.pem" -inkey "$out/ca.key"
}

if [ "$protect" = full ]; then rtps=ENCRYPT; meta=ENCRYPT; else rtps=NONE; meta=NONE; fi
cat > "$out/governance.xml" <<GOV
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>$rtps</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$meta</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
GOV
sign "$out/governance.xml"

topics() { for t in "$@"; do printf '<topic>vantage/%s</topic>' "$t"; done; }
# Every partition is prefixed with the mission id (MISSION for the mission's own topics,
# MISSION.drone_N for drone N's), and the id changes with every run: rules name the part after
# the id. "-" is any partition of any mission (the topic alone decides).
# Each rule is an <allow_rule> of its own: Fast DDS 2.9 takes the first allow_rule naming the
# topic and then lets a partition through if any <publish>/<subscribe> of that allow_rule lists
# it (Permissions.cpp, check_rule), so one allow_rule holding "mission in *" and "pose in
# *.drone_2" let agent 2 read drone 1's poses.
rule() {  # rule publish|subscribe PARTITION|- TOPIC...
  local kind=$1 part=$2; shift 2
  printf '      <allow_rule>\n        <domains><id_range><min>%s</min><max>%s</max></id_range></domains>\n' "$dmin" "$dmax"
  printf '        <%s><topics>%s</topics>' "$kind" "$(topics "$@")"
  if [ "$part" = - ]; then
    printf '<partitions><partition>*</partition></partitions>'
  else
    printf '<partitions><partition>*.%s</partition></partitions>' "$part"
  fi
  printf '</%s>\n      </allow_rule>\n' "$kind"
}
identity() {  # identity NAME RULES...
  local name=$1 rules=$2
  if [ ! -f "$out/identities/$name.pem" ] || [ "$new_ca" = 1 ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$out/identities/$name.key"
    openssl req -new -sha256 -key "$out/identities/$name.key" -out "$out/identities/$name.csr" \
      -subj "/C=ZZ/O=vantage/CN=$name" 2>/dev/null
    openssl x509 -req -sha256 -in "$out/identities/$name.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key" \
      -CAcreateserial -out "$out/identities/$name.pem" -days 3650 2>/dev/null
    rm -f "$out/identities/$name.csr"
  fi
  local from until
  from=$(date -u -d "$(openssl x509 -in "$out/identities/$name.pem" -noout -startdate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  until=$(date -u -d "$(openssl x509 -in "$out/identities/$name.pem" -noout -enddate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  # subject_name in RFC 2253 order, the reverse of -subj (FASTDDS-NOTES).
  cat > "$out/permissions/$name.xml" <<PERM
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=vantage,C=ZZ</subject_name>
      <validity><not_before>$from</not_before><not_after>$until</not_after></validity>
$rules      <default>DENY</default>
    </grant>
  </permissions>
</dds>
PERM
  sign "$out/permissions/$name.xml"
}

identity coordinator "$(rule publish - mission importance_map metrics waypoint
rule publish 'drone_*' importance_patch coverage_terms
rule subscribe - observation clock image
rule subscribe 'drone_*' agent_state pose)
"
identity simulator "$(rule publish - clock observation image
rule publish 'drone_*' pose
rule subscribe - mission waypoint
rule subscribe 'drone_*' agent_state velocity_cmd)
"
identity launcher "$(rule subscribe - metrics clock)
"
identity viewer "$(rule subscribe - mission metrics importance_map observation
rule subscribe drone_1 pose)
"
for i in $(seq 1 "$agents"); do
  identity "agent_$i" "$(rule publish "drone_$i" agent_state velocity_cmd
rule subscribe - mission waypoint clock
rule subscribe "drone_$i" pose importance_patch coverage_terms agent_state)
"
done
openssl ca -config "$out/crl/openssl.cnf" -gencrl -keyfile "$out/ca.key" -cert "$out/ca.pem" -out "$out/crl.pem" 2>/dev/null
chmod 644 "$out"/ca.pem "$out"/crl.pem "$out"/governance.* "$out"/permissions/* "$out"/identities/*.pem
# One bundle per identity: what that process needs, and no other key.
rm -rf "$out/bundles"
for pem in "$out"/identities/*.pem; do
  name=$(basename "$pem" .pem)
  b="$out/bundles/$name"
  mkdir -p "$b/identities" "$b/permissions"
  cp "$out/ca.pem" "$out/crl.pem" "$out/governance.p7s" "$b/"
  cp "$out/identities/$name.pem" "$out/identities/$name.key" "$b/identities/"
  cp "$out/permissions/$name.p7s" "$b/permissions/"
done
echo "mission PKI in $out: CA '$ca_name', identities coordinator, simulator, launcher, viewer, agent_1..agent_$agents ($protect protection, domains $dmin..$dmax); one bundle each in $out/bundles"
