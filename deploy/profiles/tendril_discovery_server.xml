<?xml version="1.0" encoding="UTF-8"?>
<!--
  Discovery without multicast through two Fast DDS discovery servers: a main
  one (server id 0, UDP port 11811) and a backup (server id 1, port 11812),
  started with `fastdds discovery` (deploy/systemd/tendril-discovery@.service
  or `fastdds discovery -x FILE@tendril_ds_main`). Every client knows both,
  so either server alone keeps discovery going.

  Clients: load this file next to tendril_profiles.xml
  (TENDRIL_PARTICIPANT_PROFILES) and select tendril_participant_ds_client, or
  keep the default (SIMPLE) profile and set, as Fast DDS 2.9 reads it,
      ROS_DISCOVERY_SERVER="MAIN_IP:11811;BACKUP_IP:11812"
  (the position in the list is the server id): a SIMPLE participant then
  becomes a client of the servers listed.

  The addresses here (127.0.0.1) are for one computer; a deployment replaces
  them with the servers' addresses. Fast DDS 2.9.1 cannot combine the
  discovery server with DDS Security: secure deployments use
  tendril_participant_unicast (make_unicast_profile.sh).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tendril_ds_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tendril_ds_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Server id 0: the GUID prefix ROS_DISCOVERY_SERVER's first entry
         stands for (44.53.<id>.5f.45.50.52.4f.53.49.4d.41). -->
    <participant profile_name="tendril_ds_main">
      <rtps>
        <name>tendril_ds_main</name>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_ds_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4><address>127.0.0.1</address><port>11811</port></udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!-- Server id 1, the backup. -->
    <participant profile_name="tendril_ds_backup">
      <rtps>
        <name>tendril_ds_backup</name>
        <prefix>44.53.01.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_ds_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4><address>127.0.0.1</address><port>11812</port></udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!-- A service: a client of both servers; user data over shared memory
         on one computer and UDPv4 between computers. -->
    <participant profile_name="tendril_participant_ds_client">
      <rtps>
        <name>tendril_ds_client</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_ds_shm</transport_id>
          <transport_id>tendril_ds_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4><address>127.0.0.1</address><port>11811</port></udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4><address>127.0.0.1</address><port>11812</port></udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
