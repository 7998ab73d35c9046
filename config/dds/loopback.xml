<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS on a machine with no network: the loopback interface only, no
     multicast, peers found by unicast on localhost. The scripts and tests use
     it by default; a real cell names its own interface (docs/DDS.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
