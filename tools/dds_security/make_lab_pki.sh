#!/usr/bin/env bash
# Makes a lab's DDS Security files for affordflow's `secure` profile, with openssl:
#   DIR/identity_ca_cert.pem      the identity CA: it signs every participant's certificate
#   DIR/permissions_ca_cert.pem   the permissions CA: it signs the two documents below
#   DIR/governance.p7s            every domain: authentication required, discovery, liveliness,
#                                 messages and data encrypted (AES-GCM), unauthenticated
#                                 participants ignored
#   DIR/permissions.p7s           what each identity may publish and subscribe to
#   DIR/NAME_cert.pem, NAME_key.pem   one identity per NAME
#   DIR/ca/                       the CAs' keys: keep them off the robots (they make identities)
# Identities (the rule set): `experiment` publishes and subscribes to every affordflow topic
# (rt/affordflow/*), simulator requests included; `simulator` subscribes to requests and
# publishes results and its heartbeat only; `observer` subscribes to every affordflow topic and
# publishes nothing, so it cannot get a request executed. More names with --experiment NAME,
# --simulator NAME, --observer NAME (repeatable) get the same rules as the built-in ones.
# Usage: make_lab_pki.sh DIR [--days N] [--org ORG] [--experiment NAME]... [--simulator NAME]...
#        [--observer NAME]...
# Then: AFFORDFLOW_DDS_SECURITY_DIR=DIR AFFORDFLOW_DDS_IDENTITY=NAME affordflow ... --dds-profile secure
set -euo pipefail
die() { echo "make_lab_pki.sh: $*" >&2; exit 2; }
[ $# -ge 1 ] || die "usage: make_lab_pki.sh DIR [--days N] [--org ORG] [--experiment|--simulator|--observer NAME]..."
dir=$1; shift
days=365
org=affordflow-lab
experiments=(experiment); simulators=(simulator); observers=(observer)
while [ $# -gt 0 ]; do
  case "$1" in
    --days) days=$2; shift 2 ;;
    --org) org=$2; shift 2 ;;
    --experiment) experiments+=("$2"); shift 2 ;;
    --simulator) simulators+=("$2"); shift 2 ;;
    --observer) observers+=("$2"); shift 2 ;;
    *) die "unknown option '$1'" ;;
  esac
done
command -v openssl >/dev/null || die "needs openssl"
for n in "${experiments[@]}" "${simulators[@]}" "${observers[@]}" "$org"; do
  # Names go into certificate subjects compared character by character: keep them plain.
  [[ "$n" =~ ^[A-Za-z0-9_.-]+$ ]] || die "'$n': names are letters, digits, '_', '.' and '-'"
done
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || die "--days must be a positive number"
mkdir -p "$dir/ca"
chmod 700 "$dir/ca"
cd "$dir"

cat > ca/openssl.cnf <<CNF
[ req ]
prompt = no
distinguished_name = unused
string_mask = utf8only
[ unused ]
CN = unused
[ ca ]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid:always
[ participant ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid, issuer
CNF
# ECDSA P-256 with SHA-256: what Fast DDS 2.9's PKI-DH accepts.
key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 \
          -pkeyopt ec_param_enc:named_curve -out "$1" 2>/dev/null; chmod 600 "$1"; }
for ca in identity permissions; do
  key "ca/${ca}_ca_key.pem"
  openssl req -x509 -new -sha256 -days "$((days + 1))" -config ca/openssl.cnf -extensions ca \
    -key "ca/${ca}_ca_key.pem" -subj "/O=$org/CN=$org $ca CA" -out "${ca}_ca_cert.pem"
done
subject() {  # the subject as Fast DDS compares it (RFC 2253 order)
  openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'
}
identity() {
  key "$1_key.pem"
  openssl req -new -sha256 -config ca/openssl.cnf -key "$1_key.pem" -subj "/O=$org/CN=$1" \
    -out "ca/$1.csr"
  openssl x509 -req -sha256 -days "$days" -in "ca/$1.csr" -CA identity_ca_cert.pem \
    -CAkey ca/identity_ca_key.pem -CAcreateserial -CAserial ca/identity_ca.srl \
    -extfile ca/openssl.cnf -extensions participant -out "$1_cert.pem" 2>/dev/null
}
# Grants are valid from yesterday (clocks differ) until the certificates end; Fast DDS reads the
# times as local time.
not_before=$(date -d "-1 day" +%Y-%m-%dT%H:%M:%S)
not_after=$(date -d "+$days days" +%Y-%m-%dT%H:%M:%S)
topics() { for t in "$@"; do echo "            <topic>$t</topic>"; done; }
grant() {  # grant NAME PUBLISH_TOPICS SUBSCRIBE_TOPICS (space-separated; "-" = none)
  local name=$1 pub=$2 sub=$3
  echo "    <grant name=\"$name\">"
  echo "      <subject_name>$(subject "$name"_cert.pem)</subject_name>"
  echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
  echo "      <allow_rule>"
  echo "        <domains><id_range><min>0</min><max>232</max></id_range></domains>"
  # shellcheck disable=SC2086
  [ "$pub" = - ] || { echo "        <publish><topics>"; topics $pub; echo "        </topics></publish>"; }
  # shellcheck disable=SC2086
  [ "$sub" = - ] || { echo "        <subscribe><topics>"; topics $sub; echo "        </topics></subscribe>"; }
  echo "      </allow_rule>"
  echo "      <default>DENY</default>"
  echo "    </grant>"
}
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<dds>'
  echo '  <permissions>'
  for n in "${experiments[@]}"; do identity "$n"; grant "$n" "rt/affordflow/*" "rt/affordflow/*"; done
  for n in "${simulators[@]}"; do
    identity "$n"
    grant "$n" "rt/affordflow/sim/result rt/affordflow/sim/servers" "rt/affordflow/sim/request"
  done
  for n in "${observers[@]}"; do identity "$n"; grant "$n" - "rt/affordflow/*"; done
  echo '  </permissions>'
  echo '</dds>'
} > permissions.xml
# The parser wants every element, in this order.
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds>
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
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
for doc in governance permissions; do
  # -text: Fast DDS verifies the documents as text/plain S/MIME.
  openssl smime -sign -text -in "$doc.xml" -out "$doc.p7s" -signer permissions_ca_cert.pem \
    -inkey ca/permissions_ca_key.pem
  openssl smime -verify -text -CAfile permissions_ca_cert.pem -in "$doc.p7s" -out /dev/null 2>/dev/null ||
    die "$doc.p7s does not verify"
done
echo "made $dir: identities ${experiments[*]} (experiment), ${simulators[*]} (simulator), ${observers[*]} (observer)"
