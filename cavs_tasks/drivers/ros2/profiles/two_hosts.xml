<?xml version="1.0" encoding="UTF-8"?>
<!--
  cavs_tasks: Fast DDS (2.14, ROS 2 Jazzy) profile for a cell on two hosts, the robot
  side (sim-node or the robot's drivers, camera-node) and the operator side (the tree
  and the friction loop), joined by one network interface. UDPv4 on that interface
  only, discovery only with named peers.

  Select it on every host, before the first node of a process is created, with:
    FASTRTPS_DEFAULT_PROFILES_FILE=<this file>
    CAVS_DDS_INTERFACE=<the cell's interface on this host, e.g. eth1>
    ROS_STATIC_PEERS=<this host's address on that link>;<the other host's>
    ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET      (or unset: Jazzy's default)
  (cavs_tasks.drivers.ros2.profiles.two_hosts_environment() builds these;
  RosSession refuses to start with this profile when one is missing or wrong).

  What it does, each checked by experiment with Fast DDS 2.14.5 from PyPI across
  network namespaces (tests/ros2/test_two_hosts.py):
  - One user UDPv4 transport, builtin transports off: no shared memory (two hosts
    share none; network namespaces on one machine would, and bypass the link) and no
    TCP (so the TCP teardown hang of large_data.xml does not apply).
  - The interface whitelist binds every unicast socket to the address of
    ${CAVS_DDS_INTERFACE} and sends only from there: nothing listens on other
    interfaces or on 0.0.0.0. Fast DDS 2.14.5 substitutes environment variables in
    element text but not in attributes, so the deprecated interfaceWhiteList form is
    used (the newer interfaces/allowlist takes the name as an attribute).
  - A unicast metatraffic locator (address and port left to Fast DDS) keeps Fast DDS
    from opening its default multicast discovery locator: no participant listens on
    or announces to 239.255.0.1. rmw_fastrtps (Jazzy), with range SUBNET, adds each
    ROS_STATIC_PEERS address to the initial peers, and those are the only addresses
    this participant announces itself to, on the ports of participant ids 0 to 15
    (maxInitialPeersRange; Fast DDS's default, 4, is few for a robot host's drivers).
    Nodes of one host find each other only through that host's own address, so it is
    a peer too. (OFF disables discovery altogether, static peers included;
    SYSTEM_DEFAULT ignores them; LOCALHOST adds 127.0.0.1, which no socket of this
    profile can reach, and is refused as contradicting a cell on two hosts.)
  - A 640x480 bgr8 frame (921,600 bytes) travels as about 15 RTPS fragments of at
    most 65,500 bytes (the UDP limit); 4 MB socket buffers hold several frames of
    both cameras. Measured figures: README, "Two hosts".

  What it does not do: it is not a firewall. A participant that can route packets
  to the whitelisted address and announces itself there is discovered like a peer
  (Linux delivers a packet for a local address whatever interface it came in on);
  there is no authentication (no DDS Security in these wheels). See the README's
  threat model.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>cavs_cell_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Participants probed per peer address (ports of participant ids 0..15). -->
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <interfaceWhiteList>
          <interface>${CAVS_DDS_INTERFACE}</interface>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="cavs_tasks_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>cavs_cell_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4/>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

  </profiles>
</dds>
