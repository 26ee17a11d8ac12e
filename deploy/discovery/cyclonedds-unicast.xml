<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS discovery without multicast (WiFi, or networks that drop multicast), for processes
  run with transport.network: default. Use with:
      export CYCLONEDDS_URI=file://$PWD/deploy/discovery/cyclonedds-unicast.xml
  Replace the addresses: ONBOARD_IP is the drone's computer, OFFBOARD_IP the GPU workstation,
  and set NetworkInterface to this host's address (or its interface name, e.g. wlan0).
  Peers without a port are probed at the ports of participant indices 0..MaxAutoParticipantIndex,
  the same mapping Fast DDS uses, so Fast DDS processes with fastdds-unicast.xml are found too.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="THIS_HOST_IP"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="ONBOARD_IP"/>
        <Peer address="OFFBOARD_IP"/>
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <SocketSendBufferSize min="default" max="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
