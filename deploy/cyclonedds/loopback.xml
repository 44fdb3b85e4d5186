<?xml version="1.0" encoding="UTF-8"?>
<!-- swashplate default DDS profile: loopback only, unicast discovery, so runs and tests never touch
     other interfaces. MaxAutoParticipantIndex is raised because Cyclone DDS 0.10 fits only about
     10 participants per host and domain in this mode otherwise (DESIGN.md section 3). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- Loopback carries 64 kB datagrams: bigger messages and fragments cut the per-sample cost
           of kinematics (19 doubles per station) several-fold against the 1344 B default. -->
      <MaxMessageSize>65000B</MaxMessageSize>
      <FragmentSize>60000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>${SWASHPLATE_DDS_LEASE:-4 s}</LeaseDuration>
      <!-- Unicast discovery: a process that starts while another is starting may be learnt only at
           the other's next announcement, so announce every second rather than every 30 s. -->
      <SPDPInterval>1 s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
