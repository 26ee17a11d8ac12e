<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS discovery without multicast (WiFi, or networks that drop multicast), for processes
  run with transport.network: default. Use with:
      export FASTRTPS_DEFAULT_PROFILES_FILE=deploy/discovery/fastdds-unicast.xml
  Replace the addresses: ONBOARD_IP is the drone's computer, OFFBOARD_IP the GPU workstation,
  THIS_HOST_IP the address of this host on that network (traffic is pinned to it).
  The same effect without XML: transport.network: unicast, transport.peers: [ONBOARD_IP, OFFBOARD_IP]
  and transport.interface: <this host's address>.
  Both vendors map a participant index to the same ports, so these peers also reach Cyclone DDS
  processes configured with deploy/discovery/cyclonedds-unicast.xml.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_unicast</transport_id>
        <type>UDPv4</type>
        <!-- Probe participant indices 0..31 on each peer (one per process on that host). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList><address>THIS_HOST_IP</address></interfaceWhiteList>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aeroact_unicast" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>udp_unicast</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- A custom metatraffic unicast list replaces the multicast defaults entirely. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>THIS_HOST_IP</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>ONBOARD_IP</address></udpv4></locator>
            <locator><udpv4><address>OFFBOARD_IP</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="aeroact_writer" is_default_profile="true">
      <!-- Fast DDS's 3 s default heartbeat stalls reliable topics under WiFi loss. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
  </profiles>
</dds>
