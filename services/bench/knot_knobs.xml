<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 knobs tried on the knot path by knot_knobs_bench.sh: each
  profile is tendril_profiles.xml's own (tendril_participant_local,
  knot_writer) with one thing changed. Loaded next to tendril_profiles.xml
  (TENDRIL_PARTICIPANT_PROFILES). Its transports are copies of that file's
  under names of their own (Fast DDS 2.9 does not find a transport of
  another file from a participant profile).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>bench_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>bench_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- UDP on loopback only: no shared memory. -->
    <participant profile_name="bench_udp">
      <domainId>0</domainId>
      <rtps>
        <name>bench_udp</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>bench_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <propertiesPolicy>
          <properties>
            <property>
              <name>fastdds.statistics</name>
              <value>HISTORY_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC;SUBSCRIPTION_THROUGHPUT_TOPIC;DISCOVERY_TOPIC;PHYSICAL_DATA_TOPIC</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <!-- Shared memory and loopback as the local profile, no statistics. -->
    <participant profile_name="bench_no_statistics">
      <domainId>0</domainId>
      <rtps>
        <name>bench_no_statistics</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>bench_shm</transport_id>
          <transport_id>bench_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- The knot writer with the asynchronous publish mode (a thread of
         Fast DDS sends; write() only queues). -->
    <data_writer profile_name="knot_writer_async">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <!-- The knot writer with a 50 ms heartbeat period (default 3 s). -->
    <data_writer profile_name="knot_writer_hb50">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <!-- Best effort and volatile: what the knot path costs without the
         reliability protocol (not usable for knots: one lost is a gap). -->
    <data_writer profile_name="knot_writer_best_effort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="knot_reader_best_effort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
