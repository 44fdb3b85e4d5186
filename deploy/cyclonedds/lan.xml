<?xml version="1.0" encoding="UTF-8"?>
<!-- swashplate LAN profile: unicast discovery between named hosts, for runs across machines
     (a free-wake server on one box, the structure on another). No multicast is needed.
     Set SWASHPLATE_DDS_INTERFACE to the interface facing the other hosts (e.g. eth0) and
     SWASHPLATE_PEER_1..4 to their addresses on every host, then pass `--dds-profile lan`.
     Unused peer slots default to this host's loopback, which is harmless. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${SWASHPLATE_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${SWASHPLATE_PEER_1:-127.0.0.1}"/>
        <Peer address="${SWASHPLATE_PEER_2:-127.0.0.1}"/>
        <Peer address="${SWASHPLATE_PEER_3:-127.0.0.1}"/>
        <Peer address="${SWASHPLATE_PEER_4:-127.0.0.1}"/>
      </Peers>
      <LeaseDuration>${SWASHPLATE_DDS_LEASE:-4 s}</LeaseDuration>
      <!-- Unicast discovery: a process that starts while another is starting may be learnt only at
           the other's next announcement, so announce every second rather than every 30 s. -->
      <SPDPInterval>1 s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
