#!/usr/bin/env bash
# Writes to stdout a Fast DDS 2.9 XML file with one participant profile,
# tendril_participant_unicast: SIMPLE discovery without multicast. The
# participant announces itself only on SELF (one UDPv4 unicast metatraffic
# locator; the port is left to Fast DDS's well-known formula) and looks for
# the others at the initial peers PEER... (participant ids 0 to 31 each).
# Load it next to tendril_profiles.xml with TENDRIL_PARTICIPANT_PROFILES and
# select it with --profile tendril_participant_unicast (or
# TENDRIL_PARTICIPANT=tendril_participant_unicast).
#
# usage: make_unicast_profile.sh [--no-shm] [--no-whitelist] SELF PEER...
#   --no-shm        UDPv4 only (computers that share no memory, or network
#                   namespaces on one machine that must talk over their
#                   veths); the UDP socket stays on SELF's interface
#   --no-whitelist  with --no-shm, do not restrict the socket to SELF's
#                   interface: for a participant that ROS_DISCOVERY_SERVER
#                   turns into a discovery-server client (with an interface
#                   whitelist, Fast DDS 2.9.1 clients never match)
set -euo pipefail
shm=1 whitelist=1
while [ $# -gt 0 ]; do
  case $1 in
    --no-shm) shm=0; shift ;;
    --no-whitelist) whitelist=0; shift ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "usage: $0 [--no-shm] SELF PEER..." >&2
  exit 2
fi
ipv4() { [[ $1 =~ ^([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})$ ]] &&
  for o in "${BASH_REMATCH[@]:1}"; do [ "$o" -le 255 ] || return 1; done; }
for a in "$@"; do
  ipv4 "$a" || { echo "$0: '$a' is not an IPv4 address" >&2; exit 2; }
done
self=$1
shift
cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- Made by deploy/profiles/make_unicast_profile.sh for the computer at
     $self: SIMPLE discovery over unicast only. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tendril_unicast_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
XML
# Without shared memory the socket stays on SELF's interface.
if [ "$shm" -eq 0 ] && [ "$whitelist" -eq 1 ]; then
  echo "        <interfaceWhiteList><address>$self</address></interfaceWhiteList>"
fi
cat <<XML
      </transport_descriptor>
XML
if [ "$shm" -eq 1 ]; then
  cat <<XML
      <transport_descriptor>
        <transport_id>tendril_unicast_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
XML
fi
cat <<XML
    </transport_descriptors>
    <participant profile_name="tendril_participant_unicast">
      <domainId>0</domainId>
      <rtps>
        <name>tendril_unicast</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
XML
[ "$shm" -eq 0 ] || echo "          <transport_id>tendril_unicast_shm</transport_id>"
cat <<XML
          <transport_id>tendril_unicast_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- Services start within a few seconds of each other: keep
                 announcing every 250 ms for 5 s, so that a peer that was
                 not up for Fast DDS's default 5 x 100 ms need not wait for
                 the next periodic announcement (3 s). -->
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>250000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <!-- A unicast metatraffic locator and no multicast one: Fast DDS
               then opens no multicast discovery socket. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>$self</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
XML
for peer in "$self" "$@"; do
  echo "            <locator><udpv4><address>$peer</address></udpv4></locator>"
done
cat <<XML
          </initialPeersList>
        </builtin>
XML
# Without shared memory, user data too goes only to SELF (with it, Fast DDS
# announces its shared-memory locator beside every interface's address).
if [ "$shm" -eq 0 ]; then
  cat <<XML
        <defaultUnicastLocatorList>
          <locator><udpv4><address>$self</address></udpv4></locator>
        </defaultUnicastLocatorList>
XML
fi
cat <<XML
      </rtps>
    </participant>
  </profiles>
</dds>
XML
