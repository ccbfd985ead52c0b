<?xml version="1.0" encoding="UTF-8"?>
<!--
  Tendril's Fast DDS 2.9 QoS profiles: one per kind of topic. Every service
  loads this file through FASTRTPS_DEFAULT_PROFILES_FILE; QoS never lives in
  code. The domain id comes from the participant profile (override with the
  services' domain option).

    sensors (tip images, camera info, arm state): best effort, keep last
    knots:                                         reliable, keep all
    partial mesh, planner/executor status:         reliable, transient local,
                                                   keep last 1
    fused mesh blocks (snapshots in parts, deltas): reliable, transient
                                                   local, keep last 256
                                                   (reader 512)
    fused obstacle map (octomap):                  as status: keep last 1
    arm commands:                                  best effort, keep last 1,
                                                   20 ms deadline (10 periods
                                                   at 500 Hz: a silent
                                                   executor is noticed)
    requests and executor control:                 reliable, keep last 10
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tendril_shm</transport_id>
        <type>SHM</type>
        <!-- Initial peers are tried for this many participant ids: a robot
             runs more than the default 4 processes on one machine. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tendril_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <!-- Loopback only: tests and single-machine runs that must not send
           discovery traffic off the machine. -->
      <transport_descriptor>
        <transport_id>tendril_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- A robot's computers: shared memory within one, UDPv4 between. -->
    <participant profile_name="tendril_participant" is_default_profile="true">
      <domainId>0</domainId>
      <rtps>
        <name>tendril</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_shm</transport_id>
          <transport_id>tendril_udp</transport_id>
        </userTransports>
        <propertiesPolicy>
          <properties>
            <!-- Statistics topics for Fast DDS Monitor. -->
            <property>
              <name>fastdds.statistics</name>
              <value>HISTORY_LATENCY_TOPIC;NETWORK_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC;SUBSCRIPTION_THROUGHPUT_TOPIC;RTPS_SENT_TOPIC;RTPS_LOST_TOPIC;HEARTBEAT_COUNT_TOPIC;ACKNACK_COUNT_TOPIC;NACKFRAG_COUNT_TOPIC;GAP_COUNT_TOPIC;DATA_COUNT_TOPIC;RESENT_DATAS_TOPIC;SAMPLE_DATAS_TOPIC;PDP_PACKETS_TOPIC;EDP_PACKETS_TOPIC;DISCOVERY_TOPIC;PHYSICAL_DATA_TOPIC</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <!-- One machine, nothing off it: shared memory and loopback UDP. -->
    <participant profile_name="tendril_participant_local">
      <domainId>0</domainId>
      <rtps>
        <name>tendril_local</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tendril_shm</transport_id>
          <transport_id>tendril_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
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

    <data_writer profile_name="sensor_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
    </data_writer>
    <data_reader profile_name="sensor_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- Arm state for a reader that pairs it with camera frames by stamp
         (perception): half a second at 200 Hz, so the state a frame was
         taken at is still there when the frame arrives on a busy machine. -->
    <data_reader profile_name="state_history_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <data_writer profile_name="knot_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Keep all + transient local: the history only grows, so every knot
           takes a new payload. Sized to the sample (~0.6 KB), not to the
           type's bound (9 KB, fastddsgen's 100 per unbounded sequence), a
           new payload no longer faults in fresh pages on each write (about
           40 us of a knot's latency on the project's VM). Data sharing
           would need a preallocated policy, but it needs bounded types too,
           which KnotConfiguration is not. -->
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="knot_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <data_writer profile_name="latched_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="latched_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- The partial mesh: a snapshot now and then, a delta per camera frame
         in between. The reader keeps a short history so that a snapshot is
         not replaced by the next delta before it is taken. -->
    <data_reader profile_name="mesh_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- The fused mesh per block: a delta per camera frame and a snapshot
         in parts every couple of seconds. The writer keeps enough for a late
         joiner to get the newest whole snapshot and the deltas after it; the
         reader keeps them all until the planner takes them between knots. -->
    <data_writer profile_name="blocks_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="blocks_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <data_writer profile_name="command_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline>
          <period><sec>0</sec><nanosec>20000000</nanosec></period>
        </deadline>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
    </data_writer>
    <data_reader profile_name="command_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline>
          <period><sec>0</sec><nanosec>20000000</nanosec></period>
        </deadline>
      </qos>
    </data_reader>

    <data_writer profile_name="request_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="request_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
