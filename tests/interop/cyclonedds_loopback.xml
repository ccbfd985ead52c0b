<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration of the interop test: loopback only, like the
  Fast DDS profile tendril_participant_local. lo has no multicast here, so
  discovery is unicast: a participant index of its own (its own unicast
  port) and SPDP sent to 127.0.0.1 on the ports of participant indices
  0..31, as Fast DDS does with maxInitialPeersRange 32.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
