<?xml version="1.0" encoding="UTF-8"?>
<!-- Made by deploy/profiles/make_unicast_profile.sh for the computer at
     127.0.0.1: SIMPLE discovery over unicast only. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tendril_unicast_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tendril_unicast_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="tendril_participant_unicast">
      <domainId>0</domainId>
      <rtps>
        <name>tendril_unicast</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_unicast_shm</transport_id>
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
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
